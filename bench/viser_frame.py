"""The trial page's main thread while viser's client plays a walk in its frame: sandboxed (as the
dashboard ships it, a renderer process of its own) against the same frame same-origin (the
page's own process), with and without busy processes beside, in headless Chromium (WebGL on
the CPU, SwiftShader) against a real lab (needs `make frontend`).

    PYTHONPATH=. .venv/bin/python bench/viser_frame.py --json   # the lab of tests/browser

The page runs a 50 ms interval for 15 s: ``ticks`` is how many of its 300 ran, ``worst_ms`` and
``p90_ms`` how late they ran (a stall of the page: clicks and redraws wait as long)."""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from bench_common import machine, report
from playwright.sync_api import Page, Route, sync_playwright

from tests.browser.conftest import log_in
from tests.browser.lab import CHROMIUM_ARGS, chromium_path, running_lab, succeeded_trial

SPEC = {
    "name": "viser frame bench",
    "algorithm": "pg",
    "n_iter": 1,
    "parameters": [{"name": "X_tot"}],
    "task": {"kind": "circle", "duration_s": 2.0},
}
FRAME = '[data-testid="playback-frame"]'
LAG = """() => new Promise((done) => {
  const lateMs = []; let last = performance.now();
  const tick = setInterval(() => {
    const now = performance.now(); lateMs.push(now - last - 50); last = now;
  }, 50);
  setTimeout(() => {
    clearInterval(tick); lateMs.sort((a, b) => a - b);
    done({ ticks: lateMs.length, worst_ms: Math.round(lateMs.at(-1)),
           p90_ms: Math.round(lateMs[Math.floor(lateMs.length * 0.9)]) });
  }, 15000);
})"""
# The frame reloaded without its sandbox: same-origin, in the page's renderer process.
UNSANDBOX = f"""() => {{
  const frame = document.querySelector('{FRAME}'); const src = frame.src;
  frame.removeAttribute("sandbox"); frame.src = "about:blank"; frame.src = src;
}}"""
VISER_PAGES = "**/viser/?*"
CSP_SANDBOX = "; sandbox allow-scripts"


def without_csp_sandbox(route: Route) -> None:
    """viser's page as the server sends it, less its policy's ``sandbox`` directive."""
    answer = route.fetch()
    headers = dict(answer.headers)
    headers["content-security-policy"] = headers["content-security-policy"].replace(CSP_SANDBOX, "")
    route.fulfill(response=answer, headers=headers)


def page_lag(page: Page, url: str, sandboxed: bool) -> dict[str, Any]:
    """The page's lag with the frame sandboxed (as shipped), or same-origin (neither the frame's
    attribute nor the page's policy)."""
    if not sandboxed:
        page.route(VISER_PAGES, without_csp_sandbox)
    page.goto(url)
    page.locator(FRAME).wait_for()
    if not sandboxed:
        page.evaluate(UNSANDBOX)
    frame = page.frame_locator(FRAME)
    frame.locator("canvas").first.wait_for(state="attached", timeout=120_000)
    origin = frame.locator(":root").evaluate("() => window.origin")
    assert (origin == "null") == sandboxed, origin
    lag: dict[str, Any] = page.evaluate(LAG)
    page.unroute(VISER_PAGES)
    return lag


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--busy", type=int, nargs="+", default=[0, 4], help="busy processes")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result: dict[str, Any] = {"machine": machine()}
    with tempfile.TemporaryDirectory() as var_dir, running_lab(Path(var_dir)) as lab:
        url = f"{lab.url}/trials/{succeeded_trial(lab, SPEC)}"
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=chromium_path(), args=CHROMIUM_ARGS
            )
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.set_default_timeout(60_000)
            log_in(page, lab)
            for busy in args.busy:
                spinners = [
                    subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(busy)
                ]
                try:
                    for sandboxed in (False, True):  # interleaved, one after the other
                        mode = "sandboxed" if sandboxed else "same_origin"
                        result[f"busy_{busy}_{mode}"] = page_lag(page, url, sandboxed)
                finally:
                    for spinner in spinners:
                        spinner.kill()
            browser.close()
    report(result, args.json)


if __name__ == "__main__":
    main()
