#!/usr/bin/env bash
# The instruction-count performance gate (tests/benches/gate.rs): FK, Jacobian, UR IK, a station
# evaluation and a simulated session under Valgrind's callgrind through gungraun, each held under
# its committed count in tests/benches/gate-baseline.toml plus the tolerance there.
#
#   scripts/perf-gate.sh            run the gate (exit 3 on a regression)
#   scripts/perf-gate.sh --update   measure and rewrite the baseline (say why in the commit)
#
# Installs what it needs when missing: Debian's valgrind package, and gungraun-runner at the
# version of the gungraun crate in tests/Cargo.toml (the two must match).
set -euo pipefail
cd "$(dirname "$0")/.."
version=$(sed -n 's/^gungraun = "=\([0-9.]*\)"/\1/p' tests/Cargo.toml)
if [ -z "$version" ]; then
  echo "perf-gate: no pinned gungraun version in tests/Cargo.toml" >&2
  exit 1
fi
if ! command -v valgrind >/dev/null 2>&1; then
  echo "== installing valgrind (Debian package)"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
fi
export PATH="$HOME/.cargo/bin:$PATH"
if ! gungraun-runner --version 2>/dev/null | grep -q "$version"; then
  echo "== installing gungraun-runner $version"
  cargo install --quiet gungraun-runner --version "$version" --locked
fi
valgrind --version
grep -m1 "model name" /proc/cpuinfo || true
if [ "${1:-}" = "--update" ]; then
  out=$(mktemp)
  trap 'rm -f "$out"' EXIT
  # No limits while measuring: an empty baseline.
  cp tests/benches/gate-baseline.toml "$out.keep"
  sed -i '/^\[instructions\]/q' tests/benches/gate-baseline.toml
  if ! cargo bench -q -p workspace-tests --bench gate | tee "$out"; then
    mv "$out.keep" tests/benches/gate-baseline.toml
    exit 1
  fi
  rm -f "$out.keep"
  awk '/^gate::/ { split($1, p, "::"); name = p[3] }
       /^  Instructions:/ { split($2, v, "|"); print name " = " v[1] }' "$out" \
    >>tests/benches/gate-baseline.toml
  echo "wrote tests/benches/gate-baseline.toml"
else
  cargo bench -q -p workspace-tests --bench gate
fi
