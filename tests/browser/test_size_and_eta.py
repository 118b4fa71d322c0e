"""Size and time in real Chromium: the create form says how many trials its campaign makes
(and about how long), and warns when a set-up and seed repeat a campaign; a running campaign's
page and the list show its ETA."""

from __future__ import annotations

import time

import httpx
import pytest
from playwright.sync_api import Page, expect

from .lab import Lab

pytestmark = pytest.mark.browser

# 500 iterations of 2 policies + 2 re-walks, 60 s walks: 2,002 trials. The lab's one worker
# walks at most about 103 simulated s per wall s (docs/benchmarks.md, the fastest model yet), so
# they take over 1,100 s, beyond all of this test's waits (120 s + 8 page waits of 60 s): the
# campaign is still running when the list is read (10 iterations of 2 s walks once finished
# first, in CI). The test cancels it.
LONG = {
    "name": "eta",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}],
    "n_iter": 500,
    "rewalks": 2,
    "task": {"kind": "circle", "duration_s": 60},
}


def test_the_form_sizes_the_campaign_and_the_pages_show_its_eta(page: Page, lab: Lab) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        defaults = api.get("/api/campaigns/defaults").json()
        size = api.post("/api/campaigns/estimate", json=defaults).json()
    page.get_by_role("link", name="New campaign").first.click()
    shown = page.get_by_test_id("campaign-trials")
    expect(shown).to_have_text(f"{'' if size['exact'] else 'up to '}{size['trials']} trials")
    expect(page.get_by_test_id("campaign-size")).to_contain_text(
        f"{size['policies']} policy trials + {size['rewalks']} re-walks"
    )

    expect(page.get_by_test_id("campaign-repeats")).to_have_count(0)  # a fresh seed
    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        example = api.get("/api/examples").json()[0]
        repeated = api.post("/api/campaigns", json=example["spec"]).json()["id"]
    page.get_by_role("button", name=example["name"], exact=True).click()  # its set-up and seed
    expect(page.get_by_test_id("campaign-repeats")).to_contain_text(f"#{repeated}")

    with httpx.Client(base_url=lab.url, headers=headers, timeout=30) as api:
        campaign_id = api.post("/api/campaigns", params={"start": True}, json=LONG).json()["id"]
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if api.get(f"/api/campaigns/{campaign_id}/eta").json()["eta_s"] is not None:
                break
            time.sleep(0.2)
        else:
            pytest.fail("no ETA: no trial of the campaign was measured")
        try:
            # Now the form times a campaign too: the lab has walked trials.
            page.reload()
            expect(page.get_by_test_id("campaign-size")).to_contain_text("worker connected")
            expect(page.get_by_test_id("campaign-size")).to_contain_text("about ")
            page.goto(f"{lab.url}/campaigns/{campaign_id}")
            expect(page.get_by_test_id("campaign-eta")).to_contain_text("ETA about")
            expect(page.get_by_test_id("campaign-eta")).to_contain_text("trials left")
            page.get_by_role("link", name="Campaigns", exact=True).click()
            row = page.locator("tr", has=page.get_by_role("link", name="eta", exact=True))
            expect(row.get_by_test_id("eta")).to_contain_text("ETA about")
        finally:
            api.post(f"/api/campaigns/{campaign_id}/cancel")
