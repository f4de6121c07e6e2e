#!/usr/bin/env bash
# The engine's bit check between two builds: short drops (both integrators, PC04's law and
# Hertz-Mindlin) on the committed small bed and `dem bench` on the LAMMPS bed at 1, 2 and 3
# threads, each printed as sha256 of its outputs (the drops' CSV files and JSON summary
# without wall time; the bench's final_state_crc32). Two builds step identically when their
# listings are identical:
#   DEM=/path/to/old/dem bash scripts/bit_check.sh > old.txt
#   DEM=target/release/dem bash scripts/bit_check.sh > new.txt; diff old.txt new.txt
# The listing of the last submission is scripts/expected/bit_check.txt.
# (final_state_crc32 hashes the snapshot bytes, so it also changes with the snapshot format.)
set -euo pipefail
cd "$(dirname "$0")/.."
dem=$(realpath "${DEM:-target/release/dem}")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
bed=data/bed_w75_h60_seed1.snap
cat > "$scratch/hertz.toml" <<'EOF'
kind = "hertz_mindlin"
youngs_modulus = 2e8
poisson_ratio = 0.3
restitution = 0.6
friction = 0.5
EOF

drop() {
  local name=$1; shift
  "$dem" drop --bed "$bed" --out "$scratch/$name" --no-vtk --json "$@" \
    | python3 -c 'import json,sys; d=json.load(sys.stdin); [d.pop(k,None) for k in ("wall_time_s","particle_steps_per_s","threads","provenance")]; print(json.dumps(d,sort_keys=True))' \
    > "$scratch/$name.summary"
  for f in "$scratch/$name"/*.csv "$scratch/$name.summary"; do
    printf '%s  %s/%s\n' "$(sha256sum < "$f" | cut -c1-64)" "$name" "$(basename "$f")"
  done
}

drop v238_halfstep --v0 2.38 --duration 0.02
drop v112_predicted --v0 1.12 --duration 0.05 --integrator predicted --dt 4e-6
drop v300_hertz --v0 3.0 --duration 0.01 --law "$scratch/hertz.toml"
for t in 1 2 3; do
  crc=$("$dem" bench --bed data/lammps_settled_bed.csv.gz --steps 400 --threads "$t" --json \
    | python3 -c 'import json,sys; print(json.load(sys.stdin)["final_state_crc32"])')
  printf '%s  bench/threads%s/final_state_crc32\n' "$crc" "$t"
done
