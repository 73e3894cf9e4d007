#!/usr/bin/env bash
# The GPU benchmark, unattended, for a bare GPU machine: no Rust toolchain, no network, maybe no
# Vulkan loader. It never builds: it takes a prebuilt `slosh` (the GPU-only build, which links no
# libtorch; `scripts/gpu-bundle` makes it and a folder of .deb files on a networked machine).
#
# Usage: benches/gpu_bench.sh BIN OUTDIR [ADAPTER]
#   BIN      the slosh binary (cargo build --release --no-default-features)
#   OUTDIR   gets gpu_bench.jsonl: every JSON line of the run (parity, then one per bench point)
#   ADAPTER  use the adapter whose name contains this (default: slosh's choice, see `slosh info`)
# Environment:
#   SLOSH_GL_DEBS=DIR          .deb files (libvulkan1, ...) unpacked with dpkg -x into / when
#                              `ldconfig -p` shows no libvulkan (default: a debs/ folder beside
#                              this script, as scripts/gpu-bundle lays it out)
#   SLOSH_BENCH_ALLOW_CPU=1    bench on a CPU adapter (lavapipe) too; refused otherwise
#   SLOSH_BENCH_QUICK=1        1 and 2 tanks and a few steps: a check on a software adapter
#
# It runs: `nvidia-smi -L` (where present), `slosh info`, a parity check (a few advection steps
# of the coarse case on the device and the CPU path, the largest field gaps), then the bench:
# the coarse case at 1, 16, 64, 256 tanks and the paper case (dp = 1.5 mm) at 1, 8, 64 tanks,
# each point timed several times (median and spread) with its per-pass timestamps and commands
# per acoustic step, the CPU path on each case once in the same run for the ratio. On a real GPU
# it is sized to finish in a few minutes (under 8).
set -euo pipefail

