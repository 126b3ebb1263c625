#!/usr/bin/env bash
# Rewrites every block of README.md and docs/*.md that quotes the tool (the markers of
# crates/cli/tests/cli/docs.rs) from the current build, then shows what changed.
# Run it after a change that moves a figure, and say why in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
REHAB_LAYOUT_UPDATE_DOCS=1 cargo test --release -q -p rehab-layout --test cli docs >/dev/null
git --no-pager diff --stat -- README.md docs
