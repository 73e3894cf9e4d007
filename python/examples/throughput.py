"""The binding's overhead: env-steps/s of `slosh.VecEnv` against the Rust env on the same tanks,
in one run. Both step the same tanks from the same warm start with actions 0 after one untimed
step (as `slosh bench --env` times the Rust env); the two are alternated `--repeats` times and
the medians compared.

    python python/examples/throughput.py --envs 2 --steps 10
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

import slosh


def python_rate(args: argparse.Namespace) -> float:
    env = slosh.VecEnv(
        args.case, num_envs=args.envs, backend=args.backend, cache_dir=args.cache, progress=False
    )
    env.reset(seed=0)
    zero = np.zeros((args.envs, 1), dtype=np.float32)
    env.step(zero)
    start = time.perf_counter()
    for _ in range(args.steps):
        env.step(zero)
    return args.envs * args.steps / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=None, help="case file or shipped case (default: built-in)")
    p.add_argument("--envs", type=int, default=2, help="tanks")
    p.add_argument("--steps", type=int, default=10, help="timed vector steps per measurement")
    p.add_argument("--repeats", type=int, default=3, help="alternated measurements of each")
    p.add_argument("--backend", default="cpu", choices=["cpu", "gpu"])
    p.add_argument("--cache", default="cache", help="warm-start cache folder")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    a = p.parse_args()
    rust, python = [], []
    for _ in range(a.repeats):
        r = slosh.bench_env(
            a.case, a.envs, a.steps, backend=a.backend, cache_dir=a.cache
        )
        rust.append(r["env_steps_per_s"])
        python.append(python_rate(a))
    out = {
        "case": r["case"],
        "backend": r["backend"],
        "adapter": r.get("adapter"),
        "tanks": a.envs,
        "steps": a.steps,
        "repeats": a.repeats,
        "rust_env_steps_per_s": rust,
        "python_env_steps_per_s": python,
        "rust_median": statistics.median(rust),
        "python_median": statistics.median(python),
    }
    out["python_over_rust"] = out["python_median"] / out["rust_median"]
    if a.json:
        print(json.dumps(out))
        return
    print(
        f"{out['case']} on {out['backend']}, {a.envs} tanks, {a.steps} steps x {a.repeats}: "
        f"Rust env {out['rust_median']:.3f} env-steps/s, Python env "
        f"{out['python_median']:.3f} env-steps/s (medians), Python/Rust = "
        f"{out['python_over_rust']:.3f}"
    )


if __name__ == "__main__":
    main()
