#!/usr/bin/env bash
# Issue 16, item 2: what moves alpha. Nine knobs at two levels each, 20 runs per level
# paired by bed and abscissa at 238 cm/s, in fast mode; then the two largest effects at 112
# and 400 cm/s (chosen from the 238 cm/s table: KNOBS below). Resumable:
#   bash docs/results/sensitivity/run.sh [JOBS]
# Beds are prepared by the members that need them (seeded: the same bytes whoever makes
# them); seeds 1-4 are the fast campaign's beds and may be copied from
# docs/results/reproduction_fast/beds/ to save their preparation.
set -euo pipefail
cd "$(dirname "$0")/../../.."
jobs=${1:-2}
dir=docs/results/sensitivity
cargo build --release -p dem-cli
DEM=${DEM:-target/release/dem}
"$DEM" reproduce --out "$dir" --fast --sensitivity --jobs "$jobs"
# the two largest effects at 238 cm/s (summary.json): the projectile mass and the loose bed
KNOBS=${KNOBS:-mass,loose-bed}
"$DEM" reproduce --out "$dir" --fast --sensitivity --speed-knobs "$KNOBS" --jobs "$jobs"
