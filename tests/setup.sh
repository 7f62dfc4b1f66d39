#!/usr/bin/env bash
# Everything the test suite needs besides Rust (the README's test command runs this first):
# the official Python MCAP reader (tests/requirements.txt) and a single-node Slurm from
# Debian's packages for the real-Slurm sweep test (tests/slurm/cluster.sh; needs root or
# sudo; on a machine that cannot run Slurm, set NAVREC_NO_SLURM=1 and the test says it is
# left out).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -r tests/requirements.txt
if [ -z "${NAVREC_NO_SLURM:-}" ]; then
    tests/slurm/cluster.sh
fi
