#!/usr/bin/env bash
# The speed–accuracy chart (physics-spec §3). Run from the repository root on a quiet machine:
#   bash docs/results/speed_accuracy/run.sh
# Paper-level drops on the committed 4 184-grain bed (3 abscissae per time step, both
# integrators, dt 0.25–96 µs, plus far-field sleeping at 1 and 2 µs), spot-checked on the full
# 15 000-grain bed of seed 1. Runs are cached in runs/ (a rerun only redraws; delete runs/ to
# measure again). About 30 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/speed_accuracy
cargo build --release -p dem-cli
dem=target/release/dem
full=docs/results/pc04_full/bed_seed1.snap
[ -f "$full" ] || $dem bed --seed 1 --out "$full" --json > /dev/null
$dem chart speed-accuracy --out "$out" --full-bed "$full" | tee "$out/stdout.txt"
