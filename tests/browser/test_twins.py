"""Robot twins in the browser, in real Chromium: the Robots page registers a twin (seed,
asymmetric), marks it "twin: results are simulated", refuses a seed that is not a whole number,
and the twin's operator page carries the banner (a real robot's does not)."""

from __future__ import annotations

import secrets

import pytest
from playwright.sync_api import Page, expect

from .lab import Lab
from .operators import admin_api

pytestmark = pytest.mark.browser


def test_register_a_twin_and_see_it_marked_simulated(lab: Lab, page: Page) -> None:
    suffix = secrets.token_hex(3)
    twin, real = f"Nao-twin-{suffix}", f"Nao-real-{suffix}"
    page.get_by_role("link", name="Robots").click()
    form = page.get_by_role("form", name="Register a robot")
    form.get_by_label("Name").fill(twin)
    form.get_by_label("Simulated twin").check()
    form.get_by_label("Twin seed").fill("3,4")
    form.get_by_role("button", name="Register robot").click()
    expect(form).to_contain_text("Enter the twin's seed")
    form.get_by_label("Twin seed").fill("34")
    expect(form.get_by_label("Left and right legs drawn apart (asymmetric)")).to_be_checked()
    form.get_by_role("button", name="Register robot").click()
    expect(form.get_by_role("status")).to_contain_text(f"Registered {twin}")
    expect(form.get_by_role("status")).to_contain_text("a simulated twin")
    form.get_by_label("Name").fill(real)
    form.get_by_role("button", name="Register robot").click()
    expect(form.get_by_role("status")).to_contain_text(f"Registered {real}")

    table = page.get_by_test_id("robot-table")
    twin_row = table.locator("tr", has_text=twin)
    expect(twin_row.get_by_test_id("twin-mark")).to_have_text("twin: results are simulated")
    expect(table.locator("tr", has_text=real).get_by_test_id("twin-mark")).to_have_count(0)

    with admin_api(lab) as api:
        robots = {r["name"]: r for r in api.get("/api/robots").json()}
        assert robots[twin]["twin"] is True and robots[real]["twin"] is False
        profile = api.get(f"/api/robots/{robots[twin]['id']}/twin").json()
        assert profile["seed"] == 34 and profile["asymmetric"] is True

    # The operator pages: the twin marked in the list, its own page under the banner.
    page.goto(f"{lab.url}/operator")
    expect(page.locator("a", has_text=twin).get_by_test_id("twin-mark")).to_be_visible()
    page.goto(f"{lab.url}/operator/robots/{robots[twin]['id']}")
    expect(page.get_by_test_id("twin-banner")).to_contain_text("twin: results are simulated")
    page.goto(f"{lab.url}/operator/robots/{robots[real]['id']}")
    expect(page.get_by_role("heading", name=real)).to_be_visible()
    expect(page.get_by_test_id("twin-banner")).to_have_count(0)
