#!/usr/bin/env bash
# Whole-run throughput, this engine (`dem bench`) vs LAMMPS, on the same settled 15 000-disk bed
# (data/lammps_settled_bed.csv.gz), same law (two-sided dashpot, as LAMMPS gran/hooke), dt = 1 µs.
#
#   usage: benches/lammps/side_by_side.sh [STEPS] [REPEATS] [THREAD_COUNTS...]
#   e.g.   benches/lammps/side_by_side.sh 5000 5 1 2
#          LMP=$(benches/lammps/build_native.sh | tail -1) benches/lammps/side_by_side.sh 5000 5 1 2
#
# Environment:
#   LMP        the LAMMPS binary (default `lmp`, Debian's package; build_native.sh builds one
#              from Debian's source with -O3 -march=native)
#   SAME_SKIN  the skin both codes run at for the like-for-like ratio, m (default 0.001, the deck's)
#   SKINS      skins scanned first, one short run each per code on 1 thread, to find each code's
#              own best skin (default "0.0003 0.0005 0.001 0.0015"; SKINS="" skips the scan and
#              runs only SAME_SKIN)
#   OMP        1 (default) also runs LAMMPS with T OpenMP threads on one rank (`-sf omp`,
#              gran/hooke/omp) when T > 1 and the binary has the OPENMP package
#   OUT        a directory to keep every per-run rate in (one file per configuration)
#   DEM        the `dem` binary to run (default: build target/release/dem first)
#   MPIRUN     how to start T ranks, followed by T (default "mpirun --allow-run-as-root
#              --oversubscribe -np")
#
# For each thread count T the configurations (LAMMPS on T MPI ranks, on T OpenMP threads; this
# engine with --threads T; each at SAME_SKIN and at its best skin; and, for T > 1, T
# independent single-thread runs of this engine at once, whose summed rate is the most T
# cores of this machine give work that shares nothing) run in turn, REPEATS rounds,
# all in one command, so every ratio compares runs from the same minutes of the machine. The
# summary gives each configuration's median and min–max, and each ratio as the median of the
# per-round ratios with their min–max, beside the CPU model, the steal per run and the load.
set -euo pipefail
steps=${1:-5000}; repeats=${2:-3}; shift $(( $# > 2 ? 2 : $# )) || true
counts=("$@"); [ ${#counts[@]} -gt 0 ] || counts=(1 2)
cd "$(dirname "$0")/../.."
lmp=${LMP:-lmp}
same_skin=${SAME_SKIN:-0.001}
skins=${SKINS-0.0003 0.0005 0.001 0.0015}
use_omp=${OMP:-1}
lmp=$(command -v "$lmp") || { echo "LAMMPS binary '$lmp' not found: apt-get install -y --no-install-recommends lammps, or LMP=\$(benches/lammps/build_native.sh | tail -1)" >&2; exit 2; }
lmp=$(realpath "$lmp")   # the runs happen in a scratch directory
# the binary as the report names it: relative to the repository when it lies inside it
lmp_shown=$(realpath --relative-base="$(pwd)" "$lmp")
if [ -n "${DEM:-}" ]; then
  dem=$DEM
else
  cargo build --release -p dem-cli >/dev/null 2>&1 || cargo build --release -p dem-cli
  dem=target/release/dem
fi
mpirun=${MPIRUN:-mpirun --allow-run-as-root --oversubscribe -np}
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
lhelp=$("$lmp" -h 2>/dev/null || true)   # captured: `lmp -h | grep -q` would die of SIGPIPE
has_omp=0; grep -qw OPENMP <<< "$(sed -n '/^Installed packages/,/^List of/p' <<< "$lhelp")" && has_omp=1
cpu=$(lscpu | awk -F: '/Model name/{gsub(/^ +/, "", $2); print $2; exit}')
lversion=$(sed -n "s/^Large-scale[^-]*- //p" <<< "$lhelp" | head -1)
echo "CPU: $cpu   cpus: $(nproc)   load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "LAMMPS: $lmp_shown ($lversion; OPENMP: $([ $has_omp = 1 ] && echo yes || echo no))"
echo "dem: $("$dem" bench --bed "$bed" --steps 1 --json | awk -F'"' '/"simd_path"|"build"/{printf "%s=%s  ", $2, $4}')"
echo "steps: $steps   repeats: $repeats   same skin: $same_skin m   scanned skins: ${skins:-none}"

# CPU time the hypervisor took from this VM while a command ran, % of busy + stolen time
cpu_ticks() { awk '/^cpu /{print $2+$3+$4, $9}' /proc/stat; }
steal_pct() { echo "$1 $2" | awk '{b=$3-$1; s=$4-$2; printf "%.0f", (b+s > 0) ? 100*s/(b+s) : 0}'; }

lammps_run() { # mode(mpi|omp) T skin nsteps -> particle-steps/s
  local mode=$1 t=$2 skin=$3 n=$4 pre="" suf=()
  if [ "$mode" = mpi ] && [ "$t" -gt 1 ]; then pre="$mpirun $t"; fi
  if [ "$mode" = omp ]; then suf=(-sf omp -pk omp "$t"); fi
  ( cd "$work" && OMP_NUM_THREADS=$([ "$mode" = omp ] && echo "$t" || echo 1) \
      $pre "$lmp" "${suf[@]}" -in "$deck" -var data bed.data -var nsteps "$n" -var skin "$skin" \
      -log log.lammps -screen none >/dev/null )
  awk -v s="$n" '/^Loop time/{printf "%.6g\n", $12*s/$4}' "$work/log.lammps"
}
dem_run() { # T skin nsteps -> particle-steps/s
  "$dem" bench --bed "$bed" --steps "$3" --threads "$1" --skin "$2" --normal-damping two-sided --json |
    awk -F': ' '/"particle_steps_per_s"/{gsub(/[ ,]/, "", $2); print $2}'
}
run_config() { # label -> runs it once, appends the rate to $work/rate_<label>, prints a line
  local label=$1 code mode t skin c0 c1 r
  IFS=: read -r code mode t skin <<< "$label"
  c0=$(cpu_ticks)
  if [ "$code" = dem ] && [ "$mode" = independent ]; then
    # T single-thread processes at once: their summed rate is what the machine gives T
    # threads that share nothing (the ceiling of T-thread scaling here)
    for k in $(seq "$t"); do dem_run 1 "$skin" "$steps" > "$work/independent_$k" & done; wait
    r=$(cat "$work"/independent_* | awk '{s += $1} END {printf "%.6g\n", s}'); rm -f "$work"/independent_*
  elif [ "$code" = dem ]; then r=$(dem_run "$t" "$skin" "$steps"); else r=$(lammps_run "$mode" "$t" "$skin" "$steps"); fi
  c1=$(cpu_ticks)
  echo "$r" >> "$work/rate_$label"
  printf "  %-26s %.4g particle-steps/s   steal %s %%\n" "$label" "$r" "$(steal_pct "$c0" "$c1")"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
spread() { sort -g | awk 'NR==1{lo=$1} {hi=$1} END{printf "%.3g–%.3g", lo, hi}'; }

# 1. Each code's own best skin: one short run per skin, 1 thread, alternating codes.
best_dem=$same_skin; best_lmp=$same_skin
if [ -n "$skins" ]; then
  scan_steps=$(( steps / 2 > 500 ? steps / 2 : 500 ))
  echo; echo "skin scan ($scan_steps steps, 1 thread / 1 rank):"
  bd=0; bl=0
  for s in $skins; do
    l=$(lammps_run mpi 1 "$s" "$scan_steps"); d=$(dem_run 1 "$s" "$scan_steps")
    printf "  skin %-7s lammps %.4g   pc04-dem %.4g\n" "$s" "$l" "$d"
    if awk -v a="$l" -v b="$bl" 'BEGIN{exit !(a > b)}'; then bl=$l; best_lmp=$s; fi
    if awk -v a="$d" -v b="$bd" 'BEGIN{exit !(a > b)}'; then bd=$d; best_dem=$s; fi
  done
  echo "  best skin: LAMMPS $best_lmp m, pc04-dem $best_dem m"
fi

# 2. The configurations, REPEATS rounds in one command.
configs=()
for t in "${counts[@]}"; do
  for s in $(printf '%s\n' "$same_skin" "$best_lmp" "$best_dem" | awk '!seen[$1]++'); do
    configs+=("lammps:mpi:$t:$s")
    if [ "$t" -gt 1 ] && [ "$use_omp" = 1 ] && [ $has_omp = 1 ]; then configs+=("lammps:omp:$t:$s"); fi
    configs+=("dem:threads:$t:$s")
  done
  if [ "$t" -gt 1 ]; then configs+=("dem:independent:$t:$best_dem"); fi
done
for r in $(seq "$repeats"); do
  echo; echo "round $r of $repeats:"
  for c in "${configs[@]}"; do run_config "$c"; done
done
echo; echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
[ -n "${OUT:-}" ] && { mkdir -p "$OUT"; cp "$work"/rate_* "$OUT"/; }

# 3. Summary: per configuration, then every ratio from per-round pairs.
echo
echo "CPU: $cpu; LAMMPS $lmp_shown; medians of $repeats rounds, particle-steps/s"
echo
echo "| configuration | median (min–max) |"
echo "|---|---|"
for c in "${configs[@]}"; do
  printf "| %s | %.4g (%s) |\n" "$c" "$(median < "$work/rate_$c")" "$(spread < "$work/rate_$c")"
done
ratio() { # name numerator denominator -> table row from per-round ratios
  [ -f "$work/rate_$2" ] && [ -f "$work/rate_$3" ] || return 0
  paste "$work/rate_$2" "$work/rate_$3" | awk '{print $1/$2}' > "$work/ratio"
  printf "| %s | %s / %s | **%.2f×** (%s) |\n" "$1" "$2" "$3" "$(median < "$work/ratio")" "$(spread < "$work/ratio")"
}
best2() { # T -> label of LAMMPS's fastest T-core configuration (by median), any skin, MPI or OpenMP
  for c in "${configs[@]}"; do
    case $c in lammps:*:"$1":*) echo "$(median < "$work/rate_$c") $c";; esac
  done | sort -g | tail -1 | cut -d' ' -f2
}
echo
echo "| ratio | runs | median of per-round ratios (min–max) |"
echo "|---|---|---|"
for t in "${counts[@]}"; do
  ratio "pc04-dem / LAMMPS, $t core(s), same skin" "dem:threads:$t:$same_skin" "lammps:mpi:$t:$same_skin"
  ratio "pc04-dem / LAMMPS, $t core(s), each at its best skin" "dem:threads:$t:$best_dem" "lammps:mpi:$t:$best_lmp"
  if [ "$t" -gt 1 ]; then
    ratio "pc04-dem / LAMMPS OpenMP, $t threads, same skin" "dem:threads:$t:$same_skin" "lammps:omp:$t:$same_skin"
    ratio "pc04-dem / LAMMPS OpenMP, $t threads, best skins" "dem:threads:$t:$best_dem" "lammps:omp:$t:$best_lmp"
    ratio "pc04-dem / LAMMPS's best $t-core configuration" "dem:threads:$t:$best_dem" "$(best2 "$t")"
    ratio "pc04-dem scaling 1 → $t threads (best skin)" "dem:threads:$t:$best_dem" "dem:threads:1:$best_dem"
    ratio "$t independent 1-thread pc04-dem runs, summed / 1 run (the machine's ceiling)" "dem:independent:$t:$best_dem" "dem:threads:1:$best_dem"
    ratio "LAMMPS scaling 1 → $t MPI ranks (best skin)" "lammps:mpi:$t:$best_lmp" "lammps:mpi:1:$best_lmp"
    ratio "LAMMPS scaling 1 rank → $t OpenMP threads (best skin)" "lammps:omp:$t:$best_lmp" "lammps:mpi:1:$best_lmp"
  fi
done
