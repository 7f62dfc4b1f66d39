#!/usr/bin/env bash
# Regenerates every number of docs/FIDELITY.md: the experiment under revision 2 with both
# shipped knowledge-base sets, the ablation (each of revision 2's five changes switched back
# alone, at N = 4 and 16) and three open rules (docs/MODEL.md, Open rules as options). Needs a
# release build (`cargo build --release`); about ten minutes on 2 cores, most of it
# retraining for the two ablations that act through training. Then docs/fidelity_tables.py
# keeps what the page needs in docs/fidelity/data.json and rewrites the page's generated part.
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
# Open rules at run time, on the shipped knowledge bases (the learned approaches' runs record
# the mismatch): every acceleration consequent VH, no correction, the centre distance.
run experiment -o "$OUT/rules-max" --accel-rules max --force
run experiment -o "$OUT/avoidance-none" --avoidance none --force
run experiment -o "$OUT/distance-centre" --distance-input centre --force
python3 docs/fidelity_tables.py collect "$OUT"
python3 docs/fidelity_tables.py page
