"""The dashboard in real Chromium against a real server, database and simulation worker."""

from __future__ import annotations

import csv
import io
import json
import re
import time
from collections.abc import Iterator

import httpx
import pytest
from playwright.sync_api import Page, expect
from server.support import REQUEST_TIMEOUT_S

from .conftest import log_in
from .lab import Lab, running_lab

pytestmark = pytest.mark.browser

LEARNED = ("X_tot", "K_R")  # k = 2, Lambda = 2: p = 4 trials per iteration
N_ITER = 2
LIVE_TIMEOUT_MS = 90_000
STALE_S = 1.0  # this module's lab flags a real-robot trial waiting longer than this
REWALKS = 4  # the server's default re-walks of each X^i for a simulated robot


@pytest.fixture(scope="module")
def lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Lab]:
    """The shared lab, with a short operator_stale_s so that a stale flag can be seen."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("STRIDELAB_OPERATOR_STALE_S", str(STALE_S))
        with running_lab(tmp_path_factory.mktemp("lab")) as running:
            yield running


def api_get(lab: Lab, path: str) -> object:
    answer = httpx.get(
        f"{lab.url}{path}",
        headers={"Authorization": f"Bearer {lab.api_token()}"},
        timeout=REQUEST_TIMEOUT_S,
    )
    answer.raise_for_status()
    return answer.json()


def test_login_refuses_a_wrong_password(browser_page: Page, lab: Lab) -> None:
    browser_page.goto(f"{lab.url}/campaigns/1")
    browser_page.get_by_label("User name").fill(lab.username)
    browser_page.get_by_label("Password").fill("not-the-password")
    browser_page.get_by_role("button", name="Log in").click()
    expect(browser_page.get_by_role("alert")).to_contain_text("Wrong user name or password")
    log_in(browser_page, lab)
    expect(browser_page.get_by_role("link", name="New campaign").first).to_be_visible()


def test_server_validation_messages_appear_at_their_fields(page: Page) -> None:
    page.get_by_role("link", name="New campaign").first.click()
    eta = page.locator('input[name="eta"]')
    eta.fill("-1")
    page.get_by_role("button", name="Create campaign").click()
    expect(page.locator('[data-field="eta"] .field-error')).to_contain_text("greater than 0")
    expect(eta).to_have_attribute("aria-invalid", "true")

    eta.fill("0.05")
    page.locator('input[name="parameters.X_tot.eps"]').fill("0.5")  # X_tot's box is 0.1 wide
    page.get_by_role("button", name="Create campaign").click()
    row = page.locator('tr[data-parameter="X_tot"]')
    expect(row.locator(".field-error")).to_contain_text("eps")
    expect(page.locator('[data-field="eta"] .field-error')).to_have_count(0)
    expect(page).to_have_url(re.compile(r"/campaigns/new$"))


def test_the_example_buttons_load_the_examples(page: Page, lab: Lab) -> None:
    examples = api_get(lab, "/api/examples")
    assert isinstance(examples, list) and len(examples) >= 2
    page.get_by_role("link", name="New campaign").first.click()
    for example in reversed(examples):
        spec = example["spec"]
        page.locator('input[name="name"]').fill("typed over")
        page.locator('input[name="n_iter"]').fill("7")
        page.get_by_role("button", name=example["name"], exact=True).click()
        expect(page.locator('input[name="name"]')).to_have_value(spec["name"])
        expect(page.locator('select[name="algorithm"]')).to_have_value(spec["algorithm"])
        expect(page.locator('input[name="n_iter"]')).to_have_value(str(spec["n_iter"]))
        # the relevance rule, and the fields of that rule only
        expect(page.locator('select[name="relevance"]')).to_have_value(spec["relevance"])
        if spec["relevance"] == "fixed":
            assert float(page.locator('input[name="T_r"]').input_value()) == spec["T_r"]
            expect(page.locator('input[name="null_quantile"]')).to_have_count(0)
        else:
            quantile = page.locator('input[name="null_quantile"]').input_value()
            assert float(quantile) == spec["null_quantile"]
            expect(page.locator('input[name="T_r"]')).to_have_count(0)
        for parameter in spec["parameters"]:
            row = page.locator(f'tr[data-parameter="{parameter["name"]}"]')
            expect(row.get_by_role("checkbox")).to_be_checked(checked=parameter["learned"])


def create_tiny_pg_campaign(page: Page, name: str) -> int:
    """Fill the form: PG, N_ITER iterations, the LEARNED parameters, 2 s walks; not started."""
    page.get_by_role("link", name="New campaign").first.click()
    page.locator('input[name="name"]').fill(name)
    page.locator('select[name="algorithm"]').select_option("pg")
    page.locator('input[name="n_iter"]').fill(str(N_ITER))
    page.locator('input[name="task.duration_s"]').fill("2")
    for box in page.locator('[data-testid="parameter-table"] tbody tr').all():
        learn = box.get_attribute("data-parameter") in LEARNED
        box.get_by_role("checkbox").set_checked(learn)
    page.get_by_label("start it at once").uncheck()
    page.get_by_role("button", name="Create campaign").click()
    expect(page).to_have_url(re.compile(r"/campaigns/\d+$"))
    match = re.search(r"/campaigns/(\d+)$", page.url)
    assert match is not None
    return int(match.group(1))


def test_a_pg_campaign_runs_live_and_exports(page: Page, lab: Lab) -> None:
    campaign_id = create_tiny_pg_campaign(page, "tiny PG from the browser")
    expect(page.locator(".page-head .badge").first).to_have_text("draft")
    expect(page.get_by_test_id("campaign-progress")).to_contain_text(f"0 / {N_ITER}")

    # A second tab on the campaign list follows the same campaign without reloading.
    listing = page.context.new_page()
    listing.goto(f"{lab.url}/")
    row = listing.locator(f'tr[data-campaign-id="{campaign_id}"]')
    expect(row).to_contain_text("draft")
    for tab in (page, listing):
        tab.evaluate("window.__notReloaded = true")

    page.get_by_role("button", name="Start").click()
    expect(page.get_by_test_id("campaign-progress")).to_contain_text(
        f"{N_ITER} / {N_ITER}", timeout=LIVE_TIMEOUT_MS
    )
    expect(page.locator(".page-head .badge").first).to_have_text("finished")
    expect(row.get_by_test_id("progress")).to_contain_text(f"{N_ITER} / {N_ITER}")
    expect(row).to_contain_text("finished")
    expect(row.get_by_test_id("experiments")).to_have_text(str(N_ITER * 2 * len(LEARNED)))
    for tab in (page, listing):
        assert tab.evaluate("window.__notReloaded") is True
    listing.close()

    # The learning curve: F of X^i re-walked (X^0 and each iteration's X^i) with its band, over
    # every policy trial as a scatter; the numbers are the API's.
    check_rewalked_curve(page, lab, campaign_id)

    # An iteration: its gradient table holds the learned parameters, its trial table p trials.
    page.get_by_test_id("iteration-table").get_by_role("link").last.click()
    expect(page.get_by_role("heading", name="Iteration 1")).to_be_visible()
    names = page.get_by_test_id("gradient-table").locator("tbody tr td:first-child")
    expect(names).to_have_text(list(LEARNED))
    expect(page.get_by_test_id("trial-table").locator("tbody tr")).to_have_count(2 * len(LEARNED))
    expect(page.get_by_test_id("rewalk-table").locator("tbody tr")).to_have_count(REWALKS)
    expect(page.get_by_test_id("iteration-x-fitness")).not_to_have_text("–")

    # A trial's 3D playback: viser's client in the trial page, playing the trial's file.
    page.get_by_test_id("trial-table").get_by_role("link", name="▶ 3D").first.click()
    expect(page.get_by_role("heading", name=re.compile(r"Trial #\d+"))).to_be_visible()
    frame = page.get_by_test_id("playback-frame")
    expect(frame).to_have_attribute("src", re.compile(r"^/viser/\?playbackPath=.*playback\.viser"))
    expect(frame).to_have_attribute("sandbox", "allow-scripts")  # its own renderer process
    expect(
        page.frame_locator('[data-testid="playback-frame"]').locator("canvas").first
    ).to_be_attached()

    # CSV export: one row per trial of the campaign, as the API lists them.
    page.get_by_role("link", name=re.compile("tiny PG from the browser")).click()
    with page.expect_download() as download:
        page.get_by_role("button", name="Export CSV").click()
    assert download.value.suggested_filename == f"campaign-{campaign_id}.csv"
    path = download.value.path()
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    trials = api_get(lab, f"/api/campaigns/{campaign_id}/trials")
    assert isinstance(trials, list)
    assert [int(r["trial_id"]) for r in rows] == [t["id"] for t in trials]
    assert {r["status"] for r in rows} == {"succeeded"}
    purposes = [r["purpose"] for r in rows]
    assert purposes.count("policy") == N_ITER * 2 * len(LEARNED)
    assert purposes.count("rewalk") == (N_ITER + 1) * REWALKS


def check_rewalked_curve(page: Page, lab: Lab, campaign_id: int) -> None:
    """The finished campaign's page: the re-walked curve's points and band, the policy trials'
    scatter (falls marked), and the best re-walked set beside the best single walk."""
    campaign = api_get(lab, f"/api/campaigns/{campaign_id}")
    runs = api_get(lab, f"/api/campaigns/{campaign_id}/runs")
    iterations = api_get(lab, f"/api/campaigns/{campaign_id}/iterations")
    policies = api_get(lab, f"/api/campaigns/{campaign_id}/trials?purpose=policy")
    assert isinstance(campaign, dict) and isinstance(runs, list)
    assert isinstance(iterations, list) and isinstance(policies, list)
    expected = [runs[0]["x0_fitness"], *(it["x_fitness"] for it in iterations)]
    assert None not in expected  # a finished campaign has every re-walk in

    # The canvas chart's last draw says what it drew: every policy trial (falls as crosses), the
    # re-walked F of X^i at each iteration and the band of those with an sd.
    plot = page.get_by_test_id("x-curve").get_by_test_id("x-plot")
    expect(plot).to_have_attribute("data-points", str(len(policies)))
    falls = sum(1 for t in policies if (t["metrics"] or {}).get("fell"))
    expect(plot).to_have_attribute("data-falls", str(falls))
    shown = json.loads(plot.get_attribute("data-x") or "[]")
    assert shown == pytest.approx(expected)
    expect(plot).to_have_attribute("data-band", str(N_ITER + 1))

    expect(page.get_by_test_id("campaign-best-x")).to_have_text(f"{campaign['best_fitness']:.3f}")
    expect(page.get_by_test_id("campaign-best")).to_have_text(
        f"{campaign['best_walk_fitness']:.3f}"
    )
    # The outcome card: the best re-walked set, its values, and the same as a file.
    card = page.get_by_test_id("outcome")
    expect(card.get_by_test_id("outcome-where")).to_contain_text(
        f"X^{campaign['best_iteration']}, re-walked F {campaign['best_fitness']:.3f}"
    )
    for name, value in campaign["best_values"].items():
        expect(card.locator(f'tr[data-parameter="{name}"]')).to_contain_text(f"{value:#.6g}")
    with page.expect_download() as saved:
        card.get_by_role("button", name="Download the outcome (JSON)").click()
    kept = json.loads(saved.value.path().read_text())
    assert saved.value.suggested_filename == f"campaign-{campaign_id}-outcome.json"
    assert kept["parameters"] == campaign["best_values"] and kept["rule"] == "best_rewalked"
    expect(page.get_by_test_id("campaign-x0")).to_contain_text(f"{runs[0]['x0_fitness']:.3f}")
    # The parameter paths are one small chart per learned parameter, and so are the relevances
    # once an iteration estimated one (p = 4 policies may leave a parameter's +eps or -eps group
    # empty in every iteration: the form's seed is drawn afresh, so the page says which).
    estimated = any(
        value is not None for it in iterations for value in it["report"]["relevance"].values()
    )
    for name in LEARNED:
        expect(page.get_by_test_id(f"path-{name}")).to_be_visible()
        if estimated:
            expect(page.get_by_test_id(f"relevance-{name}")).to_be_visible()
    if not estimated:
        expect(page.get_by_text("No relevance estimate yet.")).to_be_visible()
    # The trial table labels the re-walks.
    rewalk_row = page.locator('[data-testid="trial-table"] tr[data-purpose="rewalk"]').first
    expect(rewalk_row).to_contain_text("re-walk")


def test_compare_overlays_selected_campaigns(page: Page, lab: Lab) -> None:
    token = lab.api_token()
    ids = []
    # PG twice (another seed: a repeated run of one set-up) and PGPR (another set-up)
    for algorithm, seed in (("pg", 1), ("pgpr", 1), ("pg", 2)):
        answer = httpx.post(
            f"{lab.url}/api/campaigns",
            json={
                "name": f"compare {algorithm}",
                "algorithm": algorithm,
                "n_iter": 3,
                "seed": seed,
            },
            headers={"Authorization": f"Bearer {token}"},
            timeout=REQUEST_TIMEOUT_S,
        )
        answer.raise_for_status()
        ids.append(answer.json()["id"])
    page.reload()
    for campaign_id in ids:
        page.locator(f'tr[data-campaign-id="{campaign_id}"]').get_by_role("checkbox").check()
    page.get_by_role("button", name="Compare selected (3)").click()
    expect(page).to_have_url(re.compile(rf"/compare\?ids={ids[0]}(,|%2C){ids[1]}(,|%2C){ids[2]}$"))
    table = page.get_by_test_id("compare-table")
    expect(table.locator("tbody tr")).to_have_count(3)
    differing = page.get_by_test_id("compare-differing")
    expect(differing.locator('tr[data-setting="algorithm"]')).to_contain_text('"pg""pgpr""pg"')
    expect(differing.locator('tr[data-setting="seed"]')).to_be_visible()
    expect(differing.locator('tr[data-setting="n_iter"]')).to_have_count(0)  # the same
    expect(page.get_by_test_id(f"repeats-{ids[0]}-{ids[2]}")).to_be_visible()  # one set-up only
    expect(table).to_contain_text("compare pg")
    expect(table).to_contain_text("PGPR")
    expect(page.get_by_role("figure", name="Best fitness so far")).to_be_visible()
    expect(page.get_by_test_id("compare-x-curve")).to_be_visible()


def test_a_viewer_sees_campaigns_but_no_controls(browser_page: Page, lab: Lab) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    viewer = {"username": "viewer-1", "password": "viewer-password", "role": "viewer"}
    httpx.post(
        f"{lab.url}/api/users", json=viewer, headers=headers, timeout=REQUEST_TIMEOUT_S
    ).raise_for_status()
    draft = httpx.post(
        f"{lab.url}/api/campaigns", json={"name": "viewed", "algorithm": "pg"}, headers=headers
    )
    draft.raise_for_status()
    log_in(browser_page, lab, viewer["username"], viewer["password"])
    expect(browser_page.get_by_role("link", name="New campaign")).to_have_count(0)
    expect(browser_page.get_by_role("link", name="Operator")).to_have_count(0)
    browser_page.get_by_role("link", name="viewed", exact=True).click()
    expect(browser_page.get_by_role("button", name="Export CSV")).to_be_visible()
    for control in ("Start", "Cancel", "Branch"):
        expect(browser_page.get_by_role("button", name=control, exact=True)).to_have_count(0)
    browser_page.goto(f"{lab.url}/campaigns/new")
    expect(browser_page.get_by_text("Creating campaigns needs the scientist role.")).to_be_visible()


def test_a_trial_left_awaiting_is_flagged_on_the_list_and_the_campaign(
    page: Page, lab: Lab
) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=REQUEST_TIMEOUT_S) as admin:
        robot = admin.post("/api/robots", json={"name": "Nao-stale"}).json()
        spec = {
            "name": "left waiting",
            "algorithm": "pg",
            "parameters": [{"name": "X_tot"}],
            "robot_kind": "real",
            "robot_name": robot["name"],
        }
        campaign = admin.post("/api/campaigns", params={"start": True}, json=spec).json()
        deadline = time.monotonic() + 60 * STALE_S  # a deadline for a busy machine
        while not admin.get("/api/operator/stale").json() and time.monotonic() < deadline:
            time.sleep(0.2)
        (stale,) = admin.get("/api/operator/stale").json()
    assert stale["campaign_id"] == campaign["id"]
    page.reload()
    flag = page.locator(f'tr[data-campaign-id="{campaign["id"]}"]').get_by_test_id("stale-flag")
    expect(flag).to_have_text(re.compile(r"^waiting for the operator \d+ s$"))
    expect(page.get_by_test_id("stale-flag")).to_have_count(1)  # the simulated ones are not
    page.get_by_role("link", name="left waiting", exact=True).click()
    banner = page.get_by_test_id("stale-banner")
    expect(banner).to_contain_text(f"Trial {stale['id']} has been waiting for the operator")
    expect(banner).to_contain_text("Nao-stale")
    expect(banner.get_by_role("link", name="Open the operator page")).to_be_visible()
