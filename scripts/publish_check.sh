#!/usr/bin/env bash
# The four crates package and build as crates.io would take them, in dependency order
# (dem-core, dem-scenarios, dem-cli, pc04-dem), without uploading; each package stays well
# under crates.io's 10 MB limit. CI runs this after the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo publish --workspace --dry-run --allow-dirty
limit=$((10 * 1024 * 1024))
for name in dem-core dem-scenarios dem-cli pc04-dem; do
  crate=$(find target/package -name "$name-[0-9]*.crate" | head -1)
  [ -n "$crate" ] || { echo "no package for $name" >&2; exit 1; }
  size=$(stat -c %s "$crate")
  echo "$name: $size bytes packaged"
  [ "$size" -lt "$limit" ] || { echo "$crate is over crates.io's 10 MB limit" >&2; exit 1; }
done
