#!/usr/bin/env python3
"""Writes docs/WORLD.md from the world study's merged sweep reports (docs/world.sh runs the
sweeps first). Every number and every finding in WORLD.md is computed here from
out/world-planners, out/world-learned and out/world-learned-tangent (each sweep's sweep.json
and report/sweep.json, and one point's report.json for the time limit), from
sweeps/world.toml (the full grid, for what was not run), and from `navrec explain` of one
recorded run; the heatmaps are the sweep reports' own PNGs, copied to docs/world/. Nothing is
typed by hand: a sentence that states a finding is built from the counts it states. The
navrec binary is $NAVREC, or target/release/navrec."""

import itertools
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLANNERS = ROOT / "out/world-planners"
LEARNED = ROOT / "out/world-learned"
LEARNED_TANGENT = ROOT / "out/world-learned-tangent"
FULL_GRID = ROOT / "sweeps/world.toml"
FIG = ROOT / "docs/world"
NAVREC = Path(os.environ.get("NAVREC", ROOT / "target/release/navrec"))

SPEEDS = ["0.025,0.1", "0.05,0.2", "0.075,0.3", "0.1,0.4"]
RADII = ["0.25,0.75", "0.5,1.25", "0.75,2"]
NS = [4, 8, 12, 16]
# navrec's defaults of --obstacle-radius and --obstacle-speed (`navrec experiment --help`),
# and of --avoidance.
DEFAULT_WORLD = {"obstacle-radius": "0.25,0.75", "obstacle-speed": "0.05,0.2", "avoidance": "single"}
# The paper's test scenarios per N (its Table 2), against which the study's count is compared.
PAPER_TEST = 20
# navrec's paired bootstrap (src/experiment/report/stats.rs RESAMPLES, seeded per comparison).
RESAMPLES = 10_000
# The run `navrec explain` shows: the first test scenario at N = 16 in the world of the
# largest and slowest obstacles.
EXPLAIN_N, EXPLAIN_SEED = 16, 1000000
EXPLAIN_RADIUS, EXPLAIN_SPEED = RADII[-1], SPEEDS[0]
NUMBER = {"default": 1, "flc": 2, "nn-flc": 3, "ga-flc": 4, "ga-anfis": 5, "potential-field": 6,
          "velocity-obstacle": 7}
NAME = {1: "default behaviour", 2: "manual FLC", 6: "potential field", 7: "velocity obstacle"}


def load(d):
    p = d / "report/sweep.json"
    if not p.exists():
        sys.exit(f"{p} is missing: run docs/world.sh (the sweeps) first")
    r = json.loads(p.read_text())
    r["spec"] = json.loads((d / "sweep.json").read_text())["spec"]
    return r


def comp(r, n, a, b, **axes):
    for c in r["comparisons"]:
        if c["obstacles"] == n and c["first_number"] == a and c["second_number"] == b and all(
            c["axes"].get(k) == v for k, v in axes.items()
        ):
            return c
    return None


def cell(c):
    if c is None:
        return "(not run)"
    v = c["verdict"]
    who = {"first-faster": f"A{c['first_number']}", "second-faster": f"A{c['second_number']}"}.get(v, "?")
    return f"{c['mean_s']:+.1f} [{c['lo_s']:+.1f}, {c['hi_s']:+.1f}] **{who}**" if who != "?" else f"{c['mean_s']:+.1f} [{c['lo_s']:+.1f}, {c['hi_s']:+.1f}] ?"


def row_of(r, n, approach, **axes):
    for row in r["rows"]:
        if row["obstacles"] == n and row["approach"] == approach and all(
            row["axes"].get(k) == v for k, v in axes.items()
        ):
            return row
    return None


def coverage(r, radius, n=16):
    for row in r["rows"]:
        if row["obstacles"] == n and row["axes"].get("obstacle-radius") == radius:
            return row["coverage"]
    return float("nan")


