#!/usr/bin/env bash
# The four crates package and build as crates.io would take them, in dependency order
# (dem-core, dem-scenarios, dem-cli, pc04-dem), without uploading; each package stays well
# under crates.io's 10 MB limit. CI runs this after the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
# Cargo verifies each package against the workspace's own packages through a temporary
# registry, and reuses that registry's unpacked sources of an unchanged name and version
# (CARGO_HOME/registry/src/-HASH/NAME-VERSION) from an earlier dry run: a stale copy would
# be built instead of today's. Those unpacked copies of this workspace's crates go first.
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
for stale in "${CARGO_HOME:-$HOME/.cargo}"/registry/src/-*/{dem-core,dem-scenarios,dem-cli,pc04-dem}-"$version"; do
  [ -d "$stale" ] && rm -rf "$stale"
done
rm -rf target/package
cargo publish --workspace --dry-run --allow-dirty
limit=$((10 * 1024 * 1024))
for name in dem-core dem-scenarios dem-cli pc04-dem; do
  crate=$(find target/package -name "$name-[0-9]*.crate" | head -1)
  [ -n "$crate" ] || { echo "no package for $name" >&2; exit 1; }
  size=$(stat -c %s "$crate")
  echo "$name: $size bytes packaged"
  [ "$size" -lt "$limit" ] || { echo "$crate is over crates.io's 10 MB limit" >&2; exit 1; }
done
