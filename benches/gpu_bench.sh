#!/usr/bin/env bash
# GPU bench in one go, for a machine with a real GPU: builds slosh (release) and runs
# `slosh bench --backend gpu` on the paper-resolution baseline (dp = 1.5 mm) with 1, 8 and 64
# tanks, one JSON line each, plus the CPU path on the same case for the ratio.
# Usage: benches/gpu_bench.sh [ADAPTER_SUBSTRING] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
adapter="${1:-}"
steps="${2:-20}"
cargo build --release --bin slosh
bin=target/release/slosh
"$bin" info
args=(--backend gpu --steps "$steps" --json)
if [ -n "$adapter" ]; then
  args+=(--adapter "$adapter")
fi
for envs in 1 8 64; do
  extra=()
  if [ "$envs" = 1 ]; then
    extra=(--compare-cpu)
  fi
  "$bin" bench assets/cases/baseline.toml "${args[@]}" --envs "$envs" "${extra[@]}"
done
