#!/usr/bin/env bash
# How members 0028 onwards were run: two single-thread `dem reproduce member` loops side by
# side on this 2-core VM, each on its own beds (no bed prepared twice), variants at 238 cm/s
# first, then rounds 4-5 of the v0 scan, then the 112 cm/s ensemble. Resumable like run.sh
# (finished members are skipped); `touch STOP_FILE` ends both loops after their current
# member. Then: target/release/dem reproduce collect --out docs/results/reproduction
#   bash docs/results/reproduction/run_pairs.sh [STOP_FILE]
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/reproduction
stop=${1:-/tmp/reproduce.stop}
cargo build --release -p dem-cli
loop() {
  for i in "$@"; do
    [ -f "$stop" ] && break
    target/release/dem reproduce member --out "$out" --index "$i" --threads 1 || echo "member $i failed" >&2
  done
}
# loop A: beds pc04 seeds 1, 2, 4, 6, 8, 10, 65 d1 seeds 3-4; loop B: pc04 seeds 3, 5, 7, 9,
# 65 d1 seed 5, loose-cs seeds 4-5
loop 28 33 37 39 38 30 31 32 34 35 36 40 50 51 52 53 54 60 61 62 63 64 70 71 72 73 74 80 81 82 83 84 90 91 92 93 94 &
loop 98 43 47 49 48 99 41 42 44 45 46 55 56 57 58 59 65 66 67 68 69 75 76 77 78 79 85 86 87 88 89 &
wait
