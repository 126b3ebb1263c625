#!/usr/bin/env bash
# Regenerates the golden fixtures in crates/cli/tests/golden/ from the release binary:
#   session-seed7.mcap — one EASY repetition of a control subject, seed 7, logged every 25th step
#                        (the 3-D scene too), the clock starting at 1765000000 s;
#   summary.json       — `rehab-layout optimise --json` on the embedded default scenario.
# session-seed7-json-state.mcap is not made here: it is the same session written before the state
# channels were CDR, kept as it was to check that such logs still read.
# Run it after a change that is meant to change these outputs, and say why in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/rehab-layout
out=crates/cli/tests/golden
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate --reps 1 --seed 7 --log-every 25 --scene-every 25 --start-time 1765000000 --out "$tmp/session-seed7.mcap" >/dev/null
cp "$tmp/session-seed7.mcap" "$out/session-seed7.mcap"
"$bin" optimise --json --threads 1 >"$out/summary.json"
echo "wrote $out/session-seed7.mcap and $out/summary.json"