def grid(r, n, a, b, avoidance=None):
    axes = {} if avoidance is None else {"avoidance": avoidance}
    s = "| radius \\ top speed | " + " | ".join(f"{top(v)} m/s" for v in SPEEDS) + " |\n"
    s += "|---" * (len(SPEEDS) + 1) + "|\n"
    for rad in reversed(RADII):
        s += f"| {rad} m ({100 * coverage(r, rad, n):.0f} %) | "
        s += " | ".join(cell(comp(r, n, a, b, **{"obstacle-radius": rad, "obstacle-speed": sp}, **axes)) for sp in SPEEDS)
        s += " |\n"
    return s


def tally(r, a, b, **axes):
    t = {"first-faster": 0, "second-faster": 0, "cannot-tell": 0}
    for c in r["comparisons"]:
        if c["first_number"] == a and c["second_number"] == b and all(c["axes"].get(k) == v for k, v in axes.items()):
            t[c["verdict"]] += 1
    return t


def copy(src_dir, name):
    FIG.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src_dir / "report" / name, FIG / name)
    return f"world/{name}"


def top(speed):
    return speed.split(",")[1]


def dash(rng):
    return rng.replace(",", "-")


def join(items):
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def spec_axes(r):
    return {a["name"]: [v[0] for v in a["values"]] for a in r["spec"]["axes"]}


def spec_option(r, key):
    """An option of a sweep's points: from its base, or the one value of its axis."""
    base = r["spec"]["base"]
    if key in base:
        return str(base[key]).lower() if isinstance(base[key], bool) else str(base[key])
    vals = spec_axes(r).get(key)
    return vals[0] if vals and len(vals) == 1 else None


def approaches_of(r):
    nums = sorted({NUMBER[row["approach"]] for row in r["rows"]})
    return "A" + ", A".join(str(n) for n in nums[:-1]) + f" and A{nums[-1]}" if len(nums) > 1 else f"A{nums[0]}"


def runs_per_n(r):
    return sorted({row["values"]["runs"] for row in r["rows"]})


def wall(r):
    return sum(c["wall_s"] for c in r["commands"])


def time_limit_s(d):
    for pt in sorted((d / "points").iterdir()):
        rep = pt / "report.json"
        if rep.exists():
            return json.loads(rep.read_text())["time_limit_s"]
    sys.exit(f"no point report under {d}/points")


def world_text(r):
    """The worlds of a sweep, from its axes."""
    ax = spec_axes(r)
    parts = []
    speeds = ax.get("obstacle-speed")
    if speeds:
        quarter = all(math.isclose(float(s.split(",")[0]) * 4, float(top(s))) for s in speeds)
        parts.append("obstacle top speed " + " / ".join(top(s) for s in speeds) + " m/s"
                     + (" (the bottom of each range a quarter of the top)" if quarter else
                        " (ranges " + ", ".join(speeds) + ")"))
    radii = ax.get("obstacle-radius")
    if radii:
        parts.append("radius " + " / ".join(dash(x) for x in radii) + " m")
    av = ax.get("avoidance")
    if av:
        parts.append("avoidance " + " and ".join(f"`{a}`" for a in av))
    return " x ".join(parts)


