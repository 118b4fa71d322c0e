"""The operator form in real Chromium: an operator scores a tiny real campaign's trials on a
tablet-sized page, and after the iteration's p = 2 trials the form shows the next iteration's."""

from __future__ import annotations

import json
import os
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Browser, ConsoleMessage, Page, ViewportSize, expect

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab
from .operators import OPERATOR_PASSWORD, admin_api, prepare

pytestmark = pytest.mark.browser

TABLET: ViewportSize = {"width": 800, "height": 1200}
PHONE: ViewportSize = {"width": 420, "height": 900}
COMMANDED_LABEL = "Commanded gait (kinematic preview, no physics)"


@pytest.fixture
def tablet(browser: Browser) -> Iterator[Page]:
    context = browser.new_context(viewport=TABLET, accept_downloads=True, has_touch=True)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    yield page
    context.close()


def score(page: Page, distance_m: str, stability: str) -> None:
    page.get_by_label("Distance walked (m)").fill(distance_m)
    page.get_by_label("Stability (0 to 10)").fill(stability)
    page.get_by_role("button", name="Submit score").click()


def test_an_operator_scores_an_iteration_and_gets_the_next_one(
    lab: Lab, tablet: Page, tmp_path: Path
) -> None:
    made = prepare(lab)
    page = tablet
    log_in(page, lab, made["user"]["username"], OPERATOR_PASSWORD)
    page.get_by_role("link", name="Operator").click()
    page.get_by_role("link", name=made["robot"]["name"]).click()
    trial = page.get_by_role("region", name="Trial")
    expect(trial).to_contain_text("iteration 1 of 2, policy 1 of 2")
    expect(page.get_by_role("region", name="Step 2: walk")).to_contain_text(
        "Walk straight for 20 s"
    )
    first_heading = trial.get_by_role("heading").inner_text()

    page.get_by_role("button", name="Start").click()
    expect(page.get_by_role("timer")).not_to_have_text("0.0 s / 20 s")
    page.get_by_role("button", name="Stop").click()
    with page.expect_download() as download:
        page.get_by_role("button", name="Download JSON").click()
    saved = tmp_path / "parameters.json"
    download.value.save_as(saved)
    parameters = json.loads(saved.read_text())
    assert parameters["format"] == "stridelab.parameters/1" and "X_tot" in parameters["parameters"]

    score(page, "-1", "7")  # refused in words, and nothing changes
    expect(page.get_by_role("alert")).to_contain_text("Enter a distance of 0 m or more")
    expect(trial).to_contain_text("policy 1 of 2")

    score(page, "1.2", "7")
    expect(page.get_by_role("region", name="Last entry")).to_contain_text("scored: fitness 47.000")
    expect(trial).to_contain_text("iteration 1 of 2, policy 2 of 2")
    assert trial.get_by_role("heading").inner_text() != first_heading

    score(page, "0.9", "8.5")
    expect(page.get_by_role("region", name="Last entry")).to_contain_text("campaign advanced")
    expect(trial).to_contain_text("iteration 2 of 2, policy 1 of 2")

    with admin_api(lab) as api:
        campaign = api.get(f"/api/campaigns/{made['campaign']['id']}").json()
    assert (campaign["experiments"], campaign["iteration"]) == (2, 1)


def commanded_preview_loads(page: Page, open_page: Callable[[], None]) -> None:
    """``open_page`` shows the commanded-gait preview; its file answers 200 and viser loads it."""
    loaded: list[str] = []

    def log(message: ConsoleMessage) -> None:
        loaded.append(message.text)

    page.on("console", log)
    is_playback = re.compile(r"/api/trials/\d+/playback\.viser\?")
    with page.expect_response(lambda r: bool(is_playback.search(r.url)), timeout=60_000) as answer:
        open_page()
    assert answer.value.status == 200, answer.value.status_text
    preview = page.get_by_role("region", name=COMMANDED_LABEL)
    expect(preview.get_by_role("heading", name=COMMANDED_LABEL)).to_be_visible()
    frame = preview.get_by_test_id("commanded-frame").content_frame
    frame.locator("canvas").first.wait_for()
    deadline = time.monotonic() + PAGE_DEADLINE_MS / 1000
    while not any("File loaded" in text for text in loaded) and time.monotonic() < deadline:
        page.wait_for_timeout(250)
    assert any("File loaded" in text for text in loaded), loaded
    page.remove_listener("console", log)


def test_a_phone_sized_operator_form_previews_the_commanded_gait(
    lab: Lab, browser: Browser, tmp_path: Path
) -> None:
    made = prepare(lab)
    context = browser.new_context(viewport=PHONE, has_touch=True)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    log_in(page, lab, made["user"]["username"], OPERATOR_PASSWORD)
    topbar = page.locator(".topbar")
    sizes = topbar.evaluate("bar => [bar.scrollWidth, bar.clientWidth, bar.offsetHeight]")
    assert sizes[0] <= sizes[1] <= PHONE["width"], sizes  # wraps instead of overflowing
    for name in ("Campaigns", "Compare", "Operator", "Log out"):
        box = topbar.get_by_role(
            "link" if name != "Log out" else "button", name=name
        ).bounding_box()
        assert box is not None and box["x"] >= 0 and box["x"] + box["width"] <= PHONE["width"]

    page.get_by_role("link", name="Operator").click()
    robot_link = page.get_by_role("link", name=made["robot"]["name"])
    commanded_preview_loads(page, robot_link.click)
    expect(page.get_by_role("region", name="Trial")).to_contain_text("policy 1 of 2")
    shot_dir = Path(os.environ.get("STRIDELAB_SHOT_DIR", tmp_path))
    page.screenshot(path=str(shot_dir / "operator-420px.png"), full_page=True)

    trial_id = int(
        page.get_by_role("region", name="Trial").get_by_role("heading").inner_text().split()[1]
    )

    def open_trial() -> None:
        page.goto(f"{lab.url}/trials/{trial_id}")

    commanded_preview_loads(page, open_trial)
    expect(page.get_by_test_id("playback-frame")).to_have_count(0)
    context.close()
