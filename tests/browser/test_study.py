"""A study's page in real Chromium: two small campaigns made in a study through the API, run by
the lab's worker; the page shows their re-walked curves' mean ± sd across the sessions."""

from __future__ import annotations

import statistics
import time

import httpx
import pytest
from playwright.sync_api import Page, expect
from server.support import REQUEST_TIMEOUT_S

from .lab import Lab

pytestmark = pytest.mark.browser

N_ITER = 2
REWALKS = 2
RUN_TIMEOUT_S = 240.0


def small_spec(name: str, seed: int) -> dict[str, object]:
    """PG on one learned parameter (p = 2 policies an iteration), 2 s walks, 2 re-walks each."""
    return {
        "name": name,
        "algorithm": "pg",
        "seed": seed,
        "n_iter": N_ITER,
        "rewalks": REWALKS,
        "parameters": [{"name": "X_tot"}],
        "task": {"kind": "circle", "duration_s": 2},
    }


def test_the_study_page_shows_the_sessions_mean_and_sd(page: Page, lab: Lab) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=REQUEST_TIMEOUT_S) as api:
        study = api.post("/api/studies", json={"name": "two sessions", "description": "PG twice"})
        study.raise_for_status()
        study_id = study.json()["id"]
        ids = []
        for seed in (1, 2):
            made = api.post(
                "/api/campaigns",
                params={"study_id": study_id, "start": True},
                json=small_spec(f"session {seed}", seed),
            )
            made.raise_for_status()
            ids.append(made.json()["id"])
        deadline = time.monotonic() + RUN_TIMEOUT_S
        while time.monotonic() < deadline:
            detail = api.get(f"/api/studies/{study_id}").json()
            if all(c["status"] == "finished" for c in detail["campaigns"]):
                break
            time.sleep(0.5)
        else:
            pytest.fail(f"the study's campaigns did not finish: {detail['campaigns']}")
        curves = []
        for campaign_id in ids:
            (run,) = api.get(f"/api/campaigns/{campaign_id}/runs").json()
            iterations = api.get(f"/api/campaigns/{campaign_id}/iterations").json()
            curves.append([run["x0_fitness"], *(it["x_fitness"] for it in iterations)])
    assert detail["campaign_ids"] == ids
    means = [statistics.fmean(values) for values in zip(*curves, strict=True)]
    sds = [statistics.stdev(values) for values in zip(*curves, strict=True)]

    # From the nav's Studies list to the study.
    page.get_by_role("link", name="Studies", exact=True).click()
    page.locator(f'tr[data-study-id="{study_id}"]').get_by_role("link", name="two sessions").click()
    expect(page.get_by_role("heading", name="two sessions")).to_be_visible()

    chart = page.get_by_test_id("sessions-PG")
    expect(chart.locator('path[data-testid="sessions-band"]')).to_have_count(1)
    points = chart.get_by_test_id("sessions-mean-point")
    expect(points).to_have_count(N_ITER + 1)
    for k in range(N_ITER + 1):
        point = points.nth(k)
        assert float(point.get_attribute("data-mean") or "nan") == pytest.approx(means[k])
        assert float(point.get_attribute("data-sd") or "nan") == pytest.approx(sds[k])
        assert point.get_attribute("data-sessions") == "2"

    table = page.get_by_test_id("sessions-table")
    expect(table.locator("tbody tr")).to_have_count(N_ITER + 1)
    expect(table.get_by_test_id("sessions-mean")).to_have_text([f"{m:.3f}" for m in means])
    expect(table.get_by_test_id("sessions-sd")).to_have_text([f"{s:.3f}" for s in sds])

    campaigns = page.get_by_test_id("study-campaigns")
    expect(campaigns.locator("tbody tr")).to_have_count(2)
    for c in detail["campaigns"]:
        row = campaigns.locator(f'tr[data-campaign-id="{c["id"]}"]')
        expect(row.get_by_test_id("best-x")).to_have_text(f"{c['best_fitness']:.3f}")
        expect(row).to_contain_text("finished")
        expect(row.get_by_test_id("experiments")).to_have_text(str(N_ITER * 2))

    # A campaign of the study links back to it.
    campaigns.get_by_role("link", name="session 1").click()
    expect(page.get_by_test_id("campaign-study")).to_have_attribute("href", f"/studies/{study_id}")
    plot = "document.querySelector('[data-testid=x-plot]')"
    drawn = f"(n) => JSON.parse({plot}?.dataset.x ?? '[]').length === n"
    page.wait_for_function(drawn, arg=N_ITER + 1)  # the campaign's curve drew X^0 .. X^N
