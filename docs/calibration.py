"""The search of the paper's open rules for its Table 2 (docs/CALIBRATION.md), from a sweep's
own outputs. The stages, run by docs/calibration.sh:

  python3 docs/calibration.py select out/calibration
      ranks the selection sweep's points (sweeps/calibration.toml) by their distance to the
      paper's Table 2 and writes sweeps/calibration-holdout.toml: the best points and the
      default model on 40 other test scenarios per N;
  python3 docs/calibration.py collect out/calibration out/calibration-holdout [out/calibration-retrain]
      keeps what the page needs from both sweeps' report.json files in docs/calibration/data.json
      (committed);
  python3 docs/calibration.py page      writes docs/CALIBRATION.md from docs/calibration/data.json;
  python3 docs/calibration.py check     exits 1 when docs/CALIBRATION.md is not what `page` writes
      (tests/suite/docs_generated.rs runs it).

A model's score (computed here, from each point's report.json):
  - orderings: of the paper's 12 orderings among A1, A2 and A6 (at each N: A1 slower than A2,
    A1 slower than A6, A2 slower than A6), how many hold with a paired 95 % interval that
    excludes 0, and how many are contradicted the same way (the reverse order, interval
    excluding 0); "cannot tell" is neither;
  - relative error: the mean over the 12 cells (A1, A2, A6 at N = 4, 8, 12, 16) of
    |our mean - the paper's mean| / the paper's mean, failures counted at the 324 s limit.
Ranked by orderings held (more first), then contradicted (fewer first), then relative error.
"""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NS = (4, 8, 12, 16)
# The paper's orderings among A1, A2, A6: (slower, faster) by approach number.
ORDERINGS = [(1, 2), (1, 6), (2, 6)]
AXES = ["accel-rules", "avoidance", "conflict", "distance-input", "obstacle-speed", "obstacle-radius"]
DEFAULT = {
    "accel-rules": "ours",
    "avoidance": "single",
    "conflict": "clearance",
    "distance-input": "gap",
    "obstacle-speed": "0.05,0.2",
    "obstacle-radius": "0.25,0.75",
}
TOP = 3


DATA = ROOT / "docs" / "calibration" / "data.json"
PAGE = ROOT / "docs" / "CALIBRATION.md"


def sweep_points(sweep_dir):
    """(axes, report, id) of every point of a sweep folder that is done, the report reduced
    to what the page reads."""
    sweep = json.loads((Path(sweep_dir) / "sweep.json").read_text())
    for p in sweep["points"]:
        d = Path(sweep_dir) / "points" / p["id"]
        if not (d / "done").exists():
            continue
        r = json.loads((d / "report.json").read_text())
        report = {
            "table": [{k: c[k] for k in ("obstacles", "approach_number", "runs", "reached",
                                         "mean_with_failures_s", "paper_mean_s")} for c in r["table"]],
            "comparisons": [{k: c[k] for k in ("obstacles", "first_number", "second_number", "interval")}
                            for c in r["comparisons"]
                            if {c["first_number"], c["second_number"]} <= {1, 2, 3, 4, 5, 6}
                            and any({c["first_number"], c["second_number"]} == set(o) for o in ORDERINGS)],
        }
        axes = {k: p["options"].get(k, DEFAULT.get(k)) for k in AXES}
        yield axes, report, p["id"]


def points(source):
    """The points of a sweep folder, or of a stage of docs/calibration/data.json."""
    if isinstance(source, list):
        return [(x["axes"], x["report"], x["id"]) for x in source]
    return list(sweep_points(source))


def collect(select_dir, holdout_dir, retrain_dir=None):
    data = {"select": [], "holdout": [], "retrain": []}
    for stage, d in (("select", select_dir), ("holdout", holdout_dir), ("retrain", retrain_dir)):
        if d and (Path(d) / "sweep.json").exists():
            data[stage] = [{"axes": a, "report": r, "id": i} for a, r, i in sweep_points(d)]
    def rounded(v):
        # Millisecond precision: the page prints tenths.
        if isinstance(v, float):
            return round(v, 3)
        if isinstance(v, dict):
            return {k: rounded(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rounded(x) for x in v]
        return v

    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(rounded(data), sort_keys=True, separators=(",", ":")) + "\n")
    print(f"wrote {DATA.relative_to(ROOT)}")


