"""TD3 with its env runners spread over a Ray cluster: Ray actors each own a `slosh.VecEnv`
(their own tanks, on their machine's CPU or GPU) and step it with the current actor; one
learner (Stable-Baselines3's TD3, in this driver process) adds their transitions to its replay
buffer and trains. Ray does the distribution: actors, object transfer and placement. Runs in
.venv-examples (``./scripts/setup-python-examples``).

On one machine (a local cluster of 2 CPUs, two runners):

    .venv-examples/bin/python python/examples/ray_train.py --case test_tiny --rounds 3

On a cluster: ``ray start --head`` on the head machine, ``ray start --address=HEAD:6379`` on
each other one (each with this checkout set up by ``./scripts/setup-python-examples`` at the
same path), then on the head ``ray_train.py --address auto --runners 8``. The runners are
placed one per CPU slot, spread over the machines; each computes its case's warm start into
its own ``--cache`` if missing. The learner and the final evaluation run in the driver.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import ray

import slosh


def actor_weights(model) -> list[tuple[np.ndarray, np.ndarray]]:
    """The SB3 actor's layers (Linear, ReLU, ..., Linear, Tanh) as numpy (weight, bias)."""
    import torch.nn as nn

    return [
        (m.weight.detach().cpu().numpy(), m.bias.detach().cpu().numpy())
        for m in model.actor.mu
        if isinstance(m, nn.Linear)
    ]


def act(weights, obs: np.ndarray) -> np.ndarray:
    """The actor's forward pass in numpy (the runners need no torch)."""
    h = obs
    for i, (w, b) in enumerate(weights):
        h = h @ w.T + b
        h = np.maximum(h, 0.0) if i + 1 < len(weights) else np.tanh(h)
    return h