def main():
    p, l = load(PLANNERS), load(LEARNED)
    lt = load(LEARNED_TANGENT) if (LEARNED_TANGENT / "report/sweep.json").exists() else None
    learned = [(s, r) for s, r in (("single", l), ("tangent", lt)) if r is not None]
    limit = time_limit_s(PLANNERS)
    out = []
    w = out.append
    sources = ["`sweeps/world-planners.toml`", "`sweeps/world-learned.toml`"] + (
        ["`sweeps/world-learned-tangent.toml`"] if lt is not None else [])
    w("# Where do the paper's conclusions hold? The world study\n")
    w(f"*Generated by `docs/world.py` from the merged reports of {join(sources)} (`docs/world.sh` "
      "runs them and this script) and from `navrec explain` of one run; every number and finding "
      "below is computed from them.*\n")

    # The default world against the paper's ordering of A1, A2 and A6.
    fastest, fastest_all, paper_slowest, a1_timeouts, a1_runs = 0, 0, 0, 0, 0
    for n in NS:
        rows = [row for row in p["rows"] if row["obstacles"] == n
                and all(row["axes"].get(k) == v for k, v in DEFAULT_WORLD.items())]
        by = {NUMBER[row["approach"]]: row["values"] for row in rows}
        trio = {k: v for k, v in by.items() if k in (1, 2, 6)}
        fastest += min(trio, key=lambda k: trio[k]["mean_with_failures_s"]) == 1
        fastest_all += min(by, key=lambda k: by[k]["mean_with_failures_s"]) == 1
        paper_slowest += max(trio, key=lambda k: trio[k]["paper_mean_s"]) == 1
        a1_timeouts += by[1]["timeouts"]
        a1_runs += by[1]["runs"]
    w("The paper gives no obstacle sizes or speeds. In our default world (radius "
      f"{dash(DEFAULT_WORLD['obstacle-radius'])} m, speed {dash(DEFAULT_WORLD['obstacle-speed'])} m/s, "
      f"avoidance `{DEFAULT_WORLD['avoidance']}`) the default behaviour A1 has the lowest mean travel "
      f"time of the paper's A1, A2 and A6 at {fastest} of {len(NS)} N (among {approaches_of(p)} at "
      f"{fastest_all}) and times out in {a1_timeouts} of its {a1_runs} runs; the "
      f"paper's Table 2 has A1 the slowest of the three at {paper_slowest} of {len(NS)} N. This study "
      "varies the world and tests each of the paper's claims "
      "with paired differences over the same test scenarios (first minus second; a failure counts "
      f"as the {limit:.0f} s limit) and 95 % bootstrap intervals ({RESAMPLES:,} resamples, seeded). A claim "
      "holds only where the interval excludes 0. Cells read `mean [interval] winner` (`?`: the "
      "interval contains 0). Each world's coverage (the obstacles' expected share of the field) is "
      "given at the N of the table.\n")

    w("## What was run\n")
    tests = runs_per_n(p)
    w(f"- `sweeps/world-planners.toml`: {p['points']} worlds, {world_text(p)}; N = "
      f"{spec_option(p, 'obstacles').replace(',', ', ')}, {spec_option(p, 'test')} test scenarios each; "
      f"the approaches that are not trained ({approaches_of(p)}): {p['done']} of {p['points']} points "
      f"done, {wall(p):.0f} point-seconds.")
    for scheme, r in learned:
        budget = spec_option(r, "budget")
        w(f"- `sweeps/{r['name']}.toml`: {r['points']} worlds, {world_text(r)}; avoidance "
          f"`{spec_option(r, 'avoidance')}`, fitness `{spec_option(r, 'fitness')}`; every learned "
          "approach retrained " + ("at the paper's budgets" if budget is None else f"at {budget}x the paper's budgets")
          + f" on training scenarios of its world; {approaches_of(r)} on the same "
          f"{spec_option(r, 'test')} test scenarios per N: {r['done']} of {r['points']} points done, "
          f"{wall(r):.0f} point-seconds.")
    # What the full grid holds that was not run.
    full = tomllib.loads(FULL_GRID.read_text())
    keys = list(full["axes"])
    grid_points = [dict(zip(keys, vals)) for vals in itertools.product(*full["axes"].values())]
    done = set()
    for _, r in learned:
        ax = spec_axes(r)
        fixed = {k: spec_option(r, k) for k in keys if k not in ax}
        for vals in itertools.product(*[ax[k] for k in keys if k in ax]):
            done.add(tuple(sorted((fixed | dict(zip([k for k in keys if k in ax], vals))).items())))
    missing = [g for g in grid_points if tuple(sorted(g.items())) not in done]
    by_fitness = {}
    for g in missing:
        by_fitness[g.get("fitness")] = by_fitness.get(g.get("fitness"), 0) + 1
    learned_walls = [c["wall_s"] for _, r in learned for c in r["commands"]]
    w(f"- **Not run here**: {len(missing)} of the full grid's {len(grid_points)} points "
      "(`sweeps/world.toml`, every learned approach retrained in every world under both fitnesses): "
      + ", ".join(f"{k} under fitness `{f}`" for f, k in sorted(by_fitness.items()))
      + f". A retrained point's own wall time was {sum(learned_walls) / max(len(learned_walls), 1):.0f} s "
      f"on average here ({len(learned_walls)} points), with several points sharing the 2 cores; "
      f"`navrec sweep slurm sweeps/world.toml` runs the {len(grid_points)} side by side on a cluster.\n")
    widths = sorted(c["hi_s"] - c["lo_s"] for c in p["comparisons"])
    test = int(spec_option(p, "test"))
    times = "twice" if test == 2 * PAPER_TEST else f"{test / PAPER_TEST:g} times"
    w(f"{test} test scenarios per N, {times} the paper's {PAPER_TEST}: the "
      f"{len(widths)} intervals of the planners' study are {widths[len(widths) // 2]:.1f} s wide at the "
      f"median (from {widths[0]:.1f} to {widths[-1]:.1f} s); a bootstrap interval narrows with the "
      f"square root of the scenarios, so at {PAPER_TEST} they would be about "
      f"{math.sqrt(test / PAPER_TEST):.1f} times wider.\n")

    w("## Claim 1: A1 is the slowest, with timeouts rising with N\n")
    for a, b in [(1, 2), (1, 6)]:
        t = tally(p, a, b)
        w(f"A{a} - A{b} over all {sum(t.values())} (world, N) cells: A{a} faster in {t['first-faster']}, "
          f"A{b} faster in {t['second-faster']}, cannot tell in {t['cannot-tell']}.\n")
    for n in NS:
        w(f"### N = {n}: A1 default - A2 manual FLC (avoidance `single`)\n")
        w(grid(p, n, 1, 2, "single"))
    w("### N = 16: A1 default - A6 potential field (avoidance `single`)\n")
    w(grid(p, 16, 1, 6, "single"))
    w("### N = 16: A1 default - A2 manual FLC under `tangent` (the paper's one correction, computed)\n")
    w(grid(p, 16, 1, 2, "tangent"))
    w(f"![A1 - A2 at N = 16, single]({copy(PLANNERS, 'diff_n16_A1-A2_avoidance_single.png')})\n")
    w(f"![A1 - A6 at N = 16, single]({copy(PLANNERS, 'diff_n16_A1-A6_avoidance_single.png')})\n")

    w(f"### A1's failures, stalls and deadlocks per world (N = 16, {'/'.join(map(str, tests))} scenarios, `single`)\n")
    w("| radius | top speed | coverage | A1 reached | timeouts | collisions | stalls | deadlocks | A2 timeouts | A2 collisions | A2 stalls | A6 stalls | A7 stalls |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    worlds16 = []
    for rad in RADII:
        for sp in SPEEDS:
            ax = {"obstacle-radius": rad, "obstacle-speed": sp, "avoidance": "single"}
            vals = {NUMBER[a]: row_of(p, 16, a, **ax) for a in ("default", "flc", "potential-field", "velocity-obstacle")}
            a1 = vals[1]
            v, u = a1["values"], vals[2]["values"]
            worlds16.append((rad, sp, a1["coverage"], {k: x["values"] for k, x in vals.items()}))
            w(f"| {rad} | {top(sp)} | {100 * a1['coverage']:.0f} % | {v['reached']} | {v['timeouts']} | "
              f"{v['collisions']} | {v['stalls']} | {v['deadlocks']} | {u['timeouts']} | {u['collisions']} | {u['stalls']} | "
              f"{vals[6]['values']['stalls']} | {vals[7]['values']['stalls']} |")
    w("")
    claims = [
        (2, 3, "A2 slower than A3"), (2, 4, "A2 slower than A4"), (2, 5, "A2 slower than A5"),
        (4, 5, "A5 slightly better than A4"), (6, 3, "A6 slower than A3"), (6, 4, "A6 slower than A4"),
        (6, 5, "A6 slower than A5"), (2, 6, "A6 faster than A2 (in between)"),
    ]
    corners = [(r, s) for r in (RADII[0], RADII[-1]) for s in (SPEEDS[0], SPEEDS[-1])]
    for scheme, lr in [("single", l), ("tangent", lt)]:
        if lr is None:
            w(f"## Claims 2-5 under `{scheme}`: not run (`sweeps/world-learned-{scheme}.toml`)\n")
            continue
        w(f"## Claims 2-5: the learned approaches (the {len(corners)} corner worlds, `{scheme}`, "
          f"fitness `{spec_option(lr, 'fitness')}`)\n")
        w(f"{lr['done']} of {lr['points']} points done, {wall(lr):.0f} point-seconds.\n")
        w("| claim | pair | N | " + " | ".join(f"r {r}, v {top(s)}" for r, s in corners) + " |")
        w("|---|---|---" + "|---" * len(corners) + "|")
        # A2 - A6 involves no training: it comes from the planners' study (same scheme).
        src = lambda a, b: (p, {"avoidance": scheme}) if (a, b) == (2, 6) else (lr, {})
        for a, b, name in claims:
            for n in NS:
                r_, extra = src(a, b)
                cells = [cell(comp(r_, n, a, b, **{"obstacle-radius": r, "obstacle-speed": s}, **extra)) for r, s in corners]
                w(f"| {name} | A{a} - A{b} | {n} | " + " | ".join(cells) + " |")
        w("")
        w(f"Over the {len(corners) * len(NS)} (corner world, N) cells of each pair:\n")
        for a, b, name in claims:
            r_, extra = src(a, b)
            t = {"first-faster": 0, "second-faster": 0, "cannot-tell": 0}
            for n in NS:
                for r, s in corners:
                    c = comp(r_, n, a, b, **{"obstacle-radius": r, "obstacle-speed": s}, **extra)
                    if c is not None:
                        t[c["verdict"]] += 1
            w(f"- {name}: first faster {t['first-faster']}, second faster {t['second-faster']}, cannot tell {t['cannot-tell']}")
        w("")

    # Which world reproduces the paper's ordering (A1 slowest against A2 at every N)?
    repro = []
    schemes = spec_axes(p)["avoidance"]
    for rad in RADII:
        for sp in SPEEDS:
            for av in schemes:
                ok = all(
                    (c := comp(p, n, 1, 2, **{"obstacle-radius": rad, "obstacle-speed": sp, "avoidance": av})) is not None
                    and c["verdict"] == "second-faster"
                    for n in NS
                )
                if ok:
                    repro.append((rad, sp, av))
    w("## Which world reproduces the paper?\n")
    t12, t16 = tally(p, 1, 2), tally(p, 1, 6)
    counts = (f"A1 is slower than A2 in {t12['second-faster']} of {sum(t12.values())} (world, N) cells "
              f"and slower than A6 in {t16['second-faster']} of {sum(t16.values())}.")
    if repro:
        w("A1 is slower than A2 at every N in: " + ", ".join(f"radius {r}, speed {s}, {a}" for r, s, a in repro)
          + ". " + counts + "\n")
    else:
        w(f"**None.** In none of the {len(RADII) * len(SPEEDS) * len(schemes)} worlds (the "
          f"{len(RADII) * len(SPEEDS)} obstacle worlds under each of " + " and ".join(f"`{s}`" for s in schemes)
          + ") is A1 slower than the manual FLC (A2) at every N; " + counts + " In this grid the "
          "paper's central finding does not follow from the obstacles' speed or size.\n")
    w("## What the runs show\n")
    w(runs_text(worlds16))
    w(EXPLAIN_TEXT)
    (ROOT / "docs/WORLD.md").write_text("\n".join(out) + "\n")


def runs_text(worlds16):
    """What the N = 16 table shows, every statement counted from it."""
    k = len(worlds16)
    stall = {(rad, sp): v[1]["stalls"] for rad, sp, _, v in worlds16}
    up_speed = sum(all(stall[(rad, a)] <= stall[(rad, b)] for a, b in zip(SPEEDS, SPEEDS[1:])) for rad in RADII)
    up_radius = sum(all(stall[(a, sp)] <= stall[(b, sp)] for a, b in zip(RADII, RADII[1:])) for sp in SPEEDS)
    sparse = (RADII[0], SPEEDS[0])
    dense = (RADII[-1], SPEEDS[-1])
    s = ("In the table of A1's failures and stalls above (N = 16, `single`), A1's stalls (its "
         f"stationary steps) never fall as the top speed rises at {up_speed} of the {len(RADII)} radii, and never fall as the "
         f"radius grows at {up_radius} of the {len(SPEEDS)} top speeds; they go from {stall[sparse]} in "
         f"the world of the smallest and slowest obstacles to {stall[dense]} in that of the largest "
         "and fastest. ")
    waits = []
    for num in (2, 6, 7):
        at_least = [(rad, sp) for rad, sp, _, v in worlds16 if v[num]["stalls"] >= v[1]["stalls"]]
        waits.append(f"A{num} ({NAME[num]}) in {len(at_least)}")
    s += f"Of the {k} worlds, the planners have at least as many stalls as A1 in: " + join(waits) + ". "
    fails, tallies = [], []
    for num in (1, 2, 6, 7):
        f = sum(v[num]["runs"] - v[num]["reached"] for _, _, _, v in worlds16)
        c = sum(v[num]["collisions"] + v[num]["collisions_from_behind"] for _, _, _, v in worlds16)
        to = sum(v[num]["timeouts"] for _, _, _, v in worlds16)
        fails.append(f"A{num} {c} of {f} ({to} timeouts)")
        tallies.append((c, to))
    runs = sum(v[1]["runs"] for _, _, _, v in worlds16)
    more = sum(c > to for c, to in tallies)
    s += (f"Over these {k} worlds ({runs} runs each), collisions among the failures: "
          + join(fails) + f"; collisions outnumber timeouts for {more} of the {len(tallies)} "
          "approaches.\n")
    return s


def explain():
    """The A1 run of the first test scenario in the world of the largest, slowest obstacles,
    explained by navrec itself."""
    rec = ROOT / "out/world-explain-default.mcap"
    cmd = ["record", "-a", "default", "-n", str(EXPLAIN_N), "-s", str(EXPLAIN_SEED), "--obstacle-radius",
           EXPLAIN_RADIUS, "--obstacle-speed", EXPLAIN_SPEED]
    subprocess.run([str(NAVREC), *cmd, "--no-cpu-time", "-o", str(rec)], check=True, capture_output=True)
    text = subprocess.run([str(NAVREC), "explain", str(rec)], check=True, capture_output=True, text=True).stdout
    text = text.replace(str(ROOT) + "/", "")
    lines = text.strip().splitlines()
    # Each step's executed motion, in order: a wait is "executed: stationary (reason)".
    executed = re.findall(r"executed: (stationary(?: \(([^)]*)\))?|\S+)", text)
    wait_flags = [e[0].startswith("stationary") for e in executed]
    waits = sum(wait_flags)
    reasons = {}
    for e in executed:
        if e[0].startswith("stationary"):
            reasons[e[1] or "no reason given"] = reasons.get(e[1] or "no reason given", 0) + 1
    longest = max((len(list(g)) for f, g in itertools.groupby(wait_flags) if f), default=0)
    cone = sorted(set(re.findall(r"no free direction within \+-(\d+) deg", text)))
    world = (f"The A1 run of the first test scenario in the world of the largest and slowest obstacles "
             f"(radius {dash(EXPLAIN_RADIUS)} m, top speed {top(EXPLAIN_SPEED)} m/s, N = {EXPLAIN_N})")
    if waits:
        s = (world + f" waits {waits} of its {len(executed)} steps ("
             + join([f"{reasons[k]} with {k}" for k in sorted(reasons)])
             + f"), at most {longest} in a row")
    else:
        s = world + f" never waits in its {len(executed)} steps"
    if cone:
        s += ("; \"no free direction\" is navrec's word for every direction within +-" + "/".join(cone)
              + " deg of the plan conflicting, the paper's \"may not be able to find collision-free path\"")
    s += ("; `navrec explain` of it (`navrec " + " ".join(cmd) + "`):\n\n```text\n"
          + "\n".join(lines[:40]) + ("\n..." if len(lines) > 40 else "") + "\n```\n")
    return s


if __name__ == "__main__":
    EXPLAIN_TEXT = explain()
    main()
