"""Accounts in real Chromium: change your own password, log out (the session's token is refused
by the server afterwards), and an admin's password reset."""

from __future__ import annotations

import httpx
import pytest
from playwright.sync_api import Browser, Page, expect
from server.support import REQUEST_TIMEOUT_S

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab

pytestmark = pytest.mark.browser


def _me(lab: Lab, token: str) -> int:
    headers = {"Authorization": f"Bearer {token}"}
    return httpx.get(
        f"{lab.url}/api/auth/me", headers=headers, timeout=REQUEST_TIMEOUT_S
    ).status_code


def _logs_in(lab: Lab, username: str, password: str) -> bool:
    body = {"username": username, "password": password}
    return (
        httpx.post(f"{lab.url}/api/auth/login", json=body, timeout=REQUEST_TIMEOUT_S).status_code
        == 200
    )


def test_change_password_log_out_and_reset(browser: Browser, page: Page, lab: Lab) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    body = {"username": "carol", "password": "carol-first", "role": "scientist"}
    httpx.post(
        f"{lab.url}/api/users", json=body, headers=headers, timeout=REQUEST_TIMEOUT_S
    ).raise_for_status()

    context = browser.new_context(viewport={"width": 1024, "height": 768})
    carol = context.new_page()
    carol.set_default_timeout(PAGE_DEADLINE_MS)
    log_in(carol, lab, "carol", "carol-first")
    carol.get_by_role("link", name="carol").click()
    form = carol.get_by_role("form", name="Change your password")
    form.get_by_label("Current password").fill("not-mine-at-all")
    form.get_by_label("New password", exact=False).first.fill("carol-second")
    form.get_by_label("New password, again").fill("carol-second")
    form.get_by_role("button", name="Change password").click()
    expect(form.get_by_role("alert")).to_contain_text("not your current password")
    form.get_by_label("Current password").fill("carol-first")
    form.get_by_role("button", name="Change password").click()
    expect(form.get_by_role("status")).to_contain_text("Password changed")
    assert not _logs_in(lab, "carol", "carol-first") and _logs_in(lab, "carol", "carol-second")

    token = carol.evaluate("localStorage.getItem('stridelab.token')")
    assert isinstance(token, str) and _me(lab, token) == 200
    carol.get_by_role("button", name="Log out").click()
    expect(carol.get_by_role("button", name="Log in")).to_be_visible()
    assert _me(lab, token) == 401  # revoked on the server, not only forgotten by the page
    context.close()

    page.get_by_role("link", name="Users").click()
    row = page.locator('tr[data-username="carol"]')
    page.once("dialog", lambda dialog: dialog.accept())
    row.get_by_role("button", name="Reset password").click()
    shown = row.get_by_test_id("reset-password")
    expect(shown).to_be_visible()
    password = shown.inner_text().strip()
    assert _logs_in(lab, "carol", password) and not _logs_in(lab, "carol", "carol-second")
