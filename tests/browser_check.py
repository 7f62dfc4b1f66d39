#!/usr/bin/env python3
"""Opens navrec's pages (report.html, sweep.html) in headless Chromium and checks what a
person would see, against the JSON the same command wrote beside them (tests/suite/browser.rs
runs it; docs/screenshots.sh and docs/pages_bench.py use its browser).

    browser_check.py report DIR/report.html      every check of the experiment page
    browser_check.py sweep DIR/report/sweep.html every check of the sweep page
    browser_check.py screenshot PAGE OUT.png [HEIGHT]
    browser_check.py ready PAGE                  prints the page's size and ready time (ms)

Chromium and its driver are Debian's (/usr/bin/chromium, /usr/bin/chromedriver; tests/setup.sh
installs them), given to Selenium by path so that Selenium Manager never runs and nothing is
downloaded. Each check prints what it checked; the first that fails raises with what it saw.
"""

import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


class Browser:
    """A headless Chromium with a fresh profile, removed when closed."""

    def __init__(self, width=1280, height=1600):
        for f in (CHROMIUM, CHROMEDRIVER):
            if not os.access(f, os.X_OK):
                raise SystemExit(f"{f} is missing: run tests/setup.sh (apt-get install chromium chromium-driver)")
        self.profile = tempfile.mkdtemp(prefix="navrec-chromium-")
        o = webdriver.ChromeOptions()
        o.binary_location = CHROMIUM
        for a in FLAGS + [f"--window-size={width},{height}", f"--user-data-dir={self.profile}"]:
            o.add_argument(a)
        # The console for errors, and the DevTools' network events for anything fetched.
        o.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
        self.d = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=o)

    def open(self, page, timeout=30):
        """Opens `page` from file:// and waits until its scripts have run; returns the
        page's ready time in ms (`window.navrecReady`, performance.now() at the end)."""
        self.d.get_log("performance")  # what the browser did before: its new-tab page
        self.d.get(Path(page).resolve().as_uri())
        return self.wait_ready(timeout)

    def wait_ready(self, timeout=30):
        t0 = time.time()
        while time.time() - t0 < timeout:
            ready = self.d.execute_script("return window.navrecReady")
            if ready is not None:
                return ready
            time.sleep(0.02)
        raise AssertionError(f"the page's scripts did not finish in {timeout} s; console: {self.d.get_log('browser')}")

    def js(self, script, *args):
        return self.d.execute_script(script, *args)

    def close(self):
        self.d.quit()
        shutil.rmtree(self.profile, ignore_errors=True)


def check(ok, what, seen=""):
    if not ok:
        raise AssertionError(f"FAILED: {what}" + (f": {seen}" if seen != "" else ""))
    print(f"ok: {what}")


def no_console_errors_and_nothing_fetched(b):
    logs = b.d.get_log("browser")
    errors = [e for e in logs if e.get("level") == "SEVERE"]
    check(not errors, "no errors in the browser console", errors)
    page = b.d.current_url.split("#")[0]
    fetched = []
    for e in b.d.get_log("performance"):
        m = json.loads(e["message"])["message"]
        if m.get("method") == "Network.requestWillBeSent":
            url = m["params"]["request"]["url"]
            by_page = m["params"].get("documentURL", "").split("#")[0] == page
            if by_page and url.split("#")[0] != page and not url.startswith("data:"):
                fetched.append(url)
    check(not fetched, "the page fetched nothing", fetched)


def tooltip(b):
    return b.js("const t = document.getElementById('tooltip'); return t.hidden ? '' : t.innerText")


