#!/usr/bin/env bash
# The full PC04 scene: 15 000-disk bed, drops at 238 cm/s. Run from the repository root:
#   bash docs/results/pc04_full/run.sh
# Outputs land next to this script (the bed snapshot itself is not committed: ~2 MB, and
# `dem bed --seed 1` rebuilds it bit for bit).
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=docs/results/pc04_full
cargo build --release -p dem-cli
dem=target/release/dem
# 1. settle the PC04 bed (seed 1) and save it
$dem bed --seed 1 --out $out/bed_seed1.snap --json > $out/bed_seed1.stdout
# 2. drop at v0 = 2.38 m/s on it (PC04 law: normal damping on loading only)
$dem drop --bed $out/bed_seed1.snap --v0 2.38 --out $out/drop_v238_loading --json > $out/drop_v238_loading.stdout
# 3. the same drop on the LAMMPS-settled bed (identical packing for side-by-side runs), with
#    the two-sided dashpot of LAMMPS gran/hooke
$dem drop --bed data/lammps_settled_bed.csv.gz --v0 2.38 --normal-damping two-sided --out $out/drop_v238_lammps_bed_two_sided --json > $out/drop_v238_lammps_bed_two_sided.stdout
# 4. and with the PC04 law on that bed, to separate the bed from the law
$dem drop --bed data/lammps_settled_bed.csv.gz --v0 2.38 --out $out/drop_v238_lammps_bed_loading --json > $out/drop_v238_lammps_bed_loading.stdout
