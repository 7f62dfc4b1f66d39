#!/usr/bin/env bash
# Is a change behaviour-neutral? Compares this build's outputs with a baseline navrec binary
# (e.g. one built at the commit before the change): the goldens, the experiment's tables
# with the shipped knowledge bases (apart from the CPU columns), and N = 4 retrainings of
# the three learned approaches against the shipped knowledge bases, byte for byte.
# Usage: docs/neutral.sh BASELINE_NAVREC [NAVREC]   (from the repository's root)
set -uo pipefail
BASE=${1:?usage: docs/neutral.sh BASELINE_NAVREC [NAVREC]}
NAVREC=${2:-./target/release/navrec}
T=$(mktemp -d /tmp/neutral.XXXX)
trap 'rm -rf "$T"' EXIT
fail=0
echo "== golden check"; $NAVREC golden check | tail -1 || fail=1
echo "== experiment with the shipped knowledge bases, both builds"
$BASE experiment -o "$T/base" >/dev/null 2>&1 || { echo "baseline experiment failed"; fail=1; }
$NAVREC experiment -o "$T/new" >/dev/null 2>&1 || { echo "experiment failed"; fail=1; }
cmp <(cut -d, -f1-17 "$T/base/table2.csv") <(cut -d, -f1-17 "$T/new/table2.csv") \
  && echo "table2.csv same apart from the CPU columns" || fail=1
cmp "$T/base/runs.csv" "$T/new/runs.csv" && echo "runs.csv same" || fail=1
for a in nn-flc ga-flc ga-anfis; do
  $NAVREC train -a $a -n 4 -o "$T/$a-n4.json" >/dev/null 2>&1 || { echo "train $a failed"; fail=1; }
  cmp "recordings/kb/$a-n4.json" "$T/$a-n4.json" && echo "$a-n4.json byte-identical" || fail=1
done
[ $fail = 0 ] && echo "ALL NEUTRAL" || { echo "SOMETHING CHANGED"; exit 1; }
