"""The operator page as three steps on a tablet (1024 x 768 and 768 x 1024), in real Chromium:
the set to load on the first screen with the values changed since the robot's last run marked,
the timer's end said in words, every answer in view after an invalid run and after an
iteration's last entry, a correction that starts from the current entry (so a fall is kept), the
campaign's end said as such, and no last entry of another campaign after a reload."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Browser, Locator, Page, ViewportSize, expect

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab
from .operators import OPERATOR_PASSWORD, admin_api, prepare, start_real_campaign

pytestmark = pytest.mark.browser

VIEWPORTS: dict[str, tuple[ViewportSize, str]] = {
    "1024x768": ({"width": 1024, "height": 768}, "en-US"),
    "768x1024": ({"width": 768, "height": 1024}, "it-IT"),
}


@pytest.fixture(params=list(VIEWPORTS))
def tablet(request: pytest.FixtureRequest, browser: Browser) -> Iterator[Page]:
    viewport, locale = VIEWPORTS[request.param]
    context = browser.new_context(viewport=viewport, locale=locale, has_touch=True)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    yield page
    context.close()


def trial_on(page: Page) -> int:
    heading = page.get_by_role("region", name="Trial").get_by_role("heading").inner_text()
    return int(heading.split()[1])


def fully_in_view(page: Page, locator: Locator) -> None:
    box = locator.bounding_box()
    viewport = page.viewport_size
    assert box is not None and viewport is not None
    assert box["y"] >= 0 and box["y"] + box["height"] <= viewport["height"], (box, viewport)


def marked_rows_match_the_api(page: Page, lab: Lab, before_id: int, trial_id: int) -> None:
    """Step 1 marks exactly the parameters whose value differs from the robot's last run."""
    with admin_api(lab) as api:
        before = api.get(f"/api/operator/trials/{before_id}").json()["parameters"]
        now = api.get(f"/api/operator/trials/{trial_id}").json()["parameters"]
    changed = sorted(name for name, value in now.items() if abs(value - before[name]) > 1e-9)
    rows = page.get_by_test_id("set-to-load").locator("tr[data-changed='true']")
    expect(rows).to_have_count(len(changed))
    assert sorted(r.get_attribute("data-parameter") or "" for r in rows.all()) == changed
    note = page.get_by_test_id("set-changes")
    if changed:
        expect(note).to_contain_text(f"{len(changed)} of {len(now)} values changed")
    else:
        expect(note).to_contain_text("nothing to change")
    expect(note).to_contain_text(f"trial {before_id}, the robot's last run")


def score(page: Page, distance: str, stability: str, fell: bool = False) -> None:
    form = page.get_by_role("region", name="Score")
    form.get_by_label("Distance walked (m)").fill(distance)
    form.get_by_label("Stability (0 to 10)").fill(stability)
    form.get_by_label("The robot fell").set_checked(fell)
    form.get_by_role("button", name="Submit score").click()


def shot(page: Page, name: str) -> None:
    """With ``STRIDELAB_SHOT_DIR=dir``, the screen as the operator sees it."""
    if folder := os.environ.get("STRIDELAB_SHOT_DIR"):
        size = page.viewport_size or {"width": 0, "height": 0}
        page.screenshot(
            path=str(Path(folder) / f"operator-{size['width']}x{size['height']}-{name}.png")
        )


