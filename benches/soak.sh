#!/usr/bin/env bash
# Soak (issue 7): one batch of tanks stepped for a long time with random-walk actions on the GPU
# backend (lavapipe here), reporting every guard trip and whether memory grew: the process's
# resident set, and device memory where the adapter reports it. Exits non-zero if anything tripped
# or memory grew. Writes out/soak.json.
# Usage: benches/soak.sh [CASE] [TANKS] [STEPS] [BACKEND] [EPISODE_ACTIONS]
#   defaults: the built-in coarse baseline, 16 tanks, 1000 vector steps, gpu, 200 actions per
#   episode (shorter episodes reset every tank more often).
set -euo pipefail
cd "$(dirname "$0")/.."
case_file="${1:-}"
tanks="${2:-16}"
steps="${3:-1000}"
backend="${4:-gpu}"
episode_actions="${5:-200}"
cargo build --release --bin slosh
mkdir -p out
args=(bench --env --soak --backend "$backend" --envs "$tanks" --env-steps "$steps" --json
  --episode-actions "$episode_actions")
if [ -n "$case_file" ]; then
  args+=("$case_file")
fi
./target/release/slosh "${args[@]}" | tee out/soak.json
