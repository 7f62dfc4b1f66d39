"""The departures of navrec's model from the paper's text, measured on an experiment's
recordings (docs/MODEL.md, "Departures from the paper's text, measured").

Usage: python3 docs/departures.py EXPERIMENT_DIR [CENTRE_DIR]
  EXPERIMENT_DIR: `navrec experiment -o DIR` (the default model);
  CENTRE_DIR: the same experiment with `--distance-input centre` (optional).
Reads every run recording (*.mcap, not *.train.mcap) with the official Python MCAP reader and
prints Markdown: the paper's travel-time formula against the recorded (exact) travel time,
the distance input's offset, the time-limit view and the CPU time per decision.
"""
import json
import math
import statistics
import sys
from pathlib import Path

from mcap.reader import make_reader

DT = 16.0
TURN_THRESHOLD_DEG = 0.5


def runs(d):
    for p in sorted(Path(d).glob("*.mcap")):
        if p.name.endswith(".train.mcap"):
            continue
        msgs = {"/run/config": [], "/planner/decision": [], "/run/summary": []}
        with open(p, "rb") as f:
            for _, ch, m in make_reader(f).iter_messages(topics=list(msgs)):
                msgs[ch.topic].append(json.loads(m.data))
        yield p.name, msgs["/run/config"][0], msgs["/planner/decision"], msgs["/run/summary"][0]


def savings(decisions):
    """The paper's time saving, (7a - a1) dT / (32 a) per step that keeps the previous
    step's direction (section 2.3.1), a the previous step's acceleration, a1 this one's."""
    total = 0.0
    for prev, cur in zip(decisions, decisions[1:]):
        moves = ("move", "final_approach")
        if prev["kind"] not in moves or cur["kind"] not in moves:
            continue
        turn = math.degrees(abs(math.remainder(cur["final_heading"] - prev["final_heading"], math.tau)))
        if turn > TURN_THRESHOLD_DEG:
            continue
        a, a1 = prev["final_accel"], cur["final_accel"]
        total += (7 * a - a1) * DT / (32 * a)
    return total


def main():
    exp = sys.argv[1]
    diffs, cpu, reached, all_runs = [], [], 0, 0
    per_approach = {}
    for name, config, decisions, summary in runs(exp):
        all_runs += 1
        cpu += [d["cpu_time_ns"] for d in decisions]
        if summary["outcome"] != "reached":
            continue
        reached += 1
        s = savings(decisions)
        diffs.append(s)
        per_approach.setdefault(config["approach"], []).append(s)
    print(f"Runs read: {all_runs} ({reached} reached G) in {exp}.\n")
    print("**The paper's travel-time formula.** T = sum dT + dT/4 - sum (7a - a1) dT / (32 a) + T_rem "
          "applied to each reached run's own steps, against the recorded travel time (the exact "
          "integral of the same speed profile; the paper's formula subtracts its saving from a "
          "step of fixed duration, where the exact motion covers more ground in that step):\n")
    print("| approach | reached runs | the formula shorter by, mean s | largest s |")
    print("|---|---|---|---|")
    for a, v in sorted(per_approach.items()):
        print(f"| {a} | {len(v)} | {statistics.mean(v):.1f} | {max(v):.1f} |")
    print(f"| all | {len(diffs)} | {statistics.mean(diffs):.1f} | {max(diffs):.1f} |\n")
    report = json.loads((Path(exp) / "report.json").read_text())
    gaps = [(c["mean_with_failures_s"] - c["mean_s"], c) for c in report["table"]
            if c["mean_s"] is not None and c["approach_number"] <= 6]
    worst = max(gaps, key=lambda g: g[0])
    print("**Failures counted at the 324 s limit.** The paper does not say how its means treat a run "
          "that fails; ours count it at the time limit (4 + 20 x 16 s). Against the mean over the runs "
          f"that reached G, this adds {statistics.mean(g for g, _ in gaps):.1f} s on average over the "
          f"{len(gaps)} cells of A1-A6 and at most {worst[0]:.1f} s (A{worst[1]['approach_number']} at "
          f"N = {worst[1]['obstacles']}, {worst[1]['runs'] - worst[1]['reached']} failures); the report "
          "tables both.\n")
    cpu_sorted = sorted(x for x in cpu if x > 0)
    if cpu_sorted:
        med = cpu_sorted[len(cpu_sorted) // 2] / 1e3
        p99 = cpu_sorted[min(len(cpu_sorted) - 1, int(0.99 * len(cpu_sorted)))] / 1e3
        print(f"**CPU time per decision.** Median {med:.1f} us, p99 {p99:.1f} us over {len(cpu_sorted)} "
              "decisions on this machine; the paper reports 0.6 to 9.8 ms per decision on a Pentium IV "
              f"(section 4), {600 / med:,.0f} to {9800 / med:,.0f} times the median here.\n")
    if len(sys.argv) > 2:
        centre = sys.argv[2]
        t_gap = json.loads((Path(exp) / "report.json").read_text())
        t_cen = json.loads((Path(centre) / "report.json").read_text())
        print("**The distance input.** The planners' distance is the surface gap (ours) or the centre "
              "distance (the paper's words), which is the gap plus r_R + r_O = 0.30-0.80 m. Mean travel "
              "time with failures at 324 s (failures), gap / centre:\n")
        print("| N | A2 | A6 |")
        print("|---|---|---|")
        for n in (4, 8, 12, 16):
            row = []
            for a in (2, 6):
                cells = [next((c for c in t["table"] if c["obstacles"] == n and c["approach_number"] == a), None)
                         for t in (t_gap, t_cen)]
                if None in cells:
                    row.append("-")
                    continue
                row.append(" / ".join(f'{c["mean_with_failures_s"]:.1f} ({c["runs"] - c["reached"]})' for c in cells))
            print(f"| {n} | " + " | ".join(row) + " |")
        print()


if __name__ == "__main__":
    main()