def test_the_operator_page_goes_step_by_step(lab: Lab, tablet: Page) -> None:
    page = tablet
    # Two iterations of p = 2 trials of a 2 s walk (a walk is at least the stand and the ramp).
    made = prepare(lab, task={"kind": "line", "duration_s": 2})
    robot, campaign = made["robot"], made["campaign"]
    log_in(page, lab, made["user"]["username"], OPERATOR_PASSWORD)
    page.get_by_role("link", name=robot["name"]).click()
    answer = page.get_by_role("region", name="Last entry")
    step1 = page.get_by_role("region", name="Step 1: load the set")

    # Step 1 first: the whole set to load is on the first screen.
    expect(step1.get_by_role("heading")).to_contain_text("1. Load trial")
    expect(page.get_by_test_id("set-changes")).to_have_text(
        "The robot's first run: load every value."
    )
    fully_in_view(page, page.get_by_test_id("set-to-load"))
    shot(page, "first")
    first = trial_on(page)

    # Step 2: the timer says when the walk's 2 s are over.
    walk = page.get_by_role("region", name="Step 2: walk")
    walk.get_by_role("button", name="Start").click()
    expect(walk.get_by_label("Timer")).to_have_attribute("data-state", "over")
    expect(walk.get_by_role("alert")).to_contain_text("Time is up: 2 s")
    walk.get_by_role("button", name="Stop").click()
    expect(walk.get_by_label("Timer")).to_have_attribute("data-state", "stopped")
    expect(walk.get_by_role("alert")).to_have_count(0)

    # An invalid run: its answer and the next step stay in view; the set is the same one.
    page.get_by_role("button", name="Mark invalid…").click()
    page.get_by_label("Why does this run not count?").fill("the battery died")
    page.get_by_role("button", name="Mark invalid", exact=True).click()
    expect(answer).to_contain_text(f"trial {first} invalidated")
    expect(answer).to_contain_text("the same set again")
    expect(answer).to_be_in_viewport(ratio=1)
    expect(step1).to_be_in_viewport()
    again = trial_on(page)
    assert again != first
    marked_rows_match_the_api(page, lab, first, again)

    score(page, "0,8", "7")
    expect(answer).to_contain_text(f"trial {again} scored")
    expect(answer).to_contain_text("policy 2 of 2")
    second = trial_on(page)
    marked_rows_match_the_api(page, lab, again, second)

    # The iteration's last entry: the answer and the next iteration's first trial in view.
    score(page, "1,1", "6")
    expect(answer).to_contain_text("iteration 1 is complete and the campaign advanced")
    expect(answer).to_contain_text("iteration 2's first trial")
    expect(answer).to_be_in_viewport(ratio=1)
    expect(step1).to_be_in_viewport()
    third = trial_on(page)
    marked_rows_match_the_api(page, lab, second, third)
    shot(page, "advanced")

    # A fall, then a correction of the distance only: it starts from the entry, the fall stays.
    score(page, "0,9", "5", fell=True)
    expect(answer).to_contain_text(f"trial {third} scored")
    answer.get_by_role(
        "button", name=f"Correct trial {third} of campaign #{campaign['id']}"
    ).click()
    correction = page.get_by_role("region", name="Correction")
    expect(correction.get_by_role("heading")).to_have_text(
        f"Correcting trial {third} of campaign #{campaign['id']}"
    )
    expect(correction.get_by_label("Distance walked (m)")).to_have_value("0.9")
    expect(correction.get_by_label("The robot fell")).to_be_checked()
    shot(page, "correction")
    correction.get_by_label("Distance walked (m)").fill("1,05")
    expect(correction.get_by_test_id("entry-preview")).to_have_text(
        "Will record: 1.05 m, stability 5, fell"
    )
    correction.get_by_role("button", name="Submit correction").click()
    expect(answer).to_contain_text(f"trial {third} corrected")
    expect(answer).to_be_in_viewport(ratio=1)
    with admin_api(lab) as api:
        metrics = api.get(f"/api/trials/{third}").json()["metrics"]
    assert (metrics["distance_m"], metrics["stability"], metrics["fell"]) == (1.05, 5, True)

    # The campaign's last entry: it says the campaign is finished, and offers no next trial.
    score(page, "1", "8")
    expect(answer).to_contain_text(f"campaign #{campaign['id']} is finished")
    expect(answer).to_contain_text("all 2 iterations are scored")
    expect(answer).not_to_contain_text("Next")
    expect(answer).to_be_in_viewport(ratio=1)
    expect(page.get_by_role("region", name="Trial")).to_have_count(0)

    # A new campaign on the robot: after a reload, no last entry of the finished one.
    newer = start_real_campaign(lab, robot["name"])
    page.reload()
    expect(page.get_by_role("region", name="Trial")).to_contain_text(f"(#{newer['id']})")
    expect(answer).to_have_count(0)
