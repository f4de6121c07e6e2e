#!/usr/bin/env bash
# Whole-run throughput, this engine vs LAMMPS (Debian package `lammps`, binary `lmp`), on the
# same settled 15 000-disk bed (data/lammps_settled_bed.csv.gz), same law (two-sided dashpot,
# as LAMMPS gran/hooke), dt = 1 µs, one core each, in one command so the ratio is fair on a
# shared machine.   usage: benches/lammps/side_by_side.sh [STEPS] [REPEATS]
set -euo pipefail
steps=${1:-5000}; repeats=${2:-3}
cd "$(dirname "$0")/../.."
command -v lmp >/dev/null || { echo "lmp not found: apt-get install -y --no-install-recommends lammps" >&2; exit 2; }
cargo build --release --example bed_throughput >/dev/null
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
gzip -dc data/lammps_settled_bed.csv.gz | awk -F, '
  /^#/ || /^id/ {next}
  {n++; line[n]=sprintf("%d %d %.9g 1000 %.9g %.9g 0", $1, $2, $3, $5, $6)}
  END {
    print "PC04 settled bed"; print ""; printf "%d atoms\n3 atom types\n\n", n
    print "0 1.026 xlo xhi"; print "0 1.0 ylo yhi"; print "-0.005 0.005 zlo zhi"; print ""
    print "Atoms # sphere"; print ""
    for (i = 1; i <= n; i++) print line[i]
  }' > "$work/bed.data"
for r in $(seq "$repeats"); do
  ( cd "$work" && lmp -in "$OLDPWD/benches/lammps/in.bench" -var data bed.data -var nsteps "$steps" -log log.lammps -screen none >/dev/null )
  awk -v s="$steps" '/^Loop time/{printf "lammps  run %s: %.4g particle-steps/s\n", r, $12*s/$4}' r="$r" "$work/log.lammps"
  target/release/examples/bed_throughput "$steps" | sed "s/^/pc04dem run $r: /"
done
