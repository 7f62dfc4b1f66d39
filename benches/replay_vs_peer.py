#!/usr/bin/env python3
"""`navrec replay --save` against its naive peer (benches/naive_replay.py), measured in one run
(issue 25): both replay the same recordings into an .rrd, in turn (navrec, peer, navrec, peer
...), so that a drift in the machine's speed touches both alike; the ratio is taken pair by
pair and its median reported, with each side's median wall and CPU seconds.

    python3 benches/replay_vs_peer.py [--navrec target/release/navrec] [--runs 3] [DIR]

DIR holds the recordings to replay (every *.mcap in it); without it, `navrec experiment`
records its 560 runs into a temporary folder first. Needs the Python packages of
tests/requirements.txt (rerun-sdk, mcap), which tests/setup.sh installs.

The last line is the bound that the machine's cores put on any replay: navrec's CPU seconds
over the number of cores is the shortest wall time its work can take however it is spread,
so the peer's wall over that is the largest ratio a perfectly parallel navrec could reach.
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd):
    """Wall and CPU seconds (user + system of the child) of one run of `cmd`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({done.returncode}): {done.stderr.strip()[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", nargs="?", type=Path, help="folder of recordings (*.mcap)")
    ap.add_argument("--navrec", default=str(ROOT / "target" / "release" / "navrec"))
    ap.add_argument("--runs", type=int, default=3, help="pairs to time (default 3)")
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("--runs must be at least 1")
    if not Path(a.navrec).is_file():
        sys.exit(f"no navrec binary at {a.navrec} (cargo build --release, or --navrec PATH)")
    with tempfile.TemporaryDirectory(prefix="navrec-replay-bench-") as tmp:
        tmp = Path(tmp)
        folder = a.dir
        if folder is None:
            folder = tmp / "experiment"
            print(f"recording `navrec experiment` into {folder} ...", file=sys.stderr)
            timed([a.navrec, "experiment", "--out", str(folder)])
        files = sorted(str(p) for p in Path(folder).glob("*.mcap"))
        if not files:
            sys.exit(f"no *.mcap recordings in {folder}")
        ours = [a.navrec, "replay", "--save", str(tmp / "navrec.rrd"), *files]
        peer = [sys.executable, str(ROOT / "benches" / "naive_replay.py"), str(tmp / "peer.rrd"), *files]
        # One untimed run of each: file cache and Python imports warm for both.
        timed(ours)
        timed(peer)
        rows = []
        for k in range(a.runs):
            print(f"pair {k + 1}/{a.runs} ...", file=sys.stderr)
            rows.append((timed(ours), timed(peer)))
        med = statistics.median
        ours_wall, ours_cpu = med(r[0][0] for r in rows), med(r[0][1] for r in rows)
        peer_wall, peer_cpu = med(r[1][0] for r in rows), med(r[1][1] for r in rows)
        ratio = med(r[1][0] / r[0][0] for r in rows)
        cores = os.cpu_count() or 1
        print(f"| {len(files)} recordings, {a.runs} pairs | wall s (median) | CPU s (median) | .rrd MB |")
        print("|---|---|---|---|")
        for name, wall, cpu, rrd in [
            ("`navrec replay --save`", ours_wall, ours_cpu, "navrec.rrd"),
            ("naive peer", peer_wall, peer_cpu, "peer.rrd"),
        ]:
            size = (tmp / rrd).stat().st_size / 1e6
            print(f"| {name} | {wall:.2f} | {cpu:.2f} | {size:.1f} |")
        print()
        print(f"navrec is {ratio:.2f}x faster than the peer (median of the pairs' wall ratios).")
        print(
            f"Bound of {cores} cores: navrec's {ours_cpu:.2f} CPU s take at least "
            f"{ours_cpu / cores:.2f} s wall, at most {peer_wall / (ours_cpu / cores):.1f}x the peer."
        )


if __name__ == "__main__":
    main()
