#!/usr/bin/env bash
# Regenerates the tables of docs/LEARNING.md: the learning study's sweeps as run on the
# development VM (resumable: done points are kept), then docs/learning.py on their folders,
# whose output replaces everything after "## The tables" (the prose above it is written
# from those tables). The whole study for a cluster is sweeps/learning.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
target/release/navrec sweep run sweeps/learning-here.toml -o out/learning-here
target/release/navrec sweep run sweeps/learning-here-400.toml -o out/learning-here-400
tables=$(python3 docs/learning.py --plots docs/learning out/learning-here out/learning-here-400)
prose=$(sed '/^## The tables$/q' docs/LEARNING.md)
printf '%s\n\n%s\n' "$prose" "$tables" > docs/LEARNING.md
