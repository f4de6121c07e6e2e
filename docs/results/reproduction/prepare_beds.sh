#!/usr/bin/env bash
# Prepares the campaign's 20 beds into beds/ with `dem bed` (the recipe `dem reproduce member`
# uses when a bed is missing: same seeded preparation, same snapshot bytes), two at a time on
# one thread each. Beds already there are kept. Each bed's report (metrics, phases, wall
# time) goes to beds/KEY.json. Run from anywhere:
#   bash docs/results/reproduction/prepare_beds.sh [JOBS]   (DEM=PATH: another dem binary)
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/reproduction/beds
jobs=${1:-2}
cargo build --release -p dem-cli
mkdir -p "$out"
[ -f "$out/pc04_seed1.snap" ] || cp docs/results/pc04_full/bed_seed1.snap "$out/pc04_seed1.snap"
bed() {
  local key=$1; shift
  [ -f "$out/$key.snap" ] && return 0
  "$DEM" bed "$@" --threads 1 --json --out "$out/$key.snap" > "$out/$key.json.tmp"
  mv "$out/$key.json.tmp" "$out/$key.json"
  rm -f "$out/$key.png"
}
DEM=${DEM:-target/release/dem}
export -f bed; export out DEM
{
  echo "pc04_seed2 --seed 2"
  for s in 1 2 3 4 5; do echo "w225_h65_seed$s --seed $s --width-d1 225 --height-d1 65"; [ $s -lt 3 ] || echo "pc04_seed$s --seed $s"; done
  for s in 1 2 3 4 5; do echo "pc04_cs0.286_seed$s --seed $s --settle-tangential-spring 0.2857142857142857"; done
  for s in 6 7 8 9 10; do echo "pc04_seed$s --seed $s"; done
} | xargs -P "$jobs" -L 1 bash -c 'bed "$@"' _
