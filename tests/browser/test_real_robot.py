"""The real-robot workflow in the browser, in real Chromium: a robot registered, an operator
created and a token revoked on the admin's pages, a finished simulated campaign handed off, its
first trial scored with a decimal comma (it-IT and en-US), corrected from the trial page, the
paused campaign's message, and the tablet viewport without sideways scrolling."""

from __future__ import annotations

import secrets
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from playwright.sync_api import Browser, Page, ViewportSize, expect

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab
from .operators import admin_api, finished_simulated_campaign

pytestmark = pytest.mark.browser

TABLET: ViewportSize = {"width": 768, "height": 1024}
PASSWORD = "operator-password-1"


def context_page(browser: Browser, locale: str, viewport: ViewportSize) -> Iterator[Page]:
    context = browser.new_context(locale=locale, viewport=viewport, has_touch=True)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    yield page
    context.close()


@pytest.fixture
def italian_tablet(browser: Browser) -> Iterator[Page]:
    yield from context_page(browser, "it-IT", TABLET)


@pytest.fixture
def american_tablet(browser: Browser) -> Iterator[Page]:
    yield from context_page(browser, "en-US", TABLET)


def no_sideways_scroll(page: Page) -> None:
    """The document does not scroll sideways, nor does any table inside its frame."""
    widths = page.evaluate(
        "() => [document.scrollingElement.scrollWidth, document.scrollingElement.clientWidth]"
    )
    assert widths[0] <= widths[1], widths
    overflowing = page.evaluate(
        "() => [...document.querySelectorAll('.table-wrap')]"
        ".filter(w => w.scrollWidth > w.clientWidth).length"
    )
    assert overflowing == 0


def trial_metrics(lab: Lab, trial_id: int) -> dict[str, Any]:
    with admin_api(lab) as api:
        metrics: dict[str, Any] = api.get(f"/api/trials/{trial_id}").json()["metrics"]
        return metrics


def trial_id_on(page: Page) -> int:
    heading = page.get_by_role("region", name="Trial").get_by_role("heading").inner_text()
    return int(heading.split()[1])


