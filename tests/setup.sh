#!/usr/bin/env bash
# Everything the test suite needs besides Rust (the README's test command runs this first):
# the official Python MCAP reader (tests/requirements.txt) and a single-node Slurm from
# Debian's packages for the real-Slurm sweep test (tests/slurm/cluster.sh; needs root or
# sudo; on a machine that cannot run Slurm, set NAVREC_NO_SLURM=1 and the test says it is
# left out), and Debian's Chromium for the browser test (NAVREC_NO_BROWSER=1 likewise).
set -euo pipefail
cd "$(dirname "$0")/.."
# The Python packages, installed only when one is missing or at another version than the
# pinned one (so that a second run does no work).
if ! python3 - tests/requirements.txt <<'PY'
import re, sys
from importlib.metadata import PackageNotFoundError, version

missing = []
for line in open(sys.argv[1]):
    m = re.match(r"\s*([A-Za-z0-9_.-]+)==(\S+)", line)
    if not m:
        continue
    name, pinned = m.groups()
    try:
        if version(name) != pinned:
            missing.append(f"{name}=={pinned} (found {version(name)})")
    except PackageNotFoundError:
        missing.append(f"{name}=={pinned}")
if missing:
    print("installing " + ", ".join(missing), file=sys.stderr)
    sys.exit(1)
PY
then
    python3 -m pip install -q -r tests/requirements.txt
fi
if [ -z "${NAVREC_NO_SLURM:-}" ]; then
    tests/slurm/cluster.sh
fi
# Debian's Chromium and its WebDriver for the browser test of the report's and the sweep's
# pages (tests/suite/browser.rs), installed only when missing; NAVREC_NO_BROWSER=1 leaves them out
# (and the test says it is left out).
if [ -z "${NAVREC_NO_BROWSER:-}" ] && ! { [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; }; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "installing chromium and chromium-driver" >&2
    $sudo apt-get update -qq
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver
fi
