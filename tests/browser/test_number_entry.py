"""One number entry in every form, in real Chromium under it-IT and en-US: the create form (with a
real robot's scoring scale), the branch form, the hand-off and the operator's score read "0,05"
as 0.05, refuse a thousands group ("1,000") and mixed separators ("1.000,5") in words and send
nothing then; what reaches the server is read back from the API (the stored spec, the entry)."""

from __future__ import annotations

import re
import secrets
from collections.abc import Iterator
from typing import Any

import pytest
from playwright.sync_api import Browser, Page, expect

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab
from .operators import OPERATOR_PASSWORD, admin_api, finished_simulated_campaign, prepare

pytestmark = pytest.mark.browser

LOCALES = ["it-IT", "en-US"]


@pytest.fixture(params=LOCALES)
def localised(request: pytest.FixtureRequest, browser: Browser) -> Iterator[Page]:
    """A page in the locale's browser context (not yet logged in)."""
    context = browser.new_context(locale=request.param, viewport={"width": 1280, "height": 900})
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    yield page
    context.close()


@pytest.fixture(scope="module")
def robot(lab: Lab) -> str:
    with admin_api(lab) as api:
        name = f"Nao-num-{secrets.token_hex(4)}"
        api.post("/api/robots", json={"name": name}).raise_for_status()
    return name


@pytest.fixture(scope="module")
def finished_simulated(lab: Lab) -> int:
    campaign_id: int = finished_simulated_campaign(lab)["id"]
    return campaign_id


def stored_spec(lab: Lab, campaign_id: int) -> dict[str, Any]:
    with admin_api(lab) as api:
        spec: dict[str, Any] = api.get(f"/api/campaigns/{campaign_id}").json()["spec"]
    return spec


