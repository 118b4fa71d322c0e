"""One iteration of a twin campaign scored through the operator page in real Chromium: the
emulated operator walks each trial on the twin and decides the entry (its stated rules), a person's
hands type it into the page, and the audit trail holds exactly what was typed."""

from __future__ import annotations

import secrets

import pytest
from playwright.sync_api import Page, expect

from backend.client import Client
from backend.reproduction.emulated_operator import Emulator, Rates

from .conftest import log_in
from .lab import Lab
from .operators import OPERATOR_PASSWORD, admin_api, start_real_campaign

pytestmark = pytest.mark.browser


def test_one_iteration_of_a_twin_campaign_is_scored_through_the_operator_page(
    lab: Lab, browser_page: Page
) -> None:
    suffix = secrets.token_hex(3)
    user = {"username": f"op-{suffix}", "password": OPERATOR_PASSWORD, "role": "operator"}
    with admin_api(lab) as admin:
        admin.post("/api/users", json=user).raise_for_status()
        made = admin.post(
            "/api/robots",
            json={"name": f"Nao-{suffix}", "twin": {"seed": 34, "asymmetric": True}},
        )
        made.raise_for_status()
        robot = made.json()
    assert robot["twin"] is True
    campaign = start_real_campaign(
        lab, robot["name"], n_iter=1, task={"kind": "line", "duration_s": 2.0}
    )

    page = browser_page
    log_in(page, lab, user["username"], OPERATOR_PASSWORD)
    page.get_by_role("link", name="Operator").click()
    page.get_by_role("link", name=robot["name"]).click()
    trial_region = page.get_by_role("region", name="Trial")
    typed: dict[int, tuple[float, float, bool]] = {}
    with Client.login(lab.url, user["username"], OPERATOR_PASSWORD) as client:
        emulator = Emulator(client, robot["name"], seed=3, rates=Rates(mistype=0.0, invalid=0.0))
        for k in (1, 2):
            expect(trial_region).to_contain_text(f"iteration 1 of 1, policy {k} of 2")
            head = emulator.queue().next_trial
            assert head is not None
            decision = emulator.decide(head)
            entry = decision.typed
            assert entry is not None and entry == decision.right
            page.get_by_label("Distance walked (m)").fill(f"{entry.distance_m:.2f}")
            page.get_by_label("Stability (0 to 10)").fill(f"{entry.stability:g}")
            page.get_by_label("The robot fell").set_checked(entry.fell)
            expect(page.get_by_test_id("entry-preview")).to_contain_text(
                f"{entry.distance_m:.2f} m, stability {entry.stability:g}"
            )
            page.get_by_role("button", name="Submit score").click()
            typed[head.id] = (entry.distance_m, entry.stability, entry.fell)
            if k == 1:
                expect(page.get_by_role("region", name="Last entry")).to_contain_text("scored")
        expect(page.get_by_text(f"Campaign #{campaign['id']} is finished")).to_be_visible()

        for trial_id, values in typed.items():
            trail = client.trial_scores(trial_id)
            assert [(r.distance_m, r.stability, r.fell, r.operator) for r in trail] == [
                (*values, user["username"])
            ]
            assert trail[0].applied
        assert client.campaign_out(campaign["id"]).status == "finished"

        # every page of a twin's campaign says that its results are simulated
        assert client.campaign_out(campaign["id"]).robot_twin
        first = min(typed)
        for path in (
            f"/campaigns/{campaign['id']}",
            f"/campaigns/{campaign['id']}/analysis",
            f"/trials/{first}",
        ):
            page.goto(lab.url + path)
            expect(page.get_by_test_id("twin-banner")).to_contain_text("results are simulated")
        page.goto(lab.url + "/")  # the campaign list
        row = page.locator(f'tr[data-campaign-id="{campaign["id"]}"]')
        expect(row.get_by_test_id("twin-mark")).to_be_visible()