if [ $# -lt 2 ]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  exit 2
fi
bin=$(realpath "$1")
out=$2
adapter=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
[ -x "$bin" ] || { echo "gpu_bench: $bin is not an executable" >&2; exit 2; }
mkdir -p "$out"
jsonl="$out/gpu_bench.jsonl"
: >"$jsonl"
started=$(date +%s)

say() { echo "== $*"; }

if command -v nvidia-smi >/dev/null 2>&1; then
  say "nvidia-smi -L"
  nvidia-smi -L || true
fi

# The Vulkan loader. ldconfig lives in /sbin on a machine whose PATH may not have it.
ldconfig=$(command -v ldconfig || true)
for c in /sbin/ldconfig /usr/sbin/ldconfig; do
  if [ -z "$ldconfig" ] && [ -x "$c" ]; then ldconfig=$c; fi
done
if [ -z "$ldconfig" ]; then
  echo "gpu_bench: no ldconfig on this machine (looked on PATH, in /sbin and /usr/sbin)" >&2
  exit 1
fi
if ! "$ldconfig" -p 2>/dev/null | grep -q 'libvulkan\.so'; then
  debs=${SLOSH_GL_DEBS:-$here/debs}
  if ! ls "$debs"/*.deb >/dev/null 2>&1; then
    echo "gpu_bench: no libvulkan on this machine and no .deb files in $debs" >&2
    echo "  (set SLOSH_GL_DEBS to a folder with libvulkan1's .deb; scripts/gpu-bundle fetches it)" >&2
    exit 1
  fi
  say "no libvulkan: unpacking $(ls "$debs"/*.deb | wc -l) .deb files from $debs into /"
  for f in "$debs"/*.deb; do dpkg -x "$f" /; done
  "$ldconfig"
fi

# The driver: NVIDIA's ICD where the loader finds no driver of its own.
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] && [ -f "$nvidia_icd" ]; then
  has_driver=0
  for d in /usr/share/vulkan/icd.d /etc/vulkan/icd.d /usr/local/share/vulkan/icd.d; do
    if ls "$d"/*.json >/dev/null 2>&1; then has_driver=1; fi
  done
  if [ "$has_driver" = 0 ]; then
    say "no Vulkan driver registered: VK_DRIVER_FILES=$nvidia_icd"
    export VK_DRIVER_FILES=$nvidia_icd
  fi
fi

adapter_args=()
if [ -n "$adapter" ]; then adapter_args=(--adapter "$adapter"); fi

say "slosh info"
"$bin" info

# One numeric or string field of a flat JSON line (no jq on a bare machine).
field() {
  local line=$1 key=$2
  { echo "$line" | grep -o "\"$key\":\(\"[^\"]*\"\|[-0-9.eE+]*\|null\)" || true; } |
    head -1 | cut -d: -f2- | tr -d '"'
}

say "parity: the coarse case, a few advection steps on the device and on the CPU path"
parity=$("$bin" bench baseline_coarse --backend gpu --parity --steps 4 "${adapter_args[@]}")
echo "$parity" >>"$jsonl"
device_type=$(field "$parity" device_type)
awk -v a="$(field "$parity" adapter)" -v t="$device_type" -v n="$(field "$parity" acoustic_steps)" \
  -v x="$(field "$parity" fluid_position_gap_dp)" -v v="$(field "$parity" fluid_velocity_rel_gap)" \
  -v vs="$(field "$parity" fluid_speed_max_m_s)" -v r="$(field "$parity" fluid_density_rel_gap)" \
  -v p="$(field "$parity" fluid_pressure_rel_gap)" -v ps="$(field "$parity" fluid_pressure_max_pa)" \
  -v bx="$(field "$parity" baffle_position_gap_m)" -v bv="$(field "$parity" baffle_velocity_rel_gap)" \
  -v bs="$(field "$parity" baffle_speed_max_m_s)" \
  'function e(x) { return (x == "null" || x == "") ? "-" : sprintf("%.2e", x) }
   BEGIN { printf "%s (%s), %d acoustic steps: fluid position gap %s dp; relative gaps: velocity %s (of %.3g m/s), density %s, pressure %s (of %.3g Pa); baffle position gap %s m, velocity %s (of %s m/s)\n", a, t, n, e(x), e(v), vs, e(r), e(p), ps, e(bx), e(bv), e(bs) }'

if [ "$device_type" = cpu ] && [ "${SLOSH_BENCH_ALLOW_CPU:-0}" != 1 ]; then
  echo "gpu_bench: the adapter is a CPU adapter ($(field "$parity" adapter)); refusing to bench on it." >&2
  echo "  Name a GPU adapter (see slosh info above), or set SLOSH_BENCH_ALLOW_CPU=1." >&2
  exit 1
fi

if [ "${SLOSH_BENCH_QUICK:-0}" = 1 ]; then
  coarse_envs="1 2"; paper_envs="1 2"; steps=2; repeats=2
else
  coarse_envs="1 16 64 256"; paper_envs="1 8 64"; steps=20; repeats=3
fi

failed=0
bench_case() {
  local case=$1 envs_list=$2 first=1
  for envs in $envs_list; do
    extra=()
    if [ "$first" = 1 ]; then extra=(--compare-cpu); first=0; fi
    say "bench $case, $envs tanks"
    # A point that fails (a batch the adapter refuses, a lost device) is reported and skipped,
    # so the run still reaches its summary.
    if line=$("$bin" bench "$case" --backend gpu --envs "$envs" --steps "$steps" \
      --repeats "$repeats" --json "${adapter_args[@]}" "${extra[@]}"); then
      echo "$line" | tee -a "$jsonl"
    else
      echo "gpu_bench: $case at $envs tanks failed (its error is above); going on" >&2
      failed=$((failed + 1))
    fi
  done
}
bench_case baseline_coarse "$coarse_envs"
bench_case baseline "$paper_envs"

say "summary ($jsonl)"
printf '%-16s %5s %9s %14s %8s %9s %9s %9s\n' case tanks particles "p-steps/s" spread "cmd/ac" "wall/sim" "GPU/CPU"
cpu_rate=""
while IFS= read -r line; do
  case "$line" in *'"particle_steps_per_s_samples"'*) ;; *) continue ;; esac
  c=$(field "$line" case)
  r=$(field "$line" particle_steps_per_s)
  cr=$(field "$line" cpu_particle_steps_per_s)
  if [ -n "$cr" ]; then cpu_rate=$cr; cpu_case=$c; fi
  ratio="-"
  if [ -n "$cpu_rate" ] && [ "$cpu_case" = "$c" ]; then ratio=$(awk -v a="$r" -v b="$cpu_rate" 'BEGIN { printf "%.2f", a / b }'); fi
  awk -v c="$c" -v e="$(field "$line" envs)" -v n="$(field "$line" fluid_particles)" -v r="$r" \
    -v s="$(field "$line" particle_steps_per_s_spread)" -v k="$(field "$line" commands_per_acoustic_step)" \
    -v w="$(field "$line" wall_s_per_simulated_s)" -v q="$ratio" \
    'BEGIN { printf "%-16s %5d %9d %14.3e %7.1f%% %9.1f %9.2f %9s\n", c, e, n, r, 100 * s, k, w, q }'
done <"$jsonl"
echo "GPU/CPU: the batch's aggregate particle-steps/s over the CPU path's on one tank of the same case."
echo "done in $(( $(date +%s) - started )) s; every JSON line is in $jsonl; $failed point(s) failed"
