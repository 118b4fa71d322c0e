"""The dashboard's trial page plays a real walk in viser's client, in real Chromium."""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Iterator
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import FloatRect, Page, expect, sync_playwright

from .conftest import log_in
from .lab import CHROMIUM_ARGS, PAGE_DEADLINE_MS, Lab, chromium_path, succeeded_trial

# alone: beside other tests, viser's WebGL page (rendered on the CPU) took minutes to settle
pytestmark = [pytest.mark.browser, pytest.mark.alone]

WEBGL_ARGS = [
    *(arg for arg in CHROMIUM_ARGS if arg != "--disable-gpu"),
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
DRAW_TIMEOUT_S = 60.0  # how long to wait for viser's client to show a change (never a bound)
SPEC = {
    "name": "playback in the browser",
    "algorithm": "pg",
    "n_iter": 1,
    "task": {"kind": "circle", "duration_s": 3.0},
}


@pytest.fixture
def webgl_page(lab: Lab) -> Iterator[Page]:
    """A logged-in page in a Chromium with WebGL (SwiftShader), which viser's client needs."""
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium_path(), args=WEBGL_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.set_default_timeout(PAGE_DEADLINE_MS)
            log_in(page, lab)
            yield page
        finally:
            browser.close()


def orange_pixels(png: bytes) -> int:
    """Pixels of the robot's orange chest and visor (nothing else in the scene is orange)."""
    rgb = np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.count_nonzero((r > 150) & (r - g > 50) & (g - b > 40)))


def orange_pixels_once(
    page: Page, clip: FloatRect, shown: Callable[[int], bool], kept: Path
) -> int:
    """Screenshots of ``clip`` until its orange pixels satisfy ``shown`` (what the page shows
    once it has drawn the change; CPU-rendered WebGL takes its time), their count then. On a
    miss the last screenshot of the page is kept at ``kept``."""
    deadline = time.monotonic() + DRAW_TIMEOUT_S
    counts = [orange_pixels(page.screenshot(clip=clip))]
    while not shown(counts[-1]) and time.monotonic() < deadline:
        page.wait_for_timeout(250)
        counts.append(orange_pixels(page.screenshot(clip=clip)))
    if not shown(counts[-1]):
        page.screenshot(path=kept)
    assert shown(counts[-1]), f"orange pixels in each screenshot: {counts}; the page: {kept}"
    return counts[-1]


def test_trial_page_plays_the_walk_in_viser(lab: Lab, webgl_page: Page, tmp_path: Path) -> None:
    trial_id = succeeded_trial(lab, SPEC)
    page = webgl_page
    loaded: list[str] = []
    page.on("console", lambda message: loaded.append(message.text))
    files: list[str] = []
    page.on("request", lambda request: files.append(request.url))
    page.goto(f"{lab.url}/trials/{trial_id}")
    frame_element = page.get_by_test_id("playback-frame")
    frame_element.wait_for()
    # viser's client fetches the file with a one-file token from /api/playback/links, never
    # the session token the dashboard holds.
    expect(frame_element).to_have_attribute(
        "src", re.compile(r"^/viser/\?playbackPath=.*token%3Dslp_")
    )
    frame = frame_element.content_frame
    frame.locator("canvas").first.wait_for(timeout=60_000)
    deadline = time.monotonic() + DRAW_TIMEOUT_S
    while not any("File loaded" in text for text in loaded) and time.monotonic() < deadline:
        page.wait_for_timeout(250)
    assert any("File loaded" in text for text in loaded), loaded
    session_token = page.evaluate("localStorage.getItem('stridelab.token')")
    assert any("playback.viser" in url and "token=slp_" in url for url in files), files
    assert session_token and not any(session_token in url for url in files)
    # viser's client runs in an opaque origin, in the frame and full screen: no dashboard storage.
    no_storage = "() => { try { return localStorage.length; } catch (e) { return e.name; } }"
    viser_frame = frame_element.element_handle().content_frame()
    assert viser_frame is not None and viser_frame.evaluate(no_storage) == "SecurityError"
    browser = page.context.browser
    assert browser is not None
    full_screen = browser.new_page()  # the link's token is all it needs
    full_screen.on("console", lambda message: loaded.append(f"full screen: {message.text}"))
    full_screen.goto(f"{lab.url}{frame_element.get_attribute('src')}")
    assert full_screen.evaluate("window.origin") == "null"
    assert full_screen.evaluate(no_storage) == "SecurityError"
    deadline = time.monotonic() + DRAW_TIMEOUT_S
    while not any(t.startswith("full screen: File loaded") for t in loaded):
        if time.monotonic() > deadline:
            break
        full_screen.wait_for_timeout(250)
    assert any(t.startswith("full screen: File loaded") for t in loaded), loaded
    full_screen.close()
    frame.get_by_label("Show scene tree").click()
    robot = f"/trial_{trial_id}/robot"
    for node in (f"/trial_{trial_id}", robot, f"{robot}/torso"):
        frame.locator(f'[data-scene-node="{node}"]').click()
    for body in ("neck", "l_shoulder", "r_shoulder", "l_pelvis", "r_pelvis"):
        frame.locator(f'[data-scene-node="{robot}/torso/{body}"]').wait_for()
    page.mouse.move(0, 0)  # no hover label over the robot
    box = frame_element.bounding_box()
    assert box is not None
    centre: FloatRect = {
        "x": box["x"] + box["width"] * 0.2,
        "y": box["y"] + box["height"] * 0.15,
        "width": box["width"] * 0.6,
        "height": box["height"] * 0.7,
    }
    # the robot is drawn
    drawn = orange_pixels_once(page, centre, lambda count: count > 100, tmp_path / "drawn.png")
    # Hide the robot's node in viser's scene tree (its eye icon, which acts on mouse-down, turns
    # to eye-off): its orange parts go with it.
    eye = frame.locator(f'[data-scene-node="{robot}"] svg').nth(1)
    eye.click()
    expect(eye).to_have_class(re.compile(r"\btabler-icon-eye-off\b"))
    page.mouse.move(0, 0)
    orange_pixels_once(page, centre, lambda count: count < drawn / 20, tmp_path / "hidden.png")
    # The Content-Security-Policy lets the dashboard and viser's client do all of this.
    refused = [t for t in loaded if "Content Security Policy" in t or "Refused to" in t]
    assert not refused, refused
