"""Lineage and housekeeping in real Chromium: Branch records the parent, both pages link each
other; a campaign is renamed, annotated, tagged and archived (gone from the list, kept)."""

from __future__ import annotations

import httpx
import pytest
from playwright.sync_api import Page, expect

from .lab import Lab

pytestmark = pytest.mark.browser

SPEC = {
    "name": "lineage parent",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],
    "n_iter": 1,
    "rewalks": 0,
    "task": {"kind": "circle", "duration_s": 2},
}


def test_branch_lineage_and_housekeeping(page: Page, lab: Lab) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        parent = api.post("/api/campaigns", json=SPEC).json()["id"]
    page.goto(f"{lab.url}/campaigns/{parent}")
    page.get_by_role("button", name="Branch").click()
    page.get_by_role("button", name="Create campaign").wait_for()
    page.locator('input[name="name"]').fill("lineage child")
    page.get_by_role("button", name="Create campaign").click()
    expect(page.get_by_role("heading", name="lineage child")).to_be_visible()
    child = int(page.url.rsplit("/", 1)[1])
    expect(page.get_by_test_id("lineage-parent")).to_contain_text(f"branch of #{parent}")
    page.get_by_test_id("lineage-parent").get_by_role("link").click()
    expect(page.get_by_role("heading", name="lineage parent")).to_be_visible()
    expect(page.get_by_test_id("lineage-children")).to_contain_text(f"#{child} lineage child")

    edit = page.get_by_test_id("campaign-edit")
    edit.locator("summary").click()
    edit.locator('input[name="campaign-name"]').fill("lineage parent, renamed")
    edit.locator('input[name="campaign-tags"]').fill("knee, v2")
    edit.locator('textarea[name="campaign-notes"]').fill("the left knee was loose")
    edit.get_by_role("button", name="Save").click()
    expect(page.get_by_role("heading", name="lineage parent, renamed")).to_be_visible()
    expect(page.get_by_test_id("campaign-tags")).to_have_text("kneev2")
    expect(page.get_by_test_id("campaign-notes")).to_have_text("the left knee was loose")
    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        study = api.post("/api/studies", json={"name": "knees", "description": ""}).json()["id"]
    page.reload()
    edit.locator("summary").click()
    edit.locator('select[name="campaign-study"]').select_option(label=f"#{study} knees")
    expect(page.get_by_test_id("campaign-study")).to_have_text(f"study #{study}")
    edit.get_by_role("button", name="Archive").click()
    expect(page.get_by_test_id("campaign-archived")).to_be_visible()
    page.get_by_role("link", name="Campaigns", exact=True).click()
    expect(page.get_by_role("link", name="lineage child", exact=True)).to_be_visible()
    expect(page.get_by_role("link", name="lineage parent, renamed", exact=True)).to_have_count(0)
    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        kept = api.get(f"/api/campaigns/{parent}").json()
    assert kept["archived_at"] is not None and kept["tags"] == ["knee", "v2"]
    assert kept["study_id"] == study
