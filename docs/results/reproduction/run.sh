#!/usr/bin/env bash
# The full-mode PC04 reproduction (100 drops on 15 000-grain beds), resumable: rerun to
# continue a campaign cut short; finished members are kept in members/. Run from anywhere:
#   bash docs/results/reproduction/run.sh [--jobs N | --jobs 1 --threads T]
# The 20 beds are committed in beds/ (prepare_beds.sh remakes any that is missing, with the
# seeded recipe `dem reproduce member` uses); all 100 members are committed too (the figure
# run gzipped), so a rerun only collects.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/reproduction
cargo build --release -p dem-cli
bash "$out/prepare_beds.sh"
target/release/dem reproduce --out "$out" "$@"