def test_register_hand_off_and_score_in_the_browser(
    lab: Lab, page: Page, italian_tablet: Page
) -> None:
    source = finished_simulated_campaign(lab)
    suffix = secrets.token_hex(3)
    robot, operator = f"Nao-{suffix}", f"op-{suffix}"

    # A simulated trial's page: the top-down plot beside the 3D view, with e from its metrics.
    with admin_api(lab) as api:
        walked = api.get(f"/api/campaigns/{source['id']}/trials").json()[0]
        path = api.get(f"/api/trials/{walked['id']}/path").json()
    page.goto(f"{lab.url}/trials/{walked['id']}")
    plot = page.get_by_role("region", name="Top-down view")
    expect(plot.get_by_test_id("topdown-e")).to_have_text(f"e = {walked['metrics']['e_m']:.3f} m")
    com = plot.get_by_test_id("topdown-com").get_attribute("points") or ""
    assert len(com.split()) == len(path["com_xy_m"]) > 10
    expect(plot.get_by_test_id("topdown-path")).to_have_count(1)
    expect(plot.get_by_test_id("topdown-error")).to_have_count(1)

    # A scientist's (here the admin's) robots page: register one.
    page.get_by_role("link", name="Robots").click()
    form = page.get_by_role("form", name="Register a robot")
    form.get_by_label("Name").fill(robot)
    form.get_by_label("Notes").fill("bench robot")
    form.get_by_role("button", name="Register robot").click()
    expect(form.get_by_role("status")).to_contain_text(f"Registered {robot}")
    expect(page.get_by_test_id("robot-table")).to_contain_text("bench robot")

    # The admin's page: an operator, and an API token seen once, then revoked.
    page.get_by_role("link", name="Users").click()
    users = page.get_by_role("form", name="Create a user")
    users.get_by_label("User name").fill(operator)
    users.get_by_label("Password").fill(PASSWORD)
    users.get_by_label("Role").select_option("operator")
    users.get_by_role("button", name="Create user").click()
    expect(users.get_by_role("status")).to_contain_text(f"Created operator {operator}")
    tokens = page.get_by_role("form", name="Create a token")
    tokens.get_by_label("Token name").fill(f"script-{suffix}")
    tokens.get_by_role("button", name="Create token").click()
    secret = page.get_by_test_id("new-token").inner_text().strip()
    assert secret.startswith("sl_")
    bearer = {"Authorization": f"Bearer {secret}"}
    assert httpx.get(f"{lab.url}/api/auth/me", headers=bearer).status_code == 200
    table = page.get_by_test_id("token-table")
    expect(table).to_contain_text("log-in session")
    row = table.locator("tr", has_text=f"script-{suffix}")
    row.get_by_role("button", name="Revoke").click()
    expect(row).to_contain_text("revoked")
    assert httpx.get(f"{lab.url}/api/auth/me", headers=bearer).status_code == 401

    # The finished simulated campaign's hand-off: robot, preview, create.
    page.goto(f"{lab.url}/campaigns/{source['id']}")
    page.get_by_role("button", name="Hand off to a real robot").click()
    page.get_by_label("Robot").select_option(label=robot)
    preview = page.get_by_test_id("handoff-preview")
    expect(preview).to_contain_text(f"PG on {robot}, from campaign #{source['id']}")
    expect(preview).to_contain_text("learns X_tot")
    page.get_by_label("split X_tot").check()
    expect(preview).to_contain_text("learns X_tot_left, X_tot_right")
    page.get_by_role("button", name="Create the real campaign").click()
    page.wait_for_url(f"{lab.url}/campaigns/*")
    real_id = int(page.url.rsplit("/", 1)[1])
    assert real_id != source["id"]
    expect(page.get_by_role("heading", level=1)).to_contain_text(f"PG on {robot}")
    expect(page.get_by_test_id("twin-banner")).to_have_count(0)  # a real robot: no twin notice

    # The operator, on an Italian tablet: lands on the operator page, types a decimal comma.
    tablet = italian_tablet
    log_in(tablet, lab, operator, PASSWORD)
    expect(tablet).to_have_url(f"{lab.url}/operator")
    no_sideways_scroll(tablet)
    tablet.get_by_role("link", name=robot).click()
    expect(tablet.get_by_role("region", name="Trial")).to_contain_text("iteration 1 of 6")
    trial_id = trial_id_on(tablet)
    distance = tablet.get_by_label("Distance walked (m)")
    stability = tablet.get_by_label("Stability (0 to 10)")
    distance.fill("1,234.5")
    stability.fill("7")
    expect(tablet.get_by_text("mixes a comma and a point")).to_be_visible()
    expect(tablet.get_by_test_id("entry-preview")).to_have_text("Nothing to record yet.")
    tablet.get_by_role("button", name="Submit score").click()
    expect(tablet.get_by_role("alert")).to_contain_text("mixes a comma and a point")
    assert trial_metrics(lab, trial_id) is None  # nothing was sent
    distance.fill("0,8")
    expect(tablet.get_by_test_id("entry-preview")).to_have_text(
        "Will record: 0.80 m, stability 7, did not fall"
    )
    no_sideways_scroll(tablet)
    tablet.get_by_role("button", name="Submit score").click()
    expect(tablet.get_by_role("region", name="Last entry")).to_contain_text(
        f"trial {trial_id} scored"
    )
    recorded = trial_metrics(lab, trial_id)
    assert (recorded["distance_m"], recorded["stability"], recorded["operator"]) == (
        0.8,
        7,
        operator,
    )

    # After a reload the last trial can still be corrected.
    tablet.reload()
    expect(tablet.get_by_role("button", name=f"Correct trial {trial_id}")).to_be_visible()

    # The trial page shows the entry; a correction there lands in the audit trail.
    tablet.goto(f"{lab.url}/trials/{trial_id}")
    expect(tablet.get_by_test_id("entry-distance")).to_have_text("0.80 m")
    tablet.get_by_role("button", name="Correct this entry…").click()
    correction = tablet.get_by_role("region", name="Correction")
    expect(correction).to_contain_text("Its iteration is still open")
    correction.get_by_label("Distance walked (m)").fill("0,95")
    correction.get_by_label("Stability (0 to 10)").fill("6,5")
    expect(correction.get_by_test_id("entry-preview")).to_have_text(
        "Will record: 0.95 m, stability 6.5, did not fall"
    )
    correction.get_by_role("button", name="Submit correction").click()
    expect(tablet.get_by_test_id("entry-distance")).to_have_text("0.95 m")
    trail = tablet.get_by_role("list", name="Audit trail")
    expect(trail.locator("li")).to_have_count(2)
    expect(trail.locator("li").first).to_contain_text("0.80 m, stability 7")
    expect(trail.locator("li").first).to_contain_text("replaced by a correction")
    expect(trail.locator("li").last).to_contain_text("0.95 m, stability 6.5")
    expect(trail.locator("li").last).to_contain_text("current: learned when the iteration closes")
    assert trial_metrics(lab, trial_id)["distance_m"] == 0.95

    # The campaign's trial table has the real columns.
    tablet.goto(f"{lab.url}/campaigns/{real_id}")
    trials = tablet.get_by_test_id("trial-table")
    expect(trials.locator("thead")).to_contain_text("Distance (m)")
    expect(trials.locator("thead")).not_to_contain_text("d_re")
    expect(trials.locator("tr", has_text=f"#{trial_id}")).to_contain_text(operator)

    # Paused by the admin: the operator page says so, and who can resume it.
    page.goto(f"{lab.url}/campaigns/{real_id}")
    page.get_by_role("button", name="Pause").click()
    expect(page.get_by_role("button", name="Resume")).to_be_visible()
    tablet.goto(f"{lab.url}/operator")
    tablet.get_by_role("link", name=robot).click()
    notice = tablet.get_by_test_id("paused-notice")
    expect(notice).to_contain_text(f"#{real_id}")
    expect(notice).to_contain_text("is paused")
    expect(notice).to_contain_text("a scientist or an admin resumes it")
    expect(tablet.get_by_text(f"No trial is waiting for {robot}.")).to_be_visible()
    no_sideways_scroll(tablet)


