#!/usr/bin/env bash
# Issue 29, item 4: the factorial map of alpha. Packing (preparation mu 0 / 1), the drop's
# tangential law (viscous / Cundall-Strack), the grains' mu (0.28 / 0.56) and the bed height
# (65 / 72 d1) in the half fraction I = -ABCD with two centre points, every cell at 112, 238
# and 400 cm/s on 4 beds (one preparation per packing and height) x 2 abscissae; the projectile's mu (0.14 / 0.56) apart
# from the grains' at 238 cm/s on the spec cell's beds. 256 drops on 20 beds, fast mode.
# Resumable (finished beds and members are kept):
#   bash docs/results/factorial/run.sh [JOBS]
set -euo pipefail
cd "$(dirname "$0")/../../.."
jobs=${1:-2}
dir=docs/results/factorial
cargo build --release -p dem-cli
DEM=${DEM:-target/release/dem}
"$DEM" reproduce --out "$dir" --fast --factorial --jobs "$jobs"
