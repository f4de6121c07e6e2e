#!/bin/bash
# The paper under the calibration's best point (issue 29, item 3): PC04's target is out of
# reach within the ranges (docs/results/calibration/pc04_alpha), so this is the closest set;
# the fast v0 scan, 20 runs at 112, 238, 300, 400 cm/s and 10 at 150, 200, 363 (110 drops on
# 10 beds prepared at that set's preparation friction).
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release -p dem-cli
uptime
target/release/dem reproduce --out docs/results/reproduction_calibrated --fast \
  --parameters docs/results/calibration/pc04_alpha/best_parameters.toml --jobs 2
