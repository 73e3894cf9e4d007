#!/usr/bin/env bash
# Convergence study of the uncontrolled baseline (base still, no control): the rigid and the
# elastic baffle at fluid dp = 5, 4 and 3 mm, 40 s each, then one markdown table of what each
# run's summary.json says: η_mean, the first-harmonic mean, the response frequency, the settle
# figures, particles and wall time. A run that stops on a guard is listed with the line that
# says why. Long (hours on a CPU: see README), so it is a benchmark script, not a test.
#
# Usage: benches/convergence.sh [OUTDIR]        (default OUTDIR: out/convergence)
# Environment:
#   DURATION  simulated seconds of each run (default 40)
#   DPS       fluid spacings in metres (default "0.005 0.004 0.003")
#   MODES     baffle modes (default "moving-rigid moving-elastic")
#   JOBS      runs at once (default 1; each CPU run already uses every core)
#   BACKEND   cpu or gpu (default cpu)
#   SLOSH     a prebuilt slosh binary (default: cargo build --release, then target/release/slosh)
#
# Each run is `slosh simulate baseline_medium --dp DP --mode MODE --duration DURATION`: the
# shipped 3 mm case at the spacing asked for, so that the 6 mm baffle is modelled 2 dp thick
# where the fluid is coarser than 3 mm (10 mm at 5 mm, 8 mm at 4 mm) with its stiffness and mass
# per height kept (README, "Case files"), and as built at 3 mm. Runs already finished in OUTDIR
# (a summary.json there) are kept, so an interrupted study picks up where it stopped.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/convergence}"
duration="${DURATION:-40}"
dps="${DPS:-0.005 0.004 0.003}"
modes="${MODES:-moving-rigid moving-elastic}"
jobs="${JOBS:-1}"
backend="${BACKEND:-cpu}"
if [ -z "${SLOSH:-}" ]; then
  cargo build --release --bin slosh
  SLOSH=target/release/slosh
fi
command -v python3 >/dev/null || { echo "convergence.sh: needs python3 for its table" >&2; exit 1; }
mkdir -p "$out"

run_one() { # MODE DP
  local dir="$out/$1_dp$2"
  if [ -f "$dir/summary.json" ]; then
    echo "== $1, dp = $2 m: done before, kept ($dir)"
    return 0
  fi
  mkdir -p "$dir"
  echo "== $1, dp = $2 m, $duration s -> $dir"
  if "$SLOSH" simulate baseline_medium --dp "$2" --mode "$1" --duration "$duration" \
    --backend "$backend" --out "$dir" >"$dir/run.log" 2>&1; then
    echo "== $1, dp = $2 m: finished"
  else
    echo "== $1, dp = $2 m: stopped (see $dir/run.log)"
  fi
}

running=0
for mode in $modes; do
  for dp in $dps; do
    run_one "$mode" "$dp" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
      wait -n
      running=$((running - 1))
    fi
  done
done
wait

python3 - "$out" "$duration" $modes -- $dps <<'EOF'
import json, os, sys

out, duration = sys.argv[1], sys.argv[2]
split = sys.argv.index("--")
modes, dps = sys.argv[3:split], sys.argv[split + 1:]

def mm(v):
    return "—" if v is None else f"{1e3 * v:.1f}"

def pct(v):
    return "—" if v is None else f"{100 * v:.1f} %"

print(f"\n| baffle | dp (mm) | fluid particles | η_mean (mm) | first-harmonic mean (mm) "
      f"| response (Hz) | first-harmonic CoV | last two windows | settled | wall (s) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for mode in modes:
    for dp in dps:
        d = os.path.join(out, f"{mode}_dp{dp}")
        label = f"| {mode} | {1e3 * float(dp):g} |"
        try:
            with open(os.path.join(d, "summary.json")) as f:
                s = json.load(f)
        except FileNotFoundError:
            why = "not run"
            log = os.path.join(d, "run.log")
            if os.path.exists(log):
                lines = [l for l in open(log, errors="replace").read().replace("\r", "\n")
                         .splitlines() if l.strip()]
                errors = [l for l in lines if l.startswith("Error")]
                why = "stopped: " + (errors or lines or ["no log"])[-1]
            print(f"{label} {why} | | | | | | | |")
            continue
        st = s["settling"]
        freq = s.get("response_frequency_hz")
        print(f"{label} {s['fluid_particles']} | {mm(s['eta_mean'])} "
              f"| {mm(s['eta_mean_first_harmonic'])} "
              f"| {'—' if freq is None else f'{freq:.3f}'} "
              f"| {pct(st['first_harmonic_coefficient_of_variation'])} "
              f"| {pct(st['eta_mean_window_change_rel'])} "
              f"| {'yes' if st['settled'] else 'no'} | {s['wall_time_s']:.0f} |")
print(f"\n{duration} s each; backend and commands in {out}/*/run.log")
EOF