def hover_at(b, x, y):
    """Moves the pointer to viewport coordinates (x, y)."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    a = ActionBuilder(b.d)
    a.pointer_action.move_to_location(int(x), int(y))
    a.perform()


# The experiment page ----------------------------------------------------------------------


def table2_cells(b, report):
    ours = b.d.find_elements(By.CSS_SELECTOR, "#table2-grid td[data-kind=ours]")
    check(len(ours) == len(report["table"]), "Table 2 has one cell per N and approach", f"{len(ours)} vs {len(report['table'])}")
    for c in report["table"]:
        sel = f"#table2-grid td[data-kind=ours][data-n='{c['obstacles']}'][data-approach='{c['approach_number']}']"
        td = b.d.find_element(By.CSS_SELECTOR, sel)
        want = f"{c['mean_with_failures_s']:.1f} ({c['runs'] - c['reached']})"
        check(td.text.strip() == want, f"Table 2 N = {c['obstacles']} A{c['approach_number']} reads {want}", td.text)
        paper = td.find_element(By.XPATH, "following-sibling::td[1]").text.strip()
        if c["paper_mean_s"] is not None:
            check(paper.startswith(f"{c['paper_mean_s']:.1f}"), f"the paper's cell beside it reads {c['paper_mean_s']:.1f}", paper)


def table2_sorts(b, report):
    n = report["table"][0]["obstacles"]
    head = [h for h in b.d.find_elements(By.CSS_SELECTOR, "#table2-grid th") if h.text.strip().startswith(f"N = {n}") and "paper" not in h.text]
    head[0].click()
    col = b.js("return Array.from(document.querySelectorAll('#table2-grid thead th')).findIndex(h => h.getAttribute('aria-sort'))")
    vals = b.js(f"return Array.from(document.querySelectorAll('#table2-grid tbody tr')).map(r => parseFloat(r.cells[{col}].dataset.sort))")
    vals = [v for v in vals if v is not None and not math.isnan(v)]
    check(vals == sorted(vals), f"clicking the N = {n} header sorts the rows by it", vals)
    head[0].click()
    vals = b.js(f"return Array.from(document.querySelectorAll('#table2-grid tbody tr')).map(r => parseFloat(r.cells[{col}].dataset.sort))")
    vals = [v for v in vals if v is not None and not math.isnan(v)]
    check(vals == sorted(vals, reverse=True), "clicking it again sorts them the other way", vals)


def forest(b, report):
    marks = b.d.find_elements(By.CSS_SELECTOR, "#forest g.mark")
    check(len(marks) == len(report["comparisons"]), "the forest plot has one mark per pair and N", f"{len(marks)} vs {len(report['comparisons'])}")
    zero = float(b.d.find_element(By.CSS_SELECTOR, "#forest line.zero").get_attribute("x1"))
    for c in report["comparisons"]:
        i = c["interval"]
        sel = f"#forest g.mark[data-n='{c['obstacles']}'][data-first='{c['first_number']}'][data-second='{c['second_number']}']"
        g = b.d.find_element(By.CSS_SELECTOR, sel)
        cx = float(g.find_element(By.CSS_SELECTOR, "circle.mean").get_attribute("cx"))
        line = g.find_element(By.CSS_SELECTOR, "line.ci")
        lo, hi = float(line.get_attribute("x1")), float(line.get_attribute("x2"))
        name = f"N = {c['obstacles']} A{c['first_number']}-A{c['second_number']}"
        side = (cx < zero) if i["mean_s"] < 0 else (cx > zero) if i["mean_s"] > 0 else abs(cx - zero) < 0.5
        check(side, f"{name}: its mean ({i['mean_s']:+.1f} s) is on the correct side of zero", f"cx {cx}, zero {zero}")
        where = {"first-faster": hi < zero, "second-faster": lo > zero, "cannot-tell": lo <= zero <= hi}[i["verdict"]]
        colour = f"v-{i['verdict']}" in g.get_attribute("class").split()
        check(where and colour, f"{name}: its interval and colour say {i['verdict']}", f"[{lo}, {hi}] zero {zero}, {g.get_attribute('class')}")
    g = marks[0]
    ActionChains(b.d).move_to_element(g.find_element(By.CSS_SELECTOR, "circle.mean")).perform()
    c = report["comparisons"][0]
    check("95 % interval" in tooltip(b) and f"A{c['first_number']}" in tooltip(b), "hovering a mark shows its interval", tooltip(b))


def scenario_runs(report, n, seed):
    return sorted(r["file"] for r in report["runs"] if r["obstacles"] == n and r["seed"] == seed)


def shown_paths(b):
    return b.js("""
        const s = document.getElementById('paths-svg');
        return { scenario: s.dataset.scenario,
                 runs: Array.from(s.querySelectorAll('g.run polyline.path')).map(p => p.getAttribute('points')) };""")


def paths(b, report):
    pick = Select(b.d.find_element(By.ID, "scenario"))
    options = [o.text for o in pick.options]
    scenarios = sorted({(r["obstacles"], r["seed"]) for r in report["runs"]})
    check(len(options) == len(scenarios), "the scenario picker lists every scenario", options)
    before = shown_paths(b)
    n, seed = (int(x) for x in before["scenario"].split("-"))
    check(len(before["runs"]) == len(scenario_runs(report, n, seed)), f"scenario N = {n} seed {seed} shows one path per run", before)
    # Hover the middle of a path's middle segment: the tooltip names the run drawn on top there.
    at = b.js("""
        document.getElementById('paths-svg').scrollIntoView({block: 'center'});
        const p = document.querySelector('#paths-svg g.run polyline.hit');
        const pts = p.points; const k = Math.floor((pts.numberOfItems - 1) / 2);
        const [a, c] = [pts.getItem(k), pts.getItem(k + 1)]; const v = {x: (a.x + c.x) / 2, y: (a.y + c.y) / 2};
        const m = p.getScreenCTM(); const x = v.x * m.a + v.y * m.c + m.e, y = v.x * m.b + v.y * m.d + m.f;
        const g = document.elementFromPoint(x, y).closest('g.run');
        return [x, y, g ? Array.from(g.parentNode.querySelectorAll('g.run')).indexOf(g) : -1];""")
    hover_at(b, at[0], at[1])
    runs = [r for r in report["runs"] if r["obstacles"] == n and r["seed"] == seed]
    runs.sort(key=lambda r: r["approach_number"])
    text = tooltip(b)
    top = runs[at[2]] if at[2] >= 0 else None
    check(top is not None and top["file"] in text and f"{top['travel_time_s']:.1f} s" in text,
          "hovering a path shows its approach, travel time and outcome", (at, text))
    other = next(i for i, (sn, ss) in enumerate(scenarios) if (sn, ss) != (n, seed))
    pick.select_by_index(other)
    after = shown_paths(b)
    on, oseed = scenarios[other]
    check(after["scenario"] == f"{on}-{oseed}", f"choosing N = {on} seed {oseed} draws that scenario", after["scenario"])
    check(len(after["runs"]) == len(scenario_runs(report, on, oseed)) and after["runs"] != before["runs"],
          "the paths are redrawn for it", (len(after["runs"]), after["runs"][:1]))


def visible_runs(b):
    return b.js("return Array.from(document.querySelectorAll('#runs-table tbody tr')).filter(r => !r.hidden && r.offsetParent !== null).map(r => r.dataset.file)")


def runs_table(b, report):
    rows = visible_runs(b)
    check(len(rows) == len(report["runs"]), "every run is a row", len(rows))
    outcome = lambda r: r["failure"] or "reached"
    for key, value_of in [("approach", lambda r: r["approach"]), ("n", lambda r: str(r["obstacles"])), ("outcome", outcome)]:
        sel = Select(b.d.find_element(By.CSS_SELECTOR, f"select.filter[data-key={key}]"))
        values = [o.get_attribute("value") for o in sel.options if o.get_attribute("value")]
        pick = values[-1]
        sel.select_by_value(pick)
        want = sorted(r["file"] for r in report["runs"] if value_of(r) == pick)
        check(sorted(visible_runs(b)) == want, f"the {key} filter {pick} shows exactly its {len(want)} runs", visible_runs(b))
        sel.select_by_value("")
    check(len(visible_runs(b)) == len(report["runs"]), "clearing the filters shows every run again")
    first = b.d.find_element(By.CSS_SELECTOR, "#runs-table tbody tr")
    cmds = [c.text for c in first.find_elements(By.CSS_SELECTOR, "td.cmds code")]
    verbs = [c.split()[1] for c in cmds]
    check(verbs == ["explain", "diff", "replay"] or verbs == ["explain", "replay"], "a row has the commands that explain, diff and replay it", cmds)
    for c in cmds:
        for word in c.split()[2:]:
            check(Path(word).is_file(), f"`{c}` names a recording that exists", word)
    button = first.find_element(By.CSS_SELECTOR, "button.copy")
    button.click()
    time.sleep(0.2)
    check(button.text in ("copied", "select and copy"), "the copy button copies (or says how)", button.text)


def training(b, _report):
    figs = b.d.find_elements(By.CSS_SELECTOR, "figure.training")
    for f in figs:
        lines = [p.get_attribute("points") for p in f.find_elements(By.CSS_SELECTOR, "svg.curve polyline.path")]
        check(len(lines) == 3 and all(lines), f"training curves of {f.get_attribute('data-approach')} N = {f.get_attribute('data-n')} are drawn", lines)


def skipped(b, report):
    listed = b.js("return Array.from(document.querySelectorAll('#problems li > code:first-child')).map(c => c.textContent)")
    for s in report["skipped"]:
        check(s["file"] in listed, f"the page lists the unreadable recording {s['file']}", listed)


def run_checks(page, beside, checks):
    """Opens `page`, then runs each check with the JSON file `beside` it, between two
    looks at the console and the network."""
    page = Path(page)
    model = json.loads((page.parent / beside).read_text())
    b = Browser()
    try:
        print(f"ready after {b.open(page):.0f} ms")
        no_console_errors_and_nothing_fetched(b)
        for c in checks:
            c(b, model)
        no_console_errors_and_nothing_fetched(b)
    finally:
        b.close()
    print("all checks passed")


REPORT_CHECKS = [table2_cells, table2_sorts, forest, paths, runs_table, training, skipped]


# The sweep page ---------------------------------------------------------------------------


def heatmap_cells(b, sweep):
    failed = {n["point"] for n in sweep["not_done"]}
    for c in sweep["comparisons"]:
        fig = f"figure.heatmap[data-n='{c['obstacles']}'][data-first='{c['first_number']}'][data-second='{c['second_number']}']"
        cell = b.d.find_element(By.CSS_SELECTOR, f"{fig} rect.cell[data-point='{c['point']}']")
        check(f"v-{c['verdict']}" in cell.get_attribute("class").split(), f"the cell of point {c['point']} at N = {c['obstacles']} A{c['first_number']}-A{c['second_number']} is coloured {c['verdict']}", cell.get_attribute("class"))
    for p in failed:
        cells = b.d.find_elements(By.CSS_SELECTOR, f"rect.cell.failed[data-point='{p}']")
        check(len(cells) >= 1, f"the point {p} that did not finish is a failed cell")


def heatmap_hover_and_click(b, sweep):
    done = sweep["comparisons"][0]
    cell = b.d.find_element(By.CSS_SELECTOR, f"rect.cell[data-point='{done['point']}']")
    ActionChains(b.d).move_to_element(cell).perform()
    text = tooltip(b)
    command = next(c["command"] for c in sweep["commands"] if c["point"] == done["point"])
    check(f"point {done['point']}" in text and f"{done['lo_s']:+.1f}" in text and command in text,
          "a cell's tooltip names its point, its interval and its command", text)
    if sweep["not_done"]:
        n = sweep["not_done"][0]
        cell = b.d.find_element(By.CSS_SELECTOR, f"rect.cell.failed[data-point='{n['point']}']")
        ActionChains(b.d).move_to_element(cell).perform()
        check(n["rerun"] in tooltip(b), "a failed cell's tooltip has its rerun command", tooltip(b))
    cell = b.d.find_element(By.CSS_SELECTOR, f"rect.cell[data-point='{done['point']}']")
    before = b.d.current_url
    ActionChains(b.d).move_to_element(cell).click().perform()
    t0 = time.time()
    while b.d.current_url == before and time.time() - t0 < 10:
        time.sleep(0.05)
    url = b.d.current_url
    check(url.endswith(f"/points/{done['point']}/report.html"), "clicking a cell opens its point's report.html", url)
    b.wait_ready(10)
    check(b.d.title == "navrec experiment report", "which is the point's experiment report", b.d.title)
    b.d.back()
    b.wait_ready()


def visible_points(b):
    return sorted(b.js("return Array.from(document.querySelectorAll('#points-table tbody tr')).filter(r => !r.hidden).map(r => r.dataset.point)"))


def brush(b, sweep):
    axis = sweep["axes"][[len(a["values"]) > 1 for a in sweep["axes"]].index(True)]
    band = b.d.find_element(By.CSS_SELECTOR, f".paxis[data-name='{axis['name']}'] rect.band")
    h = band.size["height"]
    # From the top of the axis down a fifth of it: only the axis' last value is there.
    ActionChains(b.d).move_to_element_with_offset(band, 0, -h / 2 + 2).click_and_hold().move_by_offset(0, h / 5).release().perform()
    top = axis["values"][-1]
    axes_of = {}
    for r in sweep["rows"] + sweep["comparisons"] + sweep["not_done"]:
        axes_of[r["point"]] = r["axes"]
    want = sorted(p for p, a in axes_of.items() if a.get(axis["name"]) == top)
    check(visible_points(b) == want, f"brushing the top of the axis {axis['name']} keeps exactly the points where it is {top}", visible_points(b))
    count = b.d.find_element(By.ID, "selected-count").text
    check(count.startswith(f"{len(want)} of {len(axes_of)}"), "the count says how many are kept", count)
    dim = len(b.d.find_elements(By.CSS_SELECTOR, "rect.cell.dim"))
    check(dim > 0, "the heatmap cells of the other points are dimmed", dim)
    b.d.find_element(By.ID, "clear-brushes").click()
    check(len(visible_points(b)) == len(axes_of), "clearing the brushes keeps every point again")


def points_table(b, sweep):
    rows = b.d.find_elements(By.CSS_SELECTOR, "#points-table tbody tr")
    check(len(rows) == sweep["points"], "the points table has a row per point", len(rows))
    for n in sweep["not_done"]:
        tr = b.d.find_element(By.CSS_SELECTOR, f"#points-table tr[data-point='{n['point']}']")
        check(n["rerun"] in tr.text and n["state"] in tr.text, f"the row of {n['point']} says {n['state']} with its rerun command", tr.text)


SWEEP_CHECKS = [heatmap_cells, points_table, brush, heatmap_hover_and_click]


def screenshot(page, out, height=1700):
    b = Browser(1280, int(height))
    try:
        b.open(page)
        b.d.save_screenshot(str(out))
        print(f"wrote {out}")
    finally:
        b.close()


def ready(page, repeat=3):
    """The page's size and the ready times of `repeat` fresh loads (a new browser each)."""
    times = []
    for _ in range(repeat):
        b = Browser()
        try:
            times.append(b.open(page, timeout=120))
            no_console_errors_and_nothing_fetched(b)
        finally:
            b.close()
    return os.path.getsize(page), times


def main(argv):
    if len(argv) < 3:
        raise SystemExit(__doc__)
    mode, page = argv[1], argv[2]
    if mode == "report":
        run_checks(page, "report.json", REPORT_CHECKS)
    elif mode == "sweep":
        run_checks(page, "sweep.json", SWEEP_CHECKS)
    elif mode == "screenshot":
        screenshot(page, argv[3], *(argv[4:5]))
    elif mode == "ready":
        size, times = ready(page)
        print(json.dumps({"page": page, "bytes": size, "ready_ms": times}))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
