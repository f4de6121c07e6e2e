#!/usr/bin/env bash
# The full-mode PC04 reproduction (95 drops on 15 000-grain beds), resumable: rerun to
# continue a campaign cut short; finished members are kept in members/. Run from anywhere:
#   bash docs/results/reproduction/run.sh [--threads T]
# Beds of seeds 1-3 are the ones the other documented runs made with the same seeded recipe
# (`dem bed --seed N`, bit-identical to a fresh preparation); they are copied when present
# to save their preparation. Snapshots are not committed.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/reproduction
cargo build --release -p dem-cli
mkdir -p "$out/beds"
for pair in 1:docs/results/pc04_full/bed_seed1.snap 2:docs/results/reductions/bed_seed2.snap 3:docs/results/reductions/bed_seed3.snap; do
  seed=${pair%%:*}; src=${pair#*:}
  [ -f "$out/beds/pc04_seed$seed.snap" ] || [ ! -f "$src" ] || cp "$src" "$out/beds/pc04_seed$seed.snap"
done
target/release/dem reproduce --out "$out" "$@"
