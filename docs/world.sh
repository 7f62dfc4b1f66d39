#!/usr/bin/env bash
# Regenerates docs/WORLD.md: the world study's three sweeps (resumable: done points are kept),
# then docs/world.py, which writes WORLD.md and docs/world/*.png from their merged reports.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
target/release/navrec sweep run sweeps/world-planners.toml -o out/world-planners
target/release/navrec sweep run sweeps/world-learned.toml -o out/world-learned
target/release/navrec sweep run sweeps/world-learned-tangent.toml -o out/world-learned-tangent
python3 docs/world.py
