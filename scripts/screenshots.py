"""PNG screenshots of the dashboard's main pages, from a real run (`make screenshots`).

Starts a lab on a temporary SQLite database with two simulation workers, runs short PG, PGPR
and split campaigns of the paper's set-up through it, and photographs the pages in headless
Chromium (software WebGL for the 3D playback). Usage: screenshots.py OUTPUT_DIR
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
from playwright.sync_api import FloatRect, Page, ViewportSize, sync_playwright
from playwright.sync_api import TimeoutError as PlaywrightTimeout

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.browser.lab import CHROMIUM_ARGS, Lab, chromium_path, running_lab

N_ITER = 10
WALK_S = 5.0
PR_START = 4  # the default relevance rule (null-quantile) needs no threshold for short walks
VIEWPORT: ViewportSize = {"width": 1400, "height": 900}
PLAYBACK_HEIGHT = 1250
TABLET: ViewportSize = {"width": 768, "height": 1024}
RUN_TIMEOUT_S = 900.0
# viser's 3D view needs WebGL: Chromium's software renderer (no GPU here).
WEBGL_ARGS = [a for a in CHROMIUM_ARGS if a != "--disable-gpu"] + [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


def spec(name: str, algorithm: str, seed: int, **extra: Any) -> dict[str, Any]:
    """The paper's section 6.1 set-up (the server's defaults), shortened."""
    task = {"kind": "circle", "duration_s": WALK_S}
    base = {"name": name, "algorithm": algorithm, "seed": seed, "n_iter": N_ITER, "task": task}
    return {**base, **extra}


CAMPAIGNS = [
    spec("PGPR, paper section 6.1", "pgpr", 1, PR_start=PR_START),
    spec("PG, paper section 6.1", "pg", 1),
    spec("PG, seed 2", "pg", 2),
    spec("PG, seed 3", "pg", 3),
    spec("PG with run splitting", "pg", 4, split=True, PR_start=PR_START),
]


STUDY = {"name": "PG, paper section 6.1: three sessions", "description": "PG from 0X, seeds 1 to 3"}


def start_campaigns(client: httpx.Client) -> list[int]:
    """The campaigns, started; the three PG sessions in one study (the study page's shot)."""
    study = client.post("/api/studies", json=STUDY)
    study.raise_for_status()
    ids = []
    for body in CAMPAIGNS:
        params: dict[str, Any] = {"start": True}
        if body["algorithm"] == "pg" and not body.get("split"):
            params["study_id"] = study.json()["id"]
        answer = client.post("/api/campaigns", json=body, params=params)
        answer.raise_for_status()
        ids.append(int(answer.json()["id"]))
    return ids


class Camera:
    """Photographs the page into ``out``, each picture cut at a height that keeps it small."""

    def __init__(self, page: Page, out: Path) -> None:
        self.page = page
        self.out = out

    def shoot(self, name: str, max_height: int = 1600) -> None:
        path = self.out / f"{name}.png"
        height = min(max_height, int(self.page.evaluate("document.documentElement.scrollHeight")))
        width = (self.page.viewport_size or VIEWPORT)["width"]
        clip: FloatRect = {"x": 0, "y": 0, "width": width, "height": height}
        self.page.screenshot(path=str(path), clip=clip, full_page=True)
        print(f"{path} ({path.stat().st_size // 1024} KiB)")

    def visit(self, url: str, settle_ms: int = 1500) -> None:
        self.page.goto(url)  # not "networkidle": the live event stream never goes idle
        self.page.locator("main, .login").first.wait_for()
        self.page.wait_for_timeout(settle_ms)


def log_in(camera: Camera, lab: Lab) -> None:
    camera.visit(f"{lab.url}/login", 500)
    camera.shoot("login", 900)
    camera.page.get_by_label("User name").fill(lab.username)
    camera.page.get_by_label("Password").fill(lab.password)
    camera.page.get_by_role("button", name="Log in").click()
    camera.page.get_by_role("heading", name="Campaigns").wait_for()


def wait_finished(client: httpx.Client, ids: list[int], camera: Camera) -> None:
    """Wait for every campaign to finish; photograph the live list once the lab is part way."""
    deadline = time.monotonic() + RUN_TIMEOUT_S
    listed = False
    while time.monotonic() < deadline:
        campaigns = [c for c in client.get("/api/campaigns").json() if c["id"] in ids]
        if all(c["status"] in ("finished", "cancelled") for c in campaigns):
            return
        progress = sum(c["iteration"] for c in campaigns) / (N_ITER * len(ids))
        if not listed and progress >= 0.4:
            camera.shoot("campaigns", 700)
            listed = True
        time.sleep(1.0)
    raise TimeoutError("the campaigns did not finish in time")


def photograph_pages(camera: Camera, lab: Lab, client: httpx.Client, ids: list[int]) -> None:
    pgpr, pg, pg_2, pg_3, split = ids
    page = camera.page
    camera.visit(f"{lab.url}/campaigns/{pgpr}")
    camera.shoot("campaign", 1650)

    # The analysis page: every trial, best first, F against X_tot and parallel coordinates;
    # once more in the dark scheme (the system's setting).
    camera.visit(f"{lab.url}/campaigns/{pgpr}/analysis?sort=-fitness&x=X_tot")
    page.get_by_test_id("analysis-table").wait_for()
    camera.shoot("analysis", 1150)
    page.emulate_media(color_scheme="dark")
    camera.visit(f"{lab.url}/campaigns/{pgpr}/analysis?sort=-fitness&x=X_tot")
    camera.shoot("analysis-dark", 1150)
    page.emulate_media(color_scheme="light")

    camera.visit(f"{lab.url}/campaigns/{split}")
    section = page.get_by_role("heading", name="Run tree (Table 3)").locator("xpath=../..")
    section.screenshot(path=str(camera.out / "run-tree.png"))

    iteration = client.get(f"/api/campaigns/{pgpr}/iterations").json()[PR_START]
    run_key, index = iteration["run_key"], iteration["iteration"]
    camera.visit(f"{lab.url}/campaigns/{pgpr}/runs/{run_key}/iterations/{index}")
    camera.shoot("iteration", 1100)

    camera.visit(f"{lab.url}/compare?ids={pg},{pg_2},{pg_3},{pgpr}")
    camera.shoot("compare", 1400)

    study = client.get(f"/api/campaigns/{pg}").json()["study_id"]
    camera.visit(f"{lab.url}/studies/{study}")
    camera.shoot("study", 1200)

    camera.visit(f"{lab.url}/campaigns/new")
    page.locator('input[name="eta"]').fill("-1")
    page.get_by_role("button", name="Create campaign").click()
    page.locator('[data-field="eta"] .field-error').wait_for()
    camera.shoot("new-campaign", 1300)


def photograph_playback(camera: Camera, lab: Lab, client: httpx.Client, campaign_id: int) -> None:
    """The best trial's page, once viser's client has loaded its walk and played a few seconds."""
    query = {"status": "succeeded", "purpose": "policy"}
    trials = client.get(f"/api/campaigns/{campaign_id}/trials", params=query).json()
    best = max(trials, key=lambda t: t["fitness"])
    console: list[str] = []
    camera.page.on("console", lambda message: console.append(message.text))
    # Chromium does not render WebGL in an iframe scrolled out of view: make the whole page fit.
    camera.page.set_viewport_size({"width": VIEWPORT["width"], "height": PLAYBACK_HEIGHT})
    camera.visit(f"{lab.url}/trials/{best['id']}", 500)
    deadline = time.monotonic() + 60
    while not any("File loaded" in text for text in console) and time.monotonic() < deadline:
        camera.page.wait_for_timeout(250)
    dismiss_webgl_toast(camera.page)
    camera.page.wait_for_timeout(4000)
    camera.shoot("trial-playback", PLAYBACK_HEIGHT)


def dismiss_webgl_toast(page: Page) -> None:
    """Close viser's "Software WebGL rendering detected" notice, as a user would (its x)."""
    frame = page.frame_locator('[data-testid="playback-frame"]')
    toast = frame.locator(".mantine-Notification-root", has_text="Software WebGL")
    try:
        toast.wait_for(timeout=10_000)
    except PlaywrightTimeout:
        return  # no notice this time (a hardware renderer)
    toast.locator("button").first.click()
    toast.wait_for(state="detached", timeout=10_000)


def photograph_real_robot(camera: Camera, lab: Lab, client: httpx.Client, source_id: int) -> None:
    """The hand-off page of a finished simulated campaign, then the operator's tablet page of the
    real campaign it made, with a decimal comma typed and the preview of what will be recorded."""
    robot = client.post("/api/robots", json={"name": "Nao-34", "notes": "lab robot"}).json()
    page = camera.page
    page.set_viewport_size(VIEWPORT)
    camera.visit(f"{lab.url}/campaigns/{source_id}/handoff")
    page.get_by_label("Robot").select_option(label=robot["name"])
    page.get_by_test_id("handoff-preview").wait_for()
    camera.shoot("handoff", 1300)
    page.get_by_role("button", name="Create the real campaign").click()
    page.wait_for_url(f"{lab.url}/campaigns/*")
    page.set_viewport_size(TABLET)
    camera.visit(f"{lab.url}/operator/robots/{robot['id']}")
    page.get_by_label("Distance walked (m)").fill("1,84")
    page.get_by_label("Stability (0 to 10)").fill("7,5")
    page.get_by_test_id("entry-preview").wait_for()
    camera.shoot("operator", 1400)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with (
        tempfile.TemporaryDirectory(prefix="stridelab-shots-") as tmp,
        running_lab(Path(tmp), workers=2) as lab,
        sync_playwright() as playwright,
    ):
        headers = {"Authorization": f"Bearer {lab.api_token()}"}
        client = httpx.Client(base_url=lab.url, headers=headers, timeout=30)
        browser = playwright.chromium.launch(executable_path=chromium_path(), args=WEBGL_ARGS)
        camera = Camera(browser.new_page(viewport=VIEWPORT), out)
        log_in(camera, lab)
        ids = start_campaigns(client)
        camera.visit(f"{lab.url}/", 500)
        wait_finished(client, ids, camera)
        photograph_pages(camera, lab, client, ids)
        photograph_playback(camera, lab, client, ids[0])
        photograph_real_robot(camera, lab, client, ids[1])
        browser.close()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: screenshots.py OUTPUT_DIR")
    main(Path(sys.argv[1]))
