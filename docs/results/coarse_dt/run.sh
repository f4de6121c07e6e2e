#!/usr/bin/env bash
# Issue 15, item 1: the coarse-step equivalence study against the 1 us reference campaign
# (docs/results/reproduction), at the margins fixed beforehand in docs/coarse_dt_margins.md.
# Resumable (finished members are kept); the one command that regenerates it all:
#   bash docs/results/coarse_dt/run.sh [JOBS]
# Candidates: dt 16, 8, 4 us with the predicted-velocity integrator on all 100 members;
# 1 us predicted (the integrator control) and 2 us on members 0-19, in the order run here.
# The reference's 20 beds and all 100 of its members are committed. Every candidate drops on
# the reference's own beds (beds/ links to docs/results/reproduction/beds, prepared by
# prepare_beds.sh there if missing). Then `dem reproduce compare` writes equivalence.json,
# equivalence.png/.svg and README.md here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
jobs=${1:-2}
ref=docs/results/reproduction
study=docs/results/coarse_dt
cargo build --release -p dem-cli
dem=target/release/dem
bash "$ref/prepare_beds.sh" "$jobs"
candidate() {
  local name=$1; shift
  mkdir -p "$study/$name"
  ln -sfn ../../reproduction/beds "$study/$name/beds"
  "$dem" reproduce --out "$study/$name" --jobs "$jobs" --integrator predicted --no-figures "$@"
}
candidate dt16us_predicted --dt 16e-6
candidate dt8us_predicted --dt 8e-6
candidate dt4us_predicted --dt 4e-6
candidate dt1us_predicted --dt 1e-6 --members 0-19
candidate dt2us_predicted --dt 2e-6 --members 0-19
"$dem" reproduce compare --reference "$ref" --out "$study" \
  --candidate "$study/dt16us_predicted" --candidate "$study/dt8us_predicted" \
  --candidate "$study/dt4us_predicted" --control "$study/dt2us_predicted" \
  --control "$study/dt1us_predicted"
