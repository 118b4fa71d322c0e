"""/api/docs works in headless Chromium under the lab's Content-Security-Policy, and loads
nothing from anywhere but the lab."""

from __future__ import annotations

from pathlib import Path

import pytest
from playwright.sync_api import Browser
from server.test_limits import serve

from backend.core.config import Settings

pytestmark = pytest.mark.browser


def test_the_api_docs_render_from_the_labs_own_files(
    browser: Browser, sqlite_database_url: str, tmp_path: Path
) -> None:
    settings = Settings(database_url=sqlite_database_url, var_dir=tmp_path / "var")
    with serve(settings, tmp_path / "server.log") as (url, _):
        context = browser.new_context()
        page = context.new_page()
        console: list[str] = []
        requested: list[str] = []
        page.on("console", lambda message: console.append(message.text))
        page.on("request", lambda request: requested.append(request.url))
        page.goto(f"{url}/api/docs")
        page.locator(".opblock").first.wait_for()
        operations = page.locator(".opblock").count()
        context.close()
    assert operations >= 40, operations  # every operation of the schema is listed
    assert all(r.startswith(url) or r.startswith("data:") for r in requested), requested
    refused = [t for t in console if "Content Security Policy" in t or "Refused to" in t]
    assert not refused, refused
