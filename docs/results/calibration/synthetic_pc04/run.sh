#!/bin/bash
# The synthetic check of `dem calibrate` on PC04's bed at the fast step (docs/calibration.md).
set -euo pipefail
cd "$(dirname "$0")/../../../.."
cargo build --release -p dem-cli
uptime
target/release/dem calibrate examples/calibration/synthetic_pc04.toml --out docs/results/calibration/synthetic_pc04 --jobs 2
