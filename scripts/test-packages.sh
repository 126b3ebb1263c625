#!/usr/bin/env bash
# Packages every publishable crate and runs its tests from the .crate files alone: each
# package is unpacked into a scratch workspace whose [patch.crates-io] points the crates at
# one another, so nothing outside the packages (the repository's data/, tests/ or docs/) is
# reachable. Usage: scripts/test-packages.sh  (from anywhere in the repository)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
target=$(cargo metadata --no-deps --format-version 1 | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')
cargo package --workspace --no-verify --allow-dirty --exclude workspace-tests --exclude rehab-layout-python >/dev/null
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
crates=(kinematics manipulability viewer optimiser exercise rehab-layout)
version=$(cargo metadata --no-deps --format-version 1 | python3 -c 'import json,sys; print([p["version"] for p in json.load(sys.stdin)["packages"] if p["name"]=="kinematics"][0])')
{
  echo "[workspace]"
  echo "resolver = \"2\""
  printf 'members = ['
  for c in "${crates[@]}"; do printf '"%s-%s", ' "$c" "$version"; done
  echo ']'
  echo "[patch.crates-io]"
  for c in "${crates[@]}"; do echo "$c = { path = \"$c-$version\" }"; done
  echo "[profile.release]"
  echo "codegen-units = 1"
} >"$scratch/Cargo.toml"
for c in "${crates[@]}"; do
  tar -xzf "$target/package/$c-$version.crate" -C "$scratch"
done
cp "$root/Cargo.lock" "$scratch/Cargo.lock"
cd "$scratch"
CARGO_TARGET_DIR="$target/packaged" cargo test --workspace --release
