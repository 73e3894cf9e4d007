"""Why a policy that sees only the observation loses the expert over a long run: the expert
cosine fitted, on its own trajectory, as a linear map of what the observation shows, then run
closed-loop beside the expert, exact and with its gain on X_b off by 1 % and 3 % (a learned
clone is never exact); beside it, the expert with its cosine's amplitude off by the same factors.

- Observation only: the command `u` (obs[59]) and the base position `X_b` (obs[60]) trace the
  expert's ellipse, and `a = w_u u + w_x X_b` reproduces it exactly, but as an undamped
  oscillator of its own: a gain error changes the loop's frequency and growth, and the error
  accumulates over the run (nothing holds its phase to the excitation's).
- With the excitation's phase: `a = (A_b cos ω(t + t_a) - u)/0.1`, the expert, given t on the
  excitation's clock through `ctx["time"]` (the environment's observation does not carry it): an
  error in `A_b` stays an error in the amplitude.

    python python/examples/expert_clone.py --case test_tiny
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import slosh

ACTION_INTERVAL = 0.05  # s, docs/method.md §5


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default="test_tiny", help="case file or shipped case (moving baffle)")
    p.add_argument("--actions", type=int, default=400, help="actions per run (400 = 20 s)")
    p.add_argument("--frequency", type=float, default=1.1, help="the case's f_e (Hz)")
    p.add_argument("--cache", default="cache", help="warm-start cache folder")
    a = p.parse_args()
    omega = 2.0 * math.pi * a.frequency

    # The expert's own trajectory: what it saw and what it did.
    env = slosh.VecEnv(a.case, num_envs=1, seed=0, episode_actions=a.actions, cache_dir=a.cache)
    obs, _ = env.reset(seed=0)
    seen, done = [], []
    for _ in range(a.actions):
        act = np.asarray(env.expert_actions(), dtype=np.float64).reshape(-1)
        seen.append([obs[0, 59], obs[0, 60]])
        done.append(act[0])
        obs, *_ = env.step(act.reshape(1, 1))
    seen, done = np.asarray(seen, np.float64), np.asarray(done, np.float64)
    assert np.all(np.abs(done) < 1.0), "the expert's actions were clipped: the fit needs them free"

    w_obs, *_ = np.linalg.lstsq(seen, done, rcond=None)
    print(f"observation-only fit: a = {w_obs[0]:.4f} u + {w_obs[1]:.4f} X_b "
          f"(rms residual {np.sqrt(np.mean((seen @ w_obs - done) ** 2)):.1e})")

    def on_obs(gain: float):
        wu, wx = w_obs[0], gain * w_obs[1]
        return lambda o, ctx: float(np.clip(wu * o[59] + wx * o[60], -1.0, 1.0))

    def on_phase(gain: float):
        # The expert itself, a = (A_b cos ω(t + t_a) - u)/Δ, with its cosine's gain scaled;
        # A_b is the expert's first command (control starts after whole periods).
        amp = float(seen[0, 0])
        step = 0.1  # m/s per unit action, docs/method.md §5

        def act(o, ctx):
            target = gain * amp * math.cos(omega * (ctx["time"] + ACTION_INTERVAL))
            return float(np.clip((target - ctx["command"]) / step, -1.0, 1.0))

        return act

    policies = {"expert": "expert"}
    for gain, label in [(1.0, "exact"), (1.01, "+1 %"), (0.99, "-1 %"), (1.03, "+3 %")]:
        policies[f"obs-only {label}"] = on_obs(gain)
        policies[f"with phase {label}"] = on_phase(gain)
    ev = slosh.evaluate(policies, a.case, actions=a.actions, cache_dir=a.cache)
    print(ev.table, end="")


if __name__ == "__main__":
    main()
