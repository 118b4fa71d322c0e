"""The analysis views in real Chromium (issue 23, item 8): a finished PG campaign, made through
the API and run by the lab's worker; its trial table sorted by each column and filtered (the view
in the URL), a point of the learning curve and of the parameter scatter and a line of the parallel
coordinates clicked where the chart's scales put them (each opens its trial), the campaign list's
"show archived", and the dark scheme that follows the system's setting (colours that differ from
the light ones and text that stays readable, WCAG contrast >= 4.5, canvas charts included)."""

from __future__ import annotations

import json
import math
import re
import time
from collections.abc import Callable, Iterator
from typing import Any

import httpx
import pytest
from playwright.sync_api import Browser, Locator, Page, expect
from server.support import REQUEST_TIMEOUT_S

from .conftest import log_in
from .lab import PAGE_DEADLINE_MS, Lab

pytestmark = pytest.mark.browser

LEARNED = ("X_tot", "K_R")  # k = 2, Lambda = 2: p = 4 policy trials per iteration
N_ITER = 2
REWALKS = 2
RUN_TIMEOUT_S = 240.0
SPEC = {
    "name": "analysed PG",
    "algorithm": "pg",
    "seed": 5,
    "n_iter": N_ITER,
    "rewalks": REWALKS,
    "parameters": [{"name": name} for name in LEARNED],
    "task": {"kind": "circle", "duration_s": 2},
}
Trial = dict[str, Any]


@pytest.fixture(scope="module")
def finished(lab: Lab) -> Iterator[tuple[int, list[Trial]]]:
    """The finished campaign's id and every one of its trials, as the API gives them."""
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=REQUEST_TIMEOUT_S) as api:
        made = api.post("/api/campaigns", params={"start": True}, json=SPEC)
        made.raise_for_status()
        campaign_id = made.json()["id"]
        deadline = time.monotonic() + RUN_TIMEOUT_S
        while api.get(f"/api/campaigns/{campaign_id}").json()["status"] != "finished":
            if time.monotonic() > deadline:
                pytest.fail("the campaign did not finish")
            time.sleep(0.5)
        trials = api.get(f"/api/campaigns/{campaign_id}/trials").json()
    assert len(trials) == N_ITER * 2 * len(LEARNED) + (N_ITER + 1) * REWALKS
    yield campaign_id, trials


@pytest.fixture(scope="module")
def policies(finished: tuple[int, list[Trial]]) -> list[Trial]:
    """The finished campaign's policy trials (what the charts draw)."""
    return [t for t in finished[1] if t["purpose"] == "policy"]


def ordered(trials: list[Trial], value: Callable[[Trial], Any], descending: bool) -> list[int]:
    """The dashboard's order: by value (ties newest first), trials without one last."""
    present = sorted((t for t in trials if value(t) is not None), key=lambda t: -t["id"])
    present.sort(key=value, reverse=descending)  # stable: ties keep newest first
    missing = sorted((t for t in trials if value(t) is None), key=lambda t: -t["id"])
    return [t["id"] for t in present + missing]


def row_ids(table: Locator) -> list[int]:
    return [
        int(i)
        for i in table.locator("tbody tr").evaluate_all("rows => rows.map(r => r.dataset.trialId)")
    ]


def expect_rows(table: Locator, ids: list[int]) -> None:
    expect(table.locator("tbody tr")).to_have_count(len(ids))
    assert row_ids(table) == ids


def fell(t: Trial) -> int | None:
    return None if t["metrics"] is None else int(t["metrics"]["fell"])


def policy(t: Trial) -> int:
    return int(t["policy_index"]) + (10_000 if t["purpose"] == "rewalk" else 0)


