#!/usr/bin/env bash
# The median recorded cpu_time_ns over ten recorded flc runs at N = 16 (test seeds 0..9)
NAVREC=${1:-./target/release/navrec}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for i in 0 1 2 3 4 5 6 7 8 9; do s=$(( 1000000 + i )); $NAVREC record -a flc -n 16 -s $s -o $T/r$s.mcap >/dev/null 2>&1 || echo "record failed $s"; done
$NAVREC export --format csv -o $T/x $T/*.mcap >/dev/null 2>&1 || echo export failed
python3 - "$T/x/decisions.csv" <<'PY'
import csv,sys,statistics
rows=list(csv.DictReader(open(sys.argv[1])))
v=[int(r['cpu_time_ns']) for r in rows]
print(f"recorded: {len(v)} decisions, median {statistics.median(v)/1e3:.2f} us")
PY
