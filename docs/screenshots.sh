#!/usr/bin/env bash
# docs/report.png and docs/sweep.png: the demo's report.html and a small sweep's sweep.html as
# headless Chromium shows them (tests/browser_check.py's browser: Debian's chromium and
# chromium-driver, as tests/setup.sh installs them). Seconds, after `cargo build --release`.
set -euo pipefail
cd "$(dirname "$0")/.."
navrec=$PWD/target/release/navrec
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Run where the page then names the folder as the README's demo does (out/demo).
(cd "$tmp" && "$navrec" demo -o out/demo > /dev/null)
cat > "$tmp/speeds.toml" <<'TOML'
name = "speeds"
job = "experiment"
[base]
obstacles = "8"
test = 5
approaches = "default,flc,ga-flc,potential-field"
[axes]
obstacle-speed = ["0.05,0.2", "0.1,0.3", "0.15,0.4"]
seed = [0, 10, 20, 30]
TOML
# Its points run in other worlds than the shipped ga-flc was trained in, and say so.
"$navrec" sweep run "$tmp/speeds.toml" -o "$tmp/sweep" -q > /dev/null 2>&1
python3 tests/browser_check.py screenshot "$tmp/out/demo/report.html" docs/report.png 1900
python3 tests/browser_check.py screenshot "$tmp/sweep/report/sweep.html" docs/sweep.png 1500