def test_the_trial_table_sorts_by_each_column_and_filters(
    browser: Browser, lab: Lab, finished: tuple[int, list[Trial]]
) -> None:
    campaign_id, trials = finished
    # An it-IT tablet: the F range is typed with a decimal comma.
    context = browser.new_context(viewport={"width": 1400, "height": 900}, locale="it-IT")
    page = context.new_page()
    page.set_default_timeout(PAGE_DEADLINE_MS)
    log_in(page, lab)
    page.goto(f"{lab.url}/campaigns/{campaign_id}")
    page.get_by_test_id("analysis-link").click()
    expect(page.get_by_role("heading", name="Analysis")).to_be_visible()
    table = page.get_by_test_id("analysis-table")
    expect_rows(table, ordered(trials, lambda t: t["id"], True))  # newest first

    columns: list[tuple[str, Callable[[Trial], Any], bool]] = [
        ("fitness", lambda t: t["fitness"], True),
        ("distance", lambda t: (t["metrics"] or {}).get("d_re_m"), True),
        ("fell", fell, True),
        ("iteration", lambda t: t["iteration"], False),
        ("policy", policy, False),
        ("status", lambda t: t["status"], False),
        *((f"p:{name}", (lambda t, n=name: t["values"][n]), True) for name in LEARNED),
    ]
    for key, value, descending in columns:
        header = table.locator(f'th[data-sort-key="{key}"]')
        header.get_by_role("button").click()
        expect(header).to_have_attribute("aria-sort", "descending" if descending else "ascending")
        expect_rows(table, ordered(trials, value, descending))
        header.get_by_role("button").click()  # and the other way
        expect(header).to_have_attribute("aria-sort", "ascending" if descending else "descending")
        expect_rows(table, ordered(trials, value, not descending))
    assert "sort=p%3AK_R" in page.url or "sort=p:K_R" in page.url

    # Filters: iteration, status, fell, an F range typed with a comma; in the URL.
    by_f = lambda t: t["fitness"]  # noqa: E731
    page.get_by_label("Iteration", exact=True).select_option("2")
    second = [t for t in trials if t["iteration"] == 2]
    expect_rows(table, ordered(second, lambda t: t["values"]["K_R"], False))
    table.locator('th[data-sort-key="fitness"]').get_by_role("button").click()
    expect_rows(table, ordered(second, by_f, True))
    page.get_by_label("Status", exact=True).select_option("succeeded")
    expect_rows(table, ordered([t for t in second if t["status"] == "succeeded"], by_f, True))
    page.get_by_label("Fell", exact=True).select_option("no")
    standing = [t for t in second if t["metrics"] and not t["metrics"]["fell"]]
    expect_rows(table, ordered(standing, by_f, True))
    page.get_by_label("Fell", exact=True).select_option("yes")
    fallen = [t for t in second if t["metrics"] and t["metrics"]["fell"]]
    if fallen:
        expect_rows(table, ordered(fallen, by_f, True))
    else:
        expect(page.get_by_text(f"None of the {len(trials)} trials matches.")).to_be_visible()
    page.get_by_label("Fell", exact=True).select_option("")

    scores = sorted(t["fitness"] for t in second)
    low, high = scores[1], scores[-2]  # between the lowest and the highest
    low_text = f"{math.floor(low * 1e4) / 1e4:.4f}".replace(".", ",")
    high_text = f"{math.ceil(high * 1e4) / 1e4:.4f}".replace(".", ",")
    page.get_by_label("F at least").fill(low_text)
    page.get_by_label("F at most").fill(high_text)
    inside = [
        t
        for t in second
        if float(low_text.replace(",", ".")) <= t["fitness"] <= float(high_text.replace(",", "."))
    ]
    assert 2 <= len(inside) < len(second)
    expect_rows(table, ordered(inside, by_f, True))
    expect(page.locator('[data-note-for="f-min"]')).to_contain_text(
        f"sends {float(low_text.replace(',', '.'))}"
    )
    page.get_by_label("F at most").fill("1,000")  # read two ways: refused, no bound
    expect(page.locator('[data-note-for="f-max"] .field-error')).to_be_visible()
    expect_rows(
        table,
        ordered(
            [t for t in second if t["fitness"] >= float(low_text.replace(",", "."))], by_f, True
        ),
    )
    page.get_by_label("F at most").fill(high_text)
    expect_rows(table, ordered(inside, by_f, True))

    # The whole view is in the URL: a reload (or a link) shows the same rows.
    assert re.search(r"iteration=2.*status=succeeded.*fmin=", page.url), page.url
    page.reload()
    expect_rows(table, ordered(inside, by_f, True))
    expect(page.get_by_label("F at least")).to_have_value(low_text)
    expect(table.locator('th[data-sort-key="fitness"]')).to_have_attribute(
        "aria-sort", "descending"
    )
    # The charts draw the policy trials shown.
    shown_policies = [t for t in inside if t["purpose"] == "policy"]
    expect(page.get_by_test_id("scatter-plot")).to_have_attribute(
        "data-points", str(len(shown_policies))
    )
    expect(page.locator("polyline.parallel-line")).to_have_count(len(shown_policies))
    page.get_by_role("button", name="Clear the filters").first.click()
    expect(table.locator("tbody tr")).to_have_count(len(trials))
    context.close()


def plot_pixel(page: Page, plot: Locator, x: float, y: float) -> tuple[float, float]:
    """Where (x, y) of the chart's scales lies on the page: from the scales its last draw used
    (`data-scales`) and its plotting area (uPlot's `.u-over`), both linear."""
    scales = json.loads(plot.get_attribute("data-scales") or "{}")
    box = plot.locator(".u-over").bounding_box()
    assert box is not None
    (x0, x1), (y0, y1) = scales["x"], scales["y"]
    return (
        box["x"] + (x - x0) / (x1 - x0) * box["width"],
        box["y"] + (1 - (y - y0) / (y1 - y0)) * box["height"],
    )


