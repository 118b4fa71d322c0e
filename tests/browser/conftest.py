"""Shared browser fixtures: a real lab for the process's browser tests, headless Debian
Chromium per test module, and a page.

The lab is one per pytest process (`make test` runs all the browser tests in one process): each
test makes its own campaigns, users and robots (random or its own names), waits for the
simulated campaigns it starts or cancels them, and reads only what it made, so no test depends on
another's data or on their order. A module that needs a lab of its own (other settings, a server
it restarts) defines its own ``lab``. The browser is closed at each module's end, so a module may
also drive Playwright its own way."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Browser, Page, expect, sync_playwright

from .lab import CHROMIUM_ARGS, PAGE_DEADLINE_MS, Lab, chromium_path, running_lab

expect.set_options(timeout=PAGE_DEADLINE_MS)  # Playwright's default is 5 s


@pytest.fixture(scope="session")
def lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Lab]:
    if not Path(chromium_path()).exists():
        pytest.fail(f"no Chromium at {chromium_path()}: `make chromium`, or set STRIDELAB_CHROMIUM")
    with running_lab(tmp_path_factory.mktemp("lab")) as running:
        yield running


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


@pytest.fixture
def browser_page(browser: Browser) -> Iterator[Page]:
    """A page in a fresh browser context (no session)."""
    context = browser.new_context(viewport={"width": 1400, "height": 900}, accept_downloads=True)
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    yield page
    context.close()


@pytest.fixture
def page(browser_page: Page, lab: Lab) -> Iterator[Page]:
    """A page logged in as the admin, on the campaign list; at the end, no request of the test
    was refused by the Content-Security-Policy."""
    console: list[str] = []
    browser_page.on("console", lambda message: console.append(message.text))
    log_in(browser_page, lab)
    yield browser_page
    refused = [t for t in console if "Content Security Policy" in t or "Refused to" in t]
    assert not refused, refused


def log_in(page: Page, lab: Lab, username: str | None = None, password: str | None = None) -> None:
    """Log in from the start page; the admin lands on the campaign list (an operator, on the
    operator page)."""
    page.goto(f"{lab.url}/")
    page.get_by_label("User name").fill(username or lab.username)
    page.get_by_label("Password").fill(password or lab.password)
    page.get_by_role("button", name="Log in").click()
    page.get_by_role("button", name="Log out").wait_for()
    if username is None:
        page.get_by_role("heading", name="Campaigns").wait_for()
