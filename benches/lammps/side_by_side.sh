#!/usr/bin/env bash
# Whole-run throughput, this engine (`dem bench`) vs LAMMPS (Debian package `lammps`, binary
# `lmp`), on the same settled 15 000-disk bed (data/lammps_settled_bed.csv.gz), same law
# (two-sided dashpot, as LAMMPS gran/hooke), dt = 1 µs. For each thread count T (LAMMPS: T MPI
# ranks; this engine: --threads T) the two codes run alternately REPEATS times in one command,
# so the ratio is fair on a shared machine; the summary gives medians, min–max spread, the
# median ratio and the engine's scaling from 1 thread, with the load average before and after.
#   usage: benches/lammps/side_by_side.sh [STEPS] [REPEATS] [THREAD_COUNTS...]
#   e.g.   benches/lammps/side_by_side.sh 5000 5 1 2
set -euo pipefail
steps=${1:-5000}; repeats=${2:-3}; shift $(( $# > 2 ? 2 : $# )) || true
counts=("$@"); [ ${#counts[@]} -gt 0 ] || counts=(1 2)
cd "$(dirname "$0")/../.."
command -v lmp >/dev/null || { echo "lmp not found: apt-get install -y --no-install-recommends lammps" >&2; exit 2; }
cargo build --release -p dem-cli >/dev/null 2>&1 || cargo build --release -p dem-cli
dem=target/release/dem
bed=data/lammps_settled_bed.csv.gz
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
gzip -dc "$bed" | awk -F, '
  /^#/ || /^id/ {next}
  {n++; line[n]=sprintf("%d %d %.9g 1000 %.9g %.9g 0", $1, $2, $3, $5, $6)}
  END {
    print "PC04 settled bed"; print ""; printf "%d atoms\n3 atom types\n\n", n
    print "0 1.026 xlo xhi"; print "0 1.0 ylo yhi"; print "-0.005 0.005 zlo zhi"; print ""
    print "Atoms # sphere"; print ""
    for (i = 1; i <= n; i++) print line[i]
  }' > "$work/bed.data"
deck="$PWD/benches/lammps/in.bench"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)   cpus: $(nproc)   steps: $steps   repeats: $repeats"
# CPU time the hypervisor took from this VM while a command ran, % of busy + stolen time
cpu_ticks() { awk '/^cpu /{print $2+$3+$4, $9}' /proc/stat; }
steal_pct() { # "before" "after" -> percent
  echo "$1 $2" | awk '{b=$3-$1; s=$4-$2; printf "%.0f", (b+s > 0) ? 100*s/(b+s) : 0}'
}
lammps_run() { # ranks -> particle-steps/s
  local pre=""; [ "$1" -gt 1 ] && pre="mpirun --allow-run-as-root --oversubscribe -np $1"
  ( cd "$work" && $pre lmp -in "$deck" -var data bed.data -var nsteps "$steps" -log log.lammps -screen none >/dev/null )
  awk -v s="$steps" '/^Loop time/{printf "%.6g\n", $12*s/$4}' "$work/log.lammps"
}
dem_run() { # threads -> particle-steps/s
  "$dem" bench --bed "$bed" --steps "$steps" --threads "$1" --normal-damping two-sided --json |
    awk -F': ' '/"particle_steps_per_s"/{gsub(/[ ,]/, "", $2); print $2}'
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for t in "${counts[@]}"; do
  : > "$work/lammps_$t"; : > "$work/dem_$t"; : > "$work/ratio_$t"
  for r in $(seq "$repeats"); do
    c0=$(cpu_ticks); l=$(lammps_run "$t"); c1=$(cpu_ticks); d=$(dem_run "$t"); c2=$(cpu_ticks)
    echo "$l" >> "$work/lammps_$t"; echo "$d" >> "$work/dem_$t"
    awk -v d="$d" -v l="$l" 'BEGIN{print d/l}' >> "$work/ratio_$t"
    printf "T=%s run %s: lammps %.4g   pc04-dem %.4g particle-steps/s   ratio %.2f   (steal %s %% / %s %%)\n" \
      "$t" "$r" "$l" "$d" "$(tail -1 "$work/ratio_$t")" "$(steal_pct "$c0" "$c1")" "$(steal_pct "$c1" "$c2")"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| threads/ranks | LAMMPS median (min–max) | pc04-dem median (min–max) | median ratio | pc04-dem scaling vs 1 thread |"
echo "|---|---|---|---|---|"
base=""
for t in "${counts[@]}"; do
  lm=$(median < "$work/lammps_$t"); dm=$(median < "$work/dem_$t"); rm=$(median < "$work/ratio_$t")
  lr="$(sort -g "$work/lammps_$t" | head -1)–$(sort -g "$work/lammps_$t" | tail -1)"
  dr="$(sort -g "$work/dem_$t" | head -1)–$(sort -g "$work/dem_$t" | tail -1)"
  [ -z "$base" ] && [ "$t" = 1 ] && base=$dm
  sc=$([ -n "$base" ] && awk -v a="$dm" -v b="$base" 'BEGIN{printf "%.2f×", a/b}' || echo "–")
  printf "| %s | %.4g (%s) | %.4g (%s) | %.2f× | %s |\n" "$t" "$lm" "$lr" "$dm" "$dr" "$rm" "$sc"
done