def loneliest(points: dict[int, tuple[float, float]]) -> int:
    """The point farthest from its nearest neighbour (a click there can only mean it)."""

    def room(key: int) -> float:
        px, py = points[key]
        return min(math.dist((px, py), q) for k, q in points.items() if k != key)

    return max(points, key=room)


def expect_trial_page(page: Page, lab: Lab, trial_id: int) -> None:
    expect(page).to_have_url(f"{lab.url}/trials/{trial_id}")
    expect(page.get_by_role("heading", name=f"Trial #{trial_id}")).to_be_visible()


def click_a_point(page: Page, lab: Lab, plot: Locator, at: dict[int, tuple[float, float]]) -> None:
    """Once the chart drew the trials `at` (id: x, y of its scales), click the one farthest
    from the others where its scales put it: that trial's page opens."""
    expect(plot).to_have_attribute("data-points", str(len(at)))
    plot.scroll_into_view_if_needed()
    pixels = {trial_id: plot_pixel(page, plot, *xy) for trial_id, xy in at.items()}
    chosen = loneliest(pixels)
    page.mouse.click(*pixels[chosen])
    expect_trial_page(page, lab, chosen)


@pytest.mark.alone  # lands on the trial page, whose playback is WebGL the CPU renders
def test_a_click_on_a_chart_point_or_line_opens_its_trial(
    page: Page, lab: Lab, finished: tuple[int, list[Trial]], policies: list[Trial]
) -> None:
    campaign_id = finished[0]
    page.goto(f"{lab.url}/campaigns/{campaign_id}")
    # Where the scatter puts each trial: its iteration, spread over ±¼ by policy index.
    per_iteration = {t["iteration"]: 0 for t in policies}
    for t in policies:
        per_iteration[t["iteration"]] = max(per_iteration[t["iteration"]], t["policy_index"] + 1)
    spread = {
        t["id"]: 0.5 * t["policy_index"] / (per_iteration[t["iteration"]] - 1) for t in policies
    }
    at = {t["id"]: (t["iteration"] - 0.25 + spread[t["id"]], t["fitness"]) for t in policies}
    click_a_point(page, lab, page.get_by_test_id("x-plot"), at)

    # The analysis page's scatter of F against a parameter chosen in it.
    page.goto(f"{lab.url}/campaigns/{campaign_id}/analysis")
    page.get_by_label("Parameter of the scatter").select_option("K_R")
    expect(page).to_have_url(re.compile(r"x=K_R"))
    plot = page.get_by_test_id("scatter-plot")
    expect(page.get_by_test_id("parameter-scatter")).to_contain_text("F against K_R")
    expect(plot).to_have_attribute("data-x-label", "K_R")  # drawn over K_R, not the first one
    click_a_point(page, lab, plot, {t["id"]: (t["values"]["K_R"], t["fitness"]) for t in policies})

    # Parallel coordinates: one line per policy trial; the best drawn last, on top. A click on
    # it near its F vertex (placed by the SVG's own transform) opens it.
    page.go_back()
    lines = page.locator("polyline.parallel-line")
    expect(lines).to_have_count(len(policies))
    assert sorted(int(i) for i in lines.evaluate_all("ls => ls.map(l => l.dataset.trialId)")) == (
        sorted(t["id"] for t in policies)
    )
    best = max(policies, key=lambda t: (t["fitness"], t["id"]))
    assert lines.last.get_attribute("data-trial-id") == str(best["id"])
    page.get_by_test_id("parallel-coordinates").scroll_into_view_if_needed()
    # On its last segment, 10 px before its F vertex (on the stroke's middle, not its end).
    vertex = lines.last.evaluate(
        """l => {
          const m = l.getScreenCTM(), n = l.points.length;
          const [a, b] = [l.points[n - 2], l.points[n - 1]].map((p) => p.matrixTransform(m));
          const k = 10 / Math.hypot(b.x - a.x, b.y - a.y);
          return [b.x + (a.x - b.x) * k, b.y + (a.y - b.y) * k];
        }"""
    )
    page.mouse.click(*vertex)
    expect_trial_page(page, lab, best["id"])