def test_an_american_tablet_records_a_decimal_comma_too(lab: Lab, american_tablet: Page) -> None:
    suffix = secrets.token_hex(3)
    with admin_api(lab) as api:
        user = {"username": f"op-us-{suffix}", "password": PASSWORD, "role": "operator"}
        api.post("/api/users", json=user).raise_for_status()
        robot = api.post("/api/robots", json={"name": f"Nao-us-{suffix}"}).json()
        spec = {
            "name": f"PG real {suffix}",
            "algorithm": "pg",
            "parameters": [{"name": "X_tot"}],
            "n_iter": 1,
            "task": {"kind": "line", "duration_s": 20},
            "robot_kind": "real",
            "robot_name": robot["name"],
            "real": {"stability_step": 0.5},
        }
        api.post("/api/campaigns", params={"start": True}, json=spec).raise_for_status()
    page = american_tablet
    log_in(page, lab, user["username"], PASSWORD)
    expect(page).to_have_url(f"{lab.url}/operator")
    page.get_by_role("link", name=robot["name"]).click()
    trial_id = trial_id_on(page)
    page.get_by_label("Distance walked (m)").fill("0,8")
    stability = page.get_by_label("Stability (0 to 10 in steps of 0.5)")
    stability.fill("7,3")
    expect(page.get_by_text("7.3 is between two steps")).to_be_visible()
    stability.fill("7,5")
    expect(page.get_by_test_id("entry-preview")).to_have_text(
        "Will record: 0.80 m, stability 7.5, did not fall"
    )
    page.get_by_role("button", name="Submit score").click()
    expect(page.get_by_role("region", name="Last entry")).to_contain_text("scored")
    recorded = trial_metrics(lab, trial_id)
    assert (recorded["distance_m"], recorded["stability"]) == (0.8, 7.5)


def test_the_campaign_list_fits_a_tablet_and_filters(lab: Lab, browser: Browser) -> None:
    suffix = secrets.token_hex(3)
    with admin_api(lab) as api:
        for algorithm in ("pg", "pgpr"):
            body = {"name": f"{algorithm.upper()} list {suffix}", "algorithm": algorithm}
            api.post("/api/campaigns", json=body).raise_for_status()
    context = browser.new_context(viewport=TABLET)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    log_in(page, lab)
    table = page.get_by_test_id("campaign-table")
    expect(table).to_contain_text(f"PGPR list {suffix}")
    no_sideways_scroll(page)
    page.get_by_label("Search by name or id").fill(f"list {suffix}")
    page.get_by_label("Algorithm").select_option("pgpr")
    expect(table.locator("tbody tr")).to_have_count(1)
    expect(table).to_contain_text(f"PGPR list {suffix}")
    page.get_by_label("Algorithm").select_option("")
    expect(table.locator("tbody tr")).to_have_count(2)
    expect(table.locator("tbody tr").first).to_contain_text("#")

    # The create form's name follows the algorithm until it is typed by hand.
    page.get_by_role("link", name="New campaign").first.click()
    name = page.locator('input[name="name"]')
    expect(name).to_have_value("PG, paper section 6.1")
    page.locator('select[name="algorithm"]').select_option("pgpr")
    expect(name).to_have_value("PGPR, paper section 6.1")
    name.fill("my walk")
    page.locator('select[name="algorithm"]').select_option("pg")
    expect(name).to_have_value("my walk")
    context.close()
