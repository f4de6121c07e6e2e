#!/usr/bin/env bash
# Model reductions against the full model on three independently prepared full PC04 beds
# (15 000 grains, seeds 1-3), one 238 cm/s drop each. Run from the repository root:
#   bash docs/results/reductions/run.sh
# Bed snapshots go to docs/results/pc04_full (seed 1, shared) and next to this script (not
# committed; `dem bed --seed N` rebuilds them bit for bit). Runs are cached in runs/.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/reductions
cargo build --release -p dem-cli
dem=target/release/dem
beds=()
for seed in 1 2 3; do
  bed=$out/bed_seed$seed.snap
  [ "$seed" = 1 ] && bed=docs/results/pc04_full/bed_seed1.snap
  [ -f "$bed" ] || $dem bed --seed "$seed" --out "$bed" --json > "$out/bed_seed$seed.json"
  beds+=(--bed "$bed")
done
$dem chart reductions --out "$out" "${beds[@]}" | tee "$out/stdout.txt"