def test_show_archived_on_the_campaign_list(
    page: Page, lab: Lab, finished: tuple[int, list[Trial]]
) -> None:
    headers = {"Authorization": f"Bearer {lab.api_token()}"}
    with httpx.Client(base_url=lab.url, headers=headers, timeout=REQUEST_TIMEOUT_S) as api:
        made = api.post("/api/campaigns", json={**SPEC, "name": "kept but archived"})
        made.raise_for_status()
        archived_id = made.json()["id"]
        api.patch(f"/api/campaigns/{archived_id}", json={"archived": True}).raise_for_status()
    page.goto(f"{lab.url}/")
    expect(page.locator(f'tr[data-campaign-id="{finished[0]}"]')).to_be_visible()
    expect(page.locator(f'tr[data-campaign-id="{archived_id}"]')).to_have_count(0)
    toggle = page.get_by_label("show archived")
    toggle.check()
    row = page.locator(f'tr[data-campaign-id="{archived_id}"]')
    expect(row).to_be_visible()
    expect(row).to_have_attribute("data-archived", "yes")
    expect(row.locator(".campaign-name")).to_contain_text("archived")
    expect(page).to_have_url(re.compile(r"archived=1"))
    page.reload()
    expect(page.get_by_label("show archived")).to_be_checked()
    expect(row).to_be_visible()
    page.get_by_label("show archived").uncheck()
    expect(row).to_have_count(0)


# WCAG 2.x relative luminance and contrast ratio of two CSS colours, computed in the page.
CONTRAST_JS = """([text, back]) => {
  const rgb = (el, prop) => getComputedStyle(el)[prop].match(/[\\d.]+/g).slice(0, 3).map(Number);
  const lum = ([r, g, b]) => {
    const c = [r, g, b].map((v) => v / 255)
      .map((v) => (v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4));
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  };
  const ink = rgb(document.querySelector(text), "color");
  const paper = rgb(document.querySelector(back), "backgroundColor");
  const [a, b] = [lum(ink), lum(paper)].sort((x, y) => y - x);
  return { ink, paper, ratio: (a + 0.05) / (b + 0.05) };
}"""

# How many pixels of the learning curve's canvas are exactly this colour (its grid lines).
PIXELS_JS = """([r, g, b]) => {
  const canvas = document.querySelector('[data-testid="x-plot"] canvas');
  if (!canvas) return 0; // made again (the scheme changed), not drawn yet
  const data = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
  let n = 0;
  for (let k = 0; k < data.length; k += 4)
    if (data[k] === r && data[k + 1] === g && data[k + 2] === b && data[k + 3] === 255) n++;
  return n;
}"""
LIGHT_GRID = (229, 231, 235)  # styles.css --chart-grid, light
DARK_GRID = (39, 50, 68)  # and dark


def test_the_dark_scheme_follows_the_system_and_stays_readable(
    browser: Browser, lab: Lab, finished: tuple[int, list[Trial]]
) -> None:
    campaign_id, _ = finished
    seen: dict[str, dict[str, Any]] = {}
    for scheme in ("light", "dark"):
        context = browser.new_context(viewport={"width": 1400, "height": 900}, color_scheme=scheme)
        page = context.new_page()
        page.set_default_timeout(PAGE_DEADLINE_MS)
        log_in(page, lab)
        page.goto(f"{lab.url}/campaigns/{campaign_id}")
        expect(page.get_by_test_id("x-plot")).to_have_attribute("data-points", re.compile(r"\d"))
        expect(page.get_by_test_id("trial-table")).to_be_visible()
        pairs = {
            "body": ("main h1", "html"),
            "card": (".stat .value", ".stat"),
            "muted": (".stat .label", ".stat"),
            "table": ("[data-testid=trial-table] td.num", ".table-wrap table"),
            "header": ("[data-testid=trial-table] th", "[data-testid=trial-table] th"),
            "badge": ("[data-testid=trial-table] .badge", "[data-testid=trial-table] .badge"),
        }
        seen[scheme] = {name: page.evaluate(CONTRAST_JS, list(p)) for name, p in pairs.items()}
        for name, measured in seen[scheme].items():
            assert measured["ratio"] >= 4.5, (scheme, name, measured)
        grid, other = (DARK_GRID, LIGHT_GRID) if scheme == "dark" else (LIGHT_GRID, DARK_GRID)
        page.wait_for_function(PIXELS_JS, arg=list(grid))  # the canvas grid in this scheme's colour
        assert page.evaluate(PIXELS_JS, list(other)) == 0
        if scheme == "dark":
            # The system switches back to light: the charts are drawn again in its colours.
            page.emulate_media(color_scheme="light")
            page.wait_for_function(PIXELS_JS, arg=list(LIGHT_GRID))
            assert page.evaluate(PIXELS_JS, list(DARK_GRID)) == 0
            page.goto(f"{lab.url}/campaigns/{campaign_id}/analysis")
            page.emulate_media(color_scheme="dark")
            expect(page.get_by_test_id("analysis-table")).to_be_visible()
            contrast = page.evaluate(
                CONTRAST_JS, ["[data-testid=analysis-table] td.num", ".table-wrap table"]
            )
            assert contrast["ratio"] >= 4.5, contrast
        context.close()
    for name in ("body", "card", "table"):
        assert seen["light"][name]["paper"] != seen["dark"][name]["paper"], name
        assert seen["light"][name]["ink"] != seen["dark"][name]["ink"], name