@ray.remote
class Runner:
    """Owns N tanks and steps them with the learner's actor and Gaussian exploration noise
    (uniform random actions before the first weights arrive)."""

    def __init__(self, case, num_envs, backend, cache_dir, seed, episode_actions):
        self.env = slosh.VecEnv(
            case,
            num_envs=num_envs,
            backend=backend,
            cache_dir=cache_dir,
            episode_actions=episode_actions,
            progress=False,
        )
        self.obs, _ = self.env.reset(seed=seed)
        self.rng = np.random.default_rng(seed)
        self.returns = np.zeros(self.env.num_envs)
        self.host = os.uname().nodename

    def collect(self, weights, steps: int, noise: float):
        """`steps` vector steps: the transitions (obs, next_obs, action, reward, terminated)
        without the blow-ups, and the returns of the episodes that ended."""
        out = {k: [] for k in ("obs", "next_obs", "action", "reward", "terminated")}
        finished, blow_ups = [], 0
        n = self.env.num_envs
        for _ in range(steps):
            if weights is None:
                a = self.rng.uniform(-1.0, 1.0, size=(n, 1))
            else:
                a = act(weights, self.obs) + noise * self.rng.normal(size=(n, 1))
            a = np.clip(a, -1.0, 1.0).astype(np.float32)
            obs, reward, terminated, truncated, info = self.env.step(a)
            next_obs = obs.copy()
            for k in np.flatnonzero(info.get("_final_obs", np.zeros(n, bool))):
                next_obs[k] = info["final_obs"][k]
            keep = ~info["blow_up"]
            blow_ups += int((~keep).sum())
            for key, value in zip(out, (self.obs, next_obs, a, reward, terminated)):
                out[key].append(value[keep])
            self.returns += np.where(keep, reward, 0.0)
            for k in np.flatnonzero(terminated | truncated):
                if keep[k]:
                    finished.append(float(self.returns[k]))
                self.returns[k] = 0.0
            self.obs = obs
        batch = {k: np.concatenate(v) for k, v in out.items()}
        return batch, finished, blow_ups, self.host


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=None, help="case file or shipped case (default: built-in)")
    p.add_argument("--address", default=None, help="Ray cluster address ('auto' to join one)")
    p.add_argument("--num-cpus", type=int, default=2, help="CPUs of a local cluster")
    p.add_argument("--runners", type=int, default=2, help="Ray actors, each with its tanks")
    p.add_argument("--envs", type=int, default=1, help="tanks per runner")
    p.add_argument("--backend", default="cpu", choices=["cpu", "gpu"])
    p.add_argument("--rounds", type=int, default=20, help="collect-then-train rounds")
    p.add_argument("--round-steps", type=int, default=50, help="vector steps per runner per round")
    p.add_argument("--warmup-rounds", type=int, default=1, help="rounds of random actions first")
    p.add_argument("--updates", type=float, default=1.0, help="gradient steps per transition")
    p.add_argument("--noise", type=float, default=0.1, help="exploration noise (std)")
    p.add_argument("--batch-size", type=int, default=256, help="the learner's minibatch")
    p.add_argument("--episode-actions", type=int, default=200)
    p.add_argument("--cache", default="cache", help="warm-start cache folder (on every node)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-actions", type=int, default=400, help="actions per evaluation run")
    p.add_argument("--eval-periods", type=int, default=10, help="periods averaged in η_mean")
    a = p.parse_args()

    from stable_baselines3 import TD3
    from stable_baselines3.common.logger import configure

    from slosh.sb3 import SB3VecEnv

    cache = os.path.abspath(a.cache)
    # The learner's spaces (and this node's warm start) from one local tank.
    local = slosh.VecEnv(a.case, num_envs=1, backend=a.backend, cache_dir=cache)
    model = TD3(
        "MlpPolicy",
        SB3VecEnv(local),
        learning_starts=0,
        batch_size=a.batch_size,
        seed=a.seed,
        device="cpu",
    )
    model.set_logger(configure(None, []))

    if a.address:
        ray.init(address=a.address)
    else:
        ray.init(num_cpus=a.num_cpus, include_dashboard=False)
    print(f"ray: {ray.cluster_resources().get('CPU', 0):.0f} CPUs on {len(ray.nodes())} node(s)")
    runners = [
        Runner.options(num_cpus=1, scheduling_strategy="SPREAD").remote(
            a.case, a.envs, a.backend, cache, a.seed + 1000 * i, a.episode_actions
        )
        for i in range(a.runners)
    ]
    buffer = model.replay_buffer
    started, transitions, gradient_steps, blow_ups = time.time(), 0, 0, 0
    for r in range(a.rounds):
        weights = None if r < a.warmup_rounds else ray.put(actor_weights(model))
        results = ray.get([w.collect.remote(weights, a.round_steps, a.noise) for w in runners])
        returns, hosts = [], set()
        for batch, finished, b, host in results:
            returns += finished
            blow_ups += b
            hosts.add(host)
            for i in range(len(batch["reward"])):
                buffer.add(
                    batch["obs"][i : i + 1],
                    batch["next_obs"][i : i + 1],
                    batch["action"][i : i + 1],
                    batch["reward"][i : i + 1],
                    batch["terminated"][i : i + 1],
                    [{}],
                )
            transitions += len(batch["reward"])
        steps = int(a.updates * sum(len(b["reward"]) for b, *_ in results))
        if r + 1 >= a.warmup_rounds and steps > 0 and buffer.size() >= model.batch_size:
            model.train(gradient_steps=steps, batch_size=model.batch_size)
            gradient_steps += steps
        mean = f"{np.mean(returns):.3f}" if returns else "-"
        print(
            f"round {r + 1}/{a.rounds}: {transitions} transitions from {len(runners)} runners on "
            f"{sorted(hosts)}, {gradient_steps} gradient steps, episode return {mean}, "
            f"{blow_ups} blow-ups, {time.time() - started:.0f} s",
            flush=True,
        )

    weights = actor_weights(model)

    def trained(obs: np.ndarray, ctx: dict) -> float:
        return float(act(weights, obs[None])[0, 0])

    ev = slosh.evaluate(
        {"td3 (ray)": trained, "expert": "expert"},
        a.case,
        actions=a.eval_actions,
        periods=a.eval_periods,
        backend=a.backend,
        cache_dir=cache,
    )
    print(ev.table, end="")
    ray.shutdown()


if __name__ == "__main__":
    main()