def cell(report, n, a):
    return next((c for c in report["table"] if c["obstacles"] == n and c["approach_number"] == a), None)


def verdict(report, n, slower, faster):
    """'holds', 'contradicted' or 'cannot tell' for "A<slower> is slower than A<faster>" at N."""
    for c in report["comparisons"]:
        i = c["interval"]
        if c["obstacles"] != n:
            continue
        if (c["first_number"], c["second_number"]) == (slower, faster):
            return {"second-faster": "holds", "first-faster": "contradicted"}.get(i["verdict"], "cannot tell")
        if (c["first_number"], c["second_number"]) == (faster, slower):
            return {"first-faster": "holds", "second-faster": "contradicted"}.get(i["verdict"], "cannot tell")
    return "cannot tell"


def score(report):
    held = contradicted = 0
    for n in NS:
        for s, f in ORDERINGS:
            v = verdict(report, n, s, f)
            held += v == "holds"
            contradicted += v == "contradicted"
    errors = []
    for n in NS:
        for a in (1, 2, 6):
            c = cell(report, n, a)
            if c and c["paper_mean_s"]:
                errors.append(abs(c["mean_with_failures_s"] - c["paper_mean_s"]) / c["paper_mean_s"])
    rel = sum(errors) / len(errors) if errors else float("nan")
    return held, contradicted, rel


def rank_key(item):
    held, contradicted, rel = item[1]
    return (-held, contradicted, rel)


def ranked(source):
    scored = [(axes, score(r), r, pid) for axes, r, pid in points(source)]
    return sorted(scored, key=rank_key)


def write_sweep(name, comment, approaches, models, extra=()):
    """Writes sweeps/<name>.toml: an experiment sweep of `approaches` (and the `extra` TOML
    lines of its [base]) over the zipped `models` (one value of every axis each), held out on
    seed offset 100 (scenarios 1000100-1000139)."""
    lines = [f"# {c}" for c in comment] + [
        f"#   navrec sweep run sweeps/{name}.toml -o out/{name}",
        f'name = "{name}"',
        'job = "experiment"',
        "",
        "[base]",
        f'approaches = "{approaches}"',
        "test = 40",
        "seed = 100",
        *extra,
        "",
        "[zip.model]",
    ]
    for k in AXES:
        lines.append(f"{k} = [" + ", ".join(json.dumps(m[k]) for m in models) + "]")
    out = ROOT / "sweeps" / f"{name}.toml"
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out.relative_to(ROOT)} ({len(models)} models)")


def select(sweep_dir):
    rows = ranked(sweep_dir)
    top = [axes for axes, *_ in rows[:TOP]]
    best = top + ([] if DEFAULT in top else [DEFAULT])
    write_sweep("calibration-holdout", [
        "The held-out stage of the calibration (docs/CALIBRATION.md), written by",
        "`python3 docs/calibration.py select out/calibration` from the selection sweep's ranking:",
        f"its {TOP} best models and the default, on 40 test scenarios per N that the selection never",
        "saw (seed offset 100: scenarios 1000100-1000139).",
    ], "default,flc,potential-field", best)
    # The learned approaches retrained (paper budgets, training seed 101) at the best models,
    # all six approaches on the held-out scenarios.
    write_sweep("calibration-retrain", [
        "The learned approaches retrained at the calibration's best models (docs/CALIBRATION.md),",
        "written by `python3 docs/calibration.py select out/calibration`: all six approaches on the",
        "held-out scenarios, the learned ones trained under each model at the paper's budgets.",
    ], "default,flc,nn-flc,ga-flc,ga-anfis,potential-field", top, extra=["retrain = true"])


def model_text(axes):
    parts = [f"{k} {axes[k]}" for k in AXES if axes[k] != DEFAULT[k]]
    return ", ".join(parts) if parts else "the default model"


def table2(report, approaches=(1, 2, 6)):
    out = ["| N | " + " | ".join(f"A{a} ours (failures)" for a in approaches) + " | " +
           " | ".join(f"A{a} paper" for a in approaches) + " |",
           "|---" * (1 + 2 * len(approaches)) + "|"]
    for n in NS:
        ours = []
        paper = []
        for a in approaches:
            c = cell(report, n, a)
            ours.append("-" if c is None else f'{c["mean_with_failures_s"]:.1f} ({c["runs"] - c["reached"]})')
            paper.append("-" if c is None or c["paper_mean_s"] is None else f'{c["paper_mean_s"]:.1f}')
        out.append(f"| {n} | " + " | ".join(ours) + " | " + " | ".join(paper) + " |")
    return "\n".join(out)