def x_tot(spec: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = next(p for p in spec["parameters"] if p["name"] == "X_tot")
    return row


def campaign_count(lab: Lab) -> int:
    with admin_api(lab) as api:
        return len(api.get("/api/campaigns").json())


def field(page: Page, path: str) -> Any:
    return page.locator(f'input[name="{path}"]')


def note(page: Page, path: str) -> Any:
    return page.locator(f'[data-note-for="{path}"]')


def campaign_id_of(page: Page) -> int:
    page.wait_for_url(re.compile(r"/campaigns/\d+$"))
    return int(page.url.rsplit("/", 1)[1])


def test_the_create_and_branch_forms_read_a_decimal_comma(
    lab: Lab, localised: Page, robot: str
) -> None:
    page = localised
    log_in(page, lab)
    page.goto(f"{lab.url}/campaigns/new")
    name = f"comma {secrets.token_hex(3)}"
    field(page, "name").fill(name)
    page.locator('select[name="robot_kind"]').select_option("real")
    page.locator('select[name="robot_name"]').select_option(label=robot)
    field(page, "eta").fill("0,05")
    expect(note(page, "eta")).to_have_text("sends 0.05")
    field(page, "parameters.X_tot.eps").fill("0,004")
    expect(note(page, "parameters.X_tot.eps")).to_have_text("sends 0.004")
    field(page, "real.stability_step").fill("0,5")
    field(page, "real.fall_penalty").fill("12,5")

    # A thousands group and mixed separators are refused at their fields; nothing is sent.
    field(page, "n_iter").fill("1,000")
    expect(note(page, "n_iter")).to_contain_text("could be 1.000 or 1000")
    field(page, "task.duration_s").fill("1.000,5")
    expect(note(page, "task.duration_s")).to_contain_text("mixes a comma and a point")
    expect(field(page, "task.duration_s")).to_have_attribute("aria-invalid", "true")
    before = campaign_count(lab)
    page.get_by_label("start it at once").uncheck()
    page.get_by_role("button", name="Create campaign").click()
    expect(page.get_by_role("alert").first).to_contain_text(
        "Nothing was sent: some numbers cannot be read"
    )
    assert campaign_count(lab) == before

    field(page, "n_iter").fill("2")
    field(page, "task.duration_s").fill("7,5")
    page.get_by_role("button", name="Create campaign").click()
    created = campaign_id_of(page)
    spec = stored_spec(lab, created)
    assert (spec["name"], spec["eta"], spec["n_iter"]) == (name, 0.05, 2)
    assert spec["task"]["duration_s"] == 7.5
    assert x_tot(spec)["eps"] == 0.004
    assert (spec["real"]["stability_step"], spec["real"]["fall_penalty"]) == (0.5, 12.5)

    # The branch form: the parent's spec (its scale too), the same reader.
    page.goto(f"{lab.url}/campaigns/new?from={created}")
    expect(page.get_by_role("heading", name="Branch a campaign")).to_be_visible()
    expect(field(page, "real.stability_step")).to_have_value("0.5")
    field(page, "parameters.X_tot.initial").fill("0,06")
    field(page, "seed").fill("1,000")
    expect(note(page, "seed")).to_contain_text("could be 1.000 or 1000")
    field(page, "seed").fill("2,5")
    expect(note(page, "seed")).to_contain_text("not a whole number")
    before = campaign_count(lab)
    page.get_by_role("button", name="Create campaign").click()
    expect(page.get_by_role("alert").first).to_contain_text("Nothing was sent")
    assert campaign_count(lab) == before
    field(page, "seed").fill("7")
    field(page, "eta").fill("0,1")
    page.get_by_role("button", name="Create campaign").click()
    branched = campaign_id_of(page)
    assert branched != created
    spec = stored_spec(lab, branched)
    assert (spec["eta"], spec["seed"], x_tot(spec)["initial"]) == (0.1, 7, 0.06)
    assert (spec["task"]["duration_s"], spec["real"]["stability_step"]) == (7.5, 0.5)


def test_the_hand_off_reads_a_decimal_comma_and_sets_the_scale(
    lab: Lab, localised: Page, robot: str, finished_simulated: int
) -> None:
    page = localised
    log_in(page, lab)
    page.goto(f"{lab.url}/campaigns/{finished_simulated}/handoff")
    page.get_by_label("Robot").select_option(label=robot)
    preview = page.get_by_test_id("handoff-preview")
    expect(preview).to_contain_text(f"on {robot}")
    field(page, "eta").fill("0,02")
    field(page, "task.duration_s").fill("7,5")
    expect(note(page, "task.duration_s")).to_have_text("sends 7.5")
    field(page, "real.stability_step").fill("0,5")
    field(page, "real.fall_penalty").fill("12,5")
    expect(preview).to_contain_text("a straight walk of 7.5 s")

    create = page.get_by_role("button", name="Create the real campaign")
    field(page, "n_iter").fill("1,000")
    expect(note(page, "n_iter")).to_contain_text("could be 1.000 or 1000")
    expect(page.get_by_role("alert")).to_contain_text("Nothing is previewed or sent")
    expect(create).to_be_disabled()
    field(page, "n_iter").fill("3")
    field(page, "eta").fill("1.000,5")
    expect(note(page, "eta")).to_contain_text("mixes a comma and a point")
    expect(create).to_be_disabled()
    field(page, "eta").fill("0,02")
    expect(preview).to_contain_text("3 iterations")
    page.get_by_label("start it at once").uncheck()
    create.click()
    made = campaign_id_of(page)
    spec = stored_spec(lab, made)
    assert (spec["eta"], spec["n_iter"], spec["task"]["duration_s"]) == (0.02, 3, 7.5)
    assert (spec["real"]["stability_step"], spec["real"]["fall_penalty"]) == (0.5, 12.5)
    assert spec["robot_name"] == robot


def test_the_score_form_reads_a_comma_and_refuses_a_thousands_group(
    lab: Lab, localised: Page
) -> None:
    made = prepare(lab)
    page = localised
    log_in(page, lab, made["user"]["username"], OPERATOR_PASSWORD)
    page.get_by_role("link", name=made["robot"]["name"]).click()
    heading = page.get_by_role("region", name="Trial").get_by_role("heading").inner_text()
    trial_id = int(heading.split()[1])
    form = page.get_by_role("region", name="Score")
    form.get_by_label("Distance walked (m)").fill("1,000")
    form.get_by_label("Stability (0 to 10)").fill("7")
    expect(note(page, "distance_m")).to_contain_text("could be 1.000 or 1000")
    expect(form.get_by_test_id("entry-preview")).to_have_text("Nothing to record yet.")
    form.get_by_role("button", name="Submit score").click()
    expect(form.get_by_role("alert")).to_contain_text("could be 1.000 or 1000")
    with admin_api(lab) as api:
        assert api.get(f"/api/trials/{trial_id}").json()["metrics"] is None  # nothing sent
    form.get_by_label("Distance walked (m)").fill("0,05")
    expect(note(page, "distance_m")).to_have_text("sends 0.05")
    expect(form.get_by_test_id("entry-preview")).to_have_text(
        "Will record: 0.05 m, stability 7, did not fall"
    )
    form.get_by_role("button", name="Submit score").click()
    expect(page.get_by_role("region", name="Last entry")).to_contain_text(
        f"trial {trial_id} scored"
    )
    with admin_api(lab) as api:
        metrics = api.get(f"/api/trials/{trial_id}").json()["metrics"]
    assert (metrics["distance_m"], metrics["stability"]) == (0.05, 7)
