#!/usr/bin/env bash
# Regenerates docs/CALIBRATION.md: the selection sweep of the paper's open rules (192 models,
# A1, A2 and A6 on 20 test scenarios per N), its ranking, the held-out sweep of the best models
# and the default on 40 other scenarios per N, the learned approaches retrained at the best
# models, then the page from the sweeps' outputs. About 10 minutes on 2 cores (sweeps resume:
# done points are kept).
set -euo pipefail
cd "$(dirname "$0")/.."
NAVREC=${NAVREC:-target/release/navrec}
"$NAVREC" sweep run sweeps/calibration.toml -o out/calibration
python3 docs/calibration.py select out/calibration
"$NAVREC" sweep run sweeps/calibration-holdout.toml -o out/calibration-holdout --force
"$NAVREC" sweep run sweeps/calibration-retrain.toml -o out/calibration-retrain --force
python3 docs/calibration.py collect out/calibration out/calibration-holdout out/calibration-retrain
python3 docs/calibration.py page
