"""Stable-Baselines3's TD3 on `slosh.VecEnv`, then the trained actor, the expert and no control
compared by η_mean (the table `slosh train` ends with). Runs in .venv-examples
(``./scripts/setup-python-examples``: full torch, SB3, Ray).

    .venv-examples/bin/python python/examples/sb3_td3.py --case test_tiny --steps 300
"""

from __future__ import annotations

import argparse

import numpy as np
from stable_baselines3 import TD3
from stable_baselines3.common.noise import NormalActionNoise

import slosh
from slosh.sb3 import SB3VecEnv


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=None, help="case file or shipped case (default: built-in)")
    p.add_argument("--envs", type=int, default=2, help="tanks stepped together")
    p.add_argument("--steps", type=int, default=2000, help="env-steps of training, all tanks")
    p.add_argument("--learning-starts", type=int, default=100, help="random env-steps first")
    p.add_argument("--backend", default="cpu", choices=["cpu", "gpu"])
    p.add_argument("--cache", default="cache", help="warm-start cache folder")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-actions", type=int, default=400, help="actions per evaluation run")
    p.add_argument("--eval-periods", type=int, default=10, help="periods averaged in η_mean")
    p.add_argument("--save", default=None, help="where to save the SB3 model (.zip)")
    a = p.parse_args()

    env = SB3VecEnv(
        slosh.VecEnv(a.case, num_envs=a.envs, backend=a.backend, seed=a.seed, cache_dir=a.cache)
    )
    model = TD3(
        "MlpPolicy",
        env,
        learning_starts=a.learning_starts,
        action_noise=NormalActionNoise(np.zeros(1), 0.1 * np.ones(1)),
        train_freq=(1, "step"),
        gradient_steps=-1,  # one update per env-step of each tank
        seed=a.seed,
        device="cpu",
        verbose=1,
    )
    model.learn(total_timesteps=a.steps, log_interval=1)
    if a.save:
        model.save(a.save)
    print(f"trained on {a.steps} env-steps, {env.blow_ups} blow-ups")

    def trained(obs: np.ndarray, ctx: dict) -> float:
        action, _ = model.predict(obs, deterministic=True)
        return float(action[0])

    ev = slosh.evaluate(
        {"td3 (sb3)": trained, "expert": "expert"},
        a.case,
        actions=a.eval_actions,
        periods=a.eval_periods,
        backend=a.backend,
        cache_dir=a.cache,
    )
    print(ev.table, end="")


if __name__ == "__main__":
    main()
