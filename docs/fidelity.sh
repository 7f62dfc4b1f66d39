#!/usr/bin/env bash
# Regenerates every number of docs/FIDELITY.md: the experiment under revision 2 with both
# shipped knowledge-base sets, and the ablation (each of revision 2's five changes switched
# back alone, at N = 4 and 16). Needs a release build (`cargo build --release`); about ten
# minutes on 2 cores, most of it retraining for the two ablations that act through training.
set -euo pipefail
cd "$(dirname "$0")/.."
NAVREC=${NAVREC:-target/release/navrec}
OUT=${OUT:-out/fidelity}
mkdir -p "$OUT"
run() { echo "+ navrec $*" >&2; "$NAVREC" "$@" > /dev/null; }
# The experiment (Table 2), shipped knowledge bases: Eq. 20 and travel-time fitness.
run experiment -o "$OUT/eq20" --force
run experiment -o "$OUT/travel-time" --kb-dir recordings/kb/travel-time --force
# Approach 7 (not in the paper) with the sensing range of a whole step (docs/MODEL.md).
run experiment --approaches velocity-obstacle --vo-range 6.4 -o "$OUT/a7-range-6.4" --force
# Ablation. Avoidance, prediction and contacts act at run time: the shipped (revision 2)
# knowledge bases are used, and each run records the mismatch with their training.
run experiment -n 4,16 -o "$OUT/ablation-avoidance-all" --avoidance all --force
run experiment -n 4,16 -o "$OUT/ablation-prediction-straight" --prediction straight --force
run experiment -n 4,16 -o "$OUT/ablation-contacts-all" --contacts all --force
# The anchoring and the early-end penalty act through training: retrain at N = 4 and 16.
run experiment -n 4,16 -o "$OUT/ablation-anchor-bottom" --accel-anchor bottom --retrain --force
run experiment -n 4,16 -o "$OUT/ablation-no-early-end-penalty" --early-end-penalty 0 --retrain --force
python3 docs/fidelity_tables.py "$OUT"
