"""Prints the tables of docs/FIDELITY.md from the report.json files docs/fidelity.sh wrote."""
import json
import sys
from pathlib import Path

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/fidelity")


def table(name):
    return json.loads((out / name / "report.json").read_text())["table"]


def cell(t, n, a):
    for c in t:
        if c["obstacles"] == n and c["approach_number"] == a:
            return c
    return None


def fmt(c):
    if c is None:
        return "-"
    fails = c["runs"] - c["reached"]
    return f'{c["mean_with_failures_s"]:.1f} ({fails})'


print("## Table 2 under revision 2 (mean travel time with failures at 324 s; failures in brackets)\n")
for name, title in [("eq20", "Eq. 20 fitness"), ("travel-time", "travel-time fitness")]:
    t = table(name)
    print(f"### {title}\n")
    print("| N | A1 | A2 | A3 | A4 | A5 | A6 | paper A1..A6 |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (4, 8, 12, 16):
        paper = " / ".join(
            f'{cell(t, n, a)["paper_mean_s"]:.0f}' if cell(t, n, a) and cell(t, n, a)["paper_mean_s"] else "-"
            for a in range(1, 7)
        )
        print(f"| {n} | " + " | ".join(fmt(cell(t, n, a)) for a in range(1, 7)) + f" | {paper} |")
    print()
    print("| N | A1 stalls | A1 timeouts | A1 collisions (frontal/behind) | `all` view A1..A6 (failures) |")
    print("|---|---|---|---|---|")
    for n in (4, 8, 12, 16):
        c = cell(t, n, 1)
        allv = " / ".join(
            f'{cell(t, n, a)["all_mean_with_failures_s"]:.1f} ({cell(t, n, a)["runs"] - cell(t, n, a)["all_reached"]})'
            for a in range(1, 7)
            if cell(t, n, a)
        )
        print(f'| {n} | {c["stalls"]} | {c["timeouts"]} | {c["collisions"]}/{c["collisions_from_behind"]} | {allv} |')
    print()
    print("| N | A1 | A2 | A3 | A4 | A5 | A6 | (CPU median us per decision) |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (4, 8, 12, 16):
        print(f"| {n} | " + " | ".join(f'{cell(t, n, a)["cpu_median_us"]:.1f}' if cell(t, n, a) else "-" for a in range(1, 7)) + " | |")
    print()

print("## Ablation: each revision-2 change switched back alone (mean with failures, failures)\n")
rows = [
    ("revision 2 (Eq. 20)", "eq20"),
    ("avoidance all", "ablation-avoidance-all"),
    ("prediction straight", "ablation-prediction-straight"),
    ("contacts all", "ablation-contacts-all"),
    ("acceleration terms anchored at the bottom (retrained)", "ablation-anchor-bottom"),
    ("no early-end penalty (retrained)", "ablation-no-early-end-penalty"),
]
for n in (4, 16):
    print(f"### N = {n}\n")
    print("| variant | A1 | A2 | A3 | A4 | A5 | A6 |")
    print("|---|---|---|---|---|---|---|")
    for label, name in rows:
        try:
            t = table(name)
        except FileNotFoundError:
            print(f"| {label} | (not run) |||||| ")
            continue
        print(f"| {label} | " + " | ".join(fmt(cell(t, n, a)) for a in range(1, 7)) + " |")
    print()
