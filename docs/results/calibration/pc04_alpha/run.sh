#!/bin/bash
# PC04's calibration: alpha = 0.0064 s/cm at 238 cm/s, six parameters (docs/calibration.md).
set -euo pipefail
cd "$(dirname "$0")/../../../.."
cargo build --release -p dem-cli
uptime
target/release/dem calibrate examples/calibration/pc04_alpha.toml --out docs/results/calibration/pc04_alpha --jobs 2
