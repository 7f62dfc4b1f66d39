#!/usr/bin/env python3
"""The size of navrec's pages and the time until their scripts have run in headless
Chromium (docs/PERFORMANCE.md): report.html of the paper's whole experiment (560 runs: 4
cases x 7 approaches x 20 scenarios, the shipped knowledge bases) and sweep.html of a
10,000-point sweep (100 seeds x 100 test counts, planned with `sweep slurm --dry-run`, every
point given the report of one real point, as `navrec bench` does, then `navrec sweep
report`). Targets: the experiment's page under 3 MB and ready in under 1 s, the sweep's under
10 MB.

    cargo build --release && python3 docs/pages_bench.py [target/release/navrec]

Needs what tests/setup.sh installs (Debian's chromium and chromium-driver, selenium). The
ready time is `window.navrecReady`, performance.now() when the page's last script has run
(from the start of the navigation), over three fresh browsers.
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from browser_check import ready  # noqa: E402


def navrec(binary, *args, ok=(0,)):
    o = subprocess.run([binary, *args], cwd=ROOT, capture_output=True, text=True)
    if o.returncode not in ok:
        raise SystemExit(f"navrec {' '.join(args)} exited {o.returncode}: {o.stderr}")
    return o.stdout


def experiment(binary, tmp):
    out = tmp / "experiment"
    navrec(binary, "experiment", "-o", str(out))
    return out / "report.html"


def big_sweep(binary, tmp):
    """A sweep folder of 10,000 done points, each with the report of one real point."""
    one = tmp / "one.toml"
    one.write_text('job = "experiment"\n[base]\nobstacles = "4"\ntest = 2\napproaches = "default,flc"\n')
    navrec(binary, "sweep", "run", str(one), "-o", str(tmp / "one"), "-q")
    report = next((tmp / "one" / "points").glob("*/report.json")).read_bytes()
    numbers = lambda r: ", ".join(str(i) for i in r)
    big = tmp / "big.toml"
    big.write_text(
        'job = "experiment"\n[base]\nobstacles = "4"\napproaches = "default,flc"\n'
        f"[axes]\nseed = [{numbers(range(100))}]\ntest = [{numbers(range(1, 101))}]\n"
    )
    d = tmp / "big"
    navrec(binary, "sweep", "slurm", str(big), "-o", str(d), "--dry-run")
    for p in json.loads((d / "sweep.json").read_text())["points"]:
        pd = d / "points" / p["id"]
        pd.mkdir(parents=True, exist_ok=True)
        (pd / "report.json").write_bytes(report)
        (pd / "done").write_text(json.dumps({"id": p["id"], "wall_s": 0.1}))
    navrec(binary, "sweep", "report", str(d))
    return d / "report" / "sweep.html"


def main():
    binary = str(Path(sys.argv[1]).resolve()) if len(sys.argv) > 1 else str(ROOT / "target/release/navrec")
    with tempfile.TemporaryDirectory(prefix="navrec-pages-") as t:
        tmp = Path(t)
        rows = []
        for name, page in [("report.html, 560 runs", experiment(binary, tmp)), ("sweep.html, 10,000 points", big_sweep(binary, tmp))]:
            size, times = ready(str(page))
            rows.append((name, size, times))
        print("| page | size | ready in headless Chromium (3 loads) |\n|---|---|---|")
        for name, size, times in rows:
            print(f"| {name} | {size / 1e6:.2f} MB | {', '.join(f'{t:.0f} ms' for t in times)} |")


if __name__ == "__main__":
    main()