def orderings_table(report):
    out = ["| N | A1 slower than A2 | A1 slower than A6 | A2 slower than A6 |", "|---|---|---|---|"]
    for n in NS:
        row = []
        for s, f in ORDERINGS:
            c = next((c for c in report["comparisons"] if c["obstacles"] == n
                      and {c["first_number"], c["second_number"]} == {s, f}), None)
            v = verdict(report, n, s, f)
            if c is None:
                row.append("-")
                continue
            i = c["interval"]
            sign = 1 if (c["first_number"], c["second_number"]) == (s, f) else -1
            lo, hi = sorted((sign * i["lo_s"], sign * i["hi_s"]))
            row.append(f'{v}: {sign * i["mean_s"]:+.1f} s [{lo:+.1f}, {hi:+.1f}]')
        out.append(f"| {n} | " + " | ".join(row) + " |")
    return "\n".join(out)


def page_text(data):
    sel = ranked(data["select"])
    held = ranked(data["holdout"])
    total = len(sel)
    best_held = held[0]
    n_orderings = 3 * len(NS)
    a1_slowest = [h for h in held if all(verdict(h[2], n, 1, 2) == "holds" and verdict(h[2], n, 1, 6) == "holds" for n in NS)]
    any_a1_slower = [x for x in sel if any(verdict(x[2], n, 1, 2) == "holds" or verdict(x[2], n, 1, 6) == "holds" for n in NS)]
    lines = [
        "# Calibration: is there a reading of the paper in which the default behaviour is the slowest?",
        "",
        "Generated by `docs/calibration.sh` (`docs/calibration.py`) from the outputs of the sweeps",
        "`sweeps/calibration.toml` and `sweeps/calibration-holdout.toml`; every number and sentence",
        "below is computed from their report.json files. The rules searched are the open rules of",
        "docs/MODEL.md (\"Open rules as options\") and the world's obstacle speed and radius, for the",
        "approaches that need no training: A1 (default behaviour), A2 (manual FLC), A6 (potential field).",
        "",
        "A model's score: of the paper's 12 orderings among A1, A2 and A6 (at each N: A1 slower than",
        "A2, A1 slower than A6, A2 slower than A6), how many hold with a paired 95 % bootstrap interval",
        "that excludes 0, how many are contradicted with one, and the mean relative error of the 12",
        "means (failures at 324 s) against the paper's Table 2. Ranked by orderings held, then",
        "contradicted, then relative error.",
        "",
        f"## Selection: {total} models on the 20 test scenarios of each N",
        "",
        "| rank | model | orderings held / contradicted (of 12) | relative error |",
        "|---|---|---|---|",
    ]
    for k, (axes, (h, c, rel), _, _) in enumerate(sel[:10], 1):
        lines.append(f"| {k} | {model_text(axes)} | {h} / {c} | {100 * rel:.1f} % |")
    default_sel = next(((k, x) for k, x in enumerate(sel, 1) if x[0] == DEFAULT), None)
    if default_sel:
        k, (axes, (h, c, rel), _, _) = default_sel
        lines.append(f"| {k} | {model_text(axes)} | {h} / {c} | {100 * rel:.1f} % |")
    dist = {}
    for _, (h, _, _), _, _ in sel:
        dist[h] = dist.get(h, 0) + 1
    lines += [
        "",
        "Orderings held, over all models: " + ", ".join(f"{h} held in {m}" for h, m in sorted(dist.items(), reverse=True)) + ".",
        f"Models in which A1 is slower than A2 or A6, with an interval excluding 0, at one N or more: {len(any_a1_slower)} of {total}.",
        "",
        "## Held out: the best models and the default on 40 other test scenarios per N",
        "",
        "Seed offset 100 (scenarios 1000100-1000139), which the selection never saw.",
        "",
        "| model | orderings held / contradicted (of 12) | relative error |",
        "|---|---|---|",
    ]
    for axes, (h, c, rel), _, _ in held:
        lines.append(f"| {model_text(axes)} | {h} / {c} | {100 * rel:.1f} % |")
    for axes, (h, c, rel), report, _ in held:
        lines += ["", f"### {model_text(axes)}", "", table2(report), "", orderings_table(report)]
    lines += ["", "## The answer", ""]
    if a1_slowest:
        lines.append("A model consistent with the text in which A1 is slower than both A2 and A6 at every N, with "
                     "intervals excluding 0, on the held-out scenarios: " + "; ".join(model_text(h[0]) for h in a1_slowest) + ".")
    else:
        h, c, rel = best_held[1]
        lines.append(
            f"No model searched makes A1 slower than both A2 and A6 at every N on the held-out scenarios. "
            f"The best held-out model ({model_text(best_held[0])}) holds {h} of the paper's {n_orderings} "
            f"orderings and contradicts {c}, at a mean relative error of {100 * rel:.1f} %.")
    # Which statements of the paper cannot hold together: A1 failing as often as the paper
    # says (1 + 3 + 7 + 9 = 20 of 80 runs) while its planners fail less.
    failing = []
    for axes, _, report, _ in sel:
        f = {a: sum(cell(report, n, a)["runs"] - cell(report, n, a)["reached"] for n in NS) for a in (1, 2, 6)}
        if f[1] >= 20:
            failing.append((axes, f))
    fewer = [x for x in failing if x[1][2] < x[1][1] and x[1][6] < x[1][1]]
    lines += [
        "",
        f"The paper's A1 fails in 20 of its 80 runs (1, 3, 7 and 9 of 20 at N = 4-16), and the paper reports "
        f"no failure of another approach. Of the {total} models searched, {len(failing)} make A1 fail in 20 or more of its 80 selection runs; "
        f"in {len(fewer)} of them both A2 and A6 fail less often than A1"
        + (" (" + "; ".join(f"{model_text(a)}: A1 {f[1]}, A2 {f[2]}, A6 {f[6]}" for a, f in fewer[:5]) + ")" if fewer else "")
        + ". Median failures of A1 / A2 / A6 over those models: "
        + (" / ".join(str(sorted(f[a] for _, f in failing)[len(failing) // 2]) for a in (1, 2, 6)) if failing else "-")
        + " of 80. Every approach shares the collision-avoidance scheme (section 3.1: A1's \"collision between the "
        "robot and the most critical obstacle is avoided with the help of a collision avoidance scheme\"), so a reading "
        "that makes the avoidance fail makes the planners fail with it.",
    ]
    if data.get("retrain"):
        lines += ["", "## The learned approaches retrained at the best models", "",
                  "Every approach on the 40 held-out scenarios per N; A3-A5 trained under each model "
                  "(`experiment --retrain`: the paper's budgets, training seed 101, the 100 training scenarios).", ""]
        for axes, _, report, _ in ranked(data["retrain"]):
            fails = {a: sum(cell(report, n, a)["runs"] - cell(report, n, a)["reached"] for n in NS) for a in range(1, 7)}
            slowest = [n for n in NS if max(range(1, 7), key=lambda a: cell(report, n, a)["mean_with_failures_s"]) == 1]
            lines += [f"### {model_text(axes)}", "", table2(report, approaches=(1, 2, 3, 4, 5, 6)), "",
                      "Failures of 160 runs, A1-A6: " + ", ".join(str(fails[a]) for a in range(1, 7))
                      + f". A1 has the highest mean of the six at N = {', '.join(map(str, slowest)) if slowest else 'none'}.", ""]
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "select":
        select(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == "collect":
        collect(*sys.argv[2:5])
    elif sys.argv[1:] == ["page"]:
        PAGE.write_text(page_text(json.loads(DATA.read_text())))
        print(f"wrote {PAGE.relative_to(ROOT)}")
    elif sys.argv[1:] == ["check"]:
        if PAGE.read_text() != page_text(json.loads(DATA.read_text())):
            sys.exit(f"{PAGE.relative_to(ROOT)} differs from what docs/calibration.py writes from "
                     f"{DATA.relative_to(ROOT)}: run `python3 docs/calibration.py page`")
        print("docs/CALIBRATION.md matches its data")
    else:
        sys.exit(__doc__)
