#!/usr/bin/env bash
# Run every benchmark (build/bin/workspan_bench_*) into results/bench/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench}
mkdir -p "$out"
shopt -s nullglob
for b in build/bin/workspan_bench_*; do
  echo "== $b" >&2
  "$b" --out "$out"
done
