#!/usr/bin/env bash
# Runs every probe of this folder (the standard arm, 16 runs, in a world of one or two keys
# changed) into results/probes/NAME and prints each probe's columns A and B and its runs'
# bimodality per position. Usage: calibration/probes/run.sh [NAME ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=target/release/islands
[ -x "$bin" ] || cargo build --release --quiet
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
    for f in calibration/probes/*.toml; do names+=("$(basename "$f" .toml)"); done
fi
for name in "${names[@]}"; do
    "$bin" run "calibration/probes/$name.toml" --out "results/probes/$name" --quiet >/dev/null
    echo "== $name"
    "$bin" report "results/probes/$name" | grep -E '^\| (position|[0-8] |all)' || true
done
