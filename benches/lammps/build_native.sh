#!/usr/bin/env bash
# Builds LAMMPS from Debian's own source package (the version `apt-get install lammps` gives on
# this machine) the way this engine is built for speed: CMake Release, `-O3 -march=native`, with
# only the packages the benchmark deck needs (GRANULAR for gran/hooke and wall/gran, OPENMP for
# gran/hooke/omp and `-sf omp`), MPI on. The result is cached under target/lammps-native/, keyed
# by source version, flags and CPU model, so a second call returns at once:
#   benches/lammps/build_native.sh          # prints the path of the built lmp on its last line
#   LMP=$(benches/lammps/build_native.sh | tail -1) benches/lammps/side_by_side.sh 5000 5 1 2
# Needs root (apt-get) the first time: it adds a deb-src entry for the Debian archive the machine
# already uses, with the same Signed-By keyring, and installs the build tools (cmake, g++,
# dpkg-dev, libopenmpi-dev). About 10 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD/target/lammps-native
jobs=${JOBS:-$(nproc)}
flags="-O3 -march=native"
cpu=$(lscpu | awk -F: '/Model name/{gsub(/^ +/, "", $2); print $2; exit}')
mkdir -p "$root"

log() { echo "build_native: $*" >&2; }

# 1. A deb-src entry beside each Debian `deb` stanza the machine already trusts.
sources=/etc/apt/sources.list.d/debian.sources
src_list=/etc/apt/sources.list.d/pc04-dem-deb-src.sources
if ! apt-get source --print-uris lammps 2>/dev/null | grep -q "\.dsc"; then
  [ "$(id -u)" = 0 ] || { log "needs root once, to add a deb-src entry and build tools"; exit 2; }
  if [ -f "$sources" ]; then
    # deb822 stanzas: copy each `Types: deb` stanza as `Types: deb-src` (URIs, Suites,
    # Components and Signed-By unchanged).
    awk 'BEGIN{RS=""; ORS="\n\n"} /(^|\n)Types:[^\n]*deb/ {
           sub(/Types:[^\n]*/, "Types: deb-src"); print }' "$sources" > "$src_list"
  elif [ -f /etc/apt/sources.list ]; then
    sed -n 's/^deb \(.*\)$/deb-src \1/p' /etc/apt/sources.list > "${src_list%.sources}.list"
  else
    log "no Debian sources found under /etc/apt; add a deb-src entry by hand"; exit 2
  fi
  log "added $(ls "$src_list" "${src_list%.sources}.list" 2>/dev/null)"
  apt-get update -qq
fi
need=()
for p in cmake g++ make dpkg-dev libopenmpi-dev openmpi-bin; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || { log "missing ${need[*]}: run once as root"; exit 2; }
  log "installing ${need[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi

# 2. The source package, the same version as the installed binary package when there is one.
version=$(apt-cache policy lammps | awk '/Installed:/{print $2}')
[ -n "$version" ] && [ "$version" != "(none)" ] || version=$(apt-cache policy lammps | awk '/Candidate:/{print $2}')
src_version=${version%+b*}   # binNMU suffix (+b2) names no source
key="lammps $src_version | $flags | GRANULAR OPENMP MPI | $cpu"
if [ -x "$root/bin/lmp" ] && [ "$(cat "$root/stamp" 2>/dev/null)" = "$key" ]; then
  log "cached: $key"
  echo "$root/bin/lmp"; exit 0
fi
rm -f "$root/stamp"
# the unpacked source is kept while its version stands (a re-run then only rebuilds what changed)
if [ "$(cat "$root/src.version" 2>/dev/null)" != "$src_version" ]; then
  rm -rf "$root/src" "$root/build" "$root/bin" "$root/src.version"
  mkdir -p "$root/src"
  log "fetching source lammps=$src_version"
  ( cd "$root/src" && apt-get source -qq "lammps=$src_version" >&2 )
  echo "$src_version" > "$root/src.version"
fi
tree=$(find "$root/src" -mindepth 2 -maxdepth 2 -name cmake -type d | head -1)
[ -n "$tree" ] || { log "no cmake/ directory in the unpacked source"; exit 1; }

# 3. CMake Release with our flags; nothing else (no FFT, no images, no Python).
log "configuring $(dirname "$tree") with $flags ($cpu)"
cmake -S "$tree" -B "$root/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="$flags" -DCMAKE_C_FLAGS_RELEASE="$flags" \
  -DBUILD_MPI=on -DBUILD_OMP=on -DPKG_GRANULAR=on -DPKG_OPENMP=on \
  -DWITH_JPEG=off -DWITH_PNG=off -DWITH_FFMPEG=off -DWITH_GZIP=on \
  -DBUILD_SHARED_LIBS=off -DLAMMPS_EXCEPTIONS=on >"$root/cmake.log" 2>&1 ||
  { tail -30 "$root/cmake.log" >&2; exit 1; }
log "building with $jobs jobs (log: $root/make.log)"
cmake --build "$root/build" -j "$jobs" >"$root/make.log" 2>&1 || { tail -30 "$root/make.log" >&2; exit 1; }
mkdir -p "$root/bin"
cp "$root/build/lmp" "$root/bin/lmp"
packages=$("$root/bin/lmp" -h | sed -n '/^Installed packages/,/^List of/p')
for p in GRANULAR OPENMP; do
  grep -qw "$p" <<< "$packages" || { log "the built lmp lacks package $p"; exit 1; }
done
echo "$key" > "$root/stamp"
log "built: $key"
echo "$root/bin/lmp"
