#!/usr/bin/env bash
# Issue 15, items 2 and 4: the paper at full statistical strength in fast mode, and the check
# that its beds (prepared at the fast step) are the reference beds' equals. Resumable
# (finished beds and members are kept); the one command that regenerates it all:
#   bash docs/results/reproduction_fast/run.sh [JOBS]
# 1. the campaign's 32 beds with `dem bed --fast`, JOBS at a time on one thread each
#    (beds/KEY_fast.snap + their reports beds/KEY_fast.json: metrics, contacts, phases,
#    wall time);
# 2. `dem reproduce compare-beds` against the committed 1 us beds of the same seeds
#    (bed_equivalence/; the beds of seeds without a reference bed, PC04 11-16, 65 d1 9-12
#    and loose 13-16, are prepared for the variants' own baselines and have no partner);
# 3. the campaign, `dem reproduce --fast --strength` (400 drops, 340 in its statistics; summary.json, figures,
#    README.md here; wall times in summary.json's provenance);
# 4. its drops against the same drops at the fast step on the reference beds
#    (docs/results/coarse_dt/dt*us_predicted), `dem reproduce compare` (drops_on_fast_beds/).
set -euo pipefail
cd "$(dirname "$0")/../../.."
jobs=${1:-2}
dir=docs/results/reproduction_fast
cargo build --release -p dem-cli
DEM=${DEM:-target/release/dem}
mkdir -p "$dir/beds"
bed() {
  local key=$1; shift
  [ -f "$dir/beds/$key.snap" ] && return 0
  "$DEM" bed --fast "$@" --threads 1 --json --out "$dir/beds/$key.snap" > "$dir/beds/$key.json.tmp"
  mv "$dir/beds/$key.json.tmp" "$dir/beds/$key.json"
  rm -f "$dir/beds/$key.png"
}
export -f bed; export dir DEM
{
  for s in $(seq 1 16); do echo "pc04_seed${s}_fast --seed $s"; done
  for s in 1 2 3 4 9 10 11 12; do echo "w225_h65_seed${s}_fast --seed $s --width-d1 225 --height-d1 65"; done
  for s in 1 2 3 4 13 14 15 16; do echo "pc04_cs0.286_seed${s}_fast --seed $s --settle-tangential-spring 0.2857142857142857"; done
} | xargs -P "$jobs" -L 1 bash -c 'bed "$@"' _
"$DEM" reproduce compare-beds --reference docs/results/reproduction/beds \
  --candidate "$dir/beds" --out "$dir/bed_equivalence"
"$DEM" reproduce --fast --strength --out "$dir" --jobs "$jobs"
fast_us=$(python3 -c "import json;print(round(json.load(open('$dir/plan.json'))['sizes']['dt_s']*1e6))")
"$DEM" reproduce compare --reference "docs/results/coarse_dt/dt${fast_us}us_predicted" \
  --control "$dir" --out "$dir/drops_on_fast_beds"
