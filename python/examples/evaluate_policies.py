"""The expert and a random policy evaluated through the Python API, by `slosh eval`'s code:
one uncontrolled run and one run per policy from the same warm start, compared by η_mean of
the left gauge over the last excitation periods. Prints the table `slosh train` ends with.

    python python/examples/evaluate_policies.py --case test_tiny
"""

from __future__ import annotations

import argparse

import numpy as np

import slosh


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=None, help="case file or shipped case (default: built-in)")
    p.add_argument("--actions", type=int, default=400, help="actions per run (400 = 20 s)")
    p.add_argument("--periods", type=int, default=10, help="periods averaged in η_mean")
    p.add_argument("--backend", default="cpu", choices=["cpu", "gpu"])
    p.add_argument("--cache", default="cache", help="warm-start cache folder")
    p.add_argument("--seed", type=int, default=0, help="seed of the random policy")
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)

    def random_policy(obs: np.ndarray, ctx: dict) -> float:
        return float(rng.uniform(-1.0, 1.0))

    ev = slosh.evaluate(
        {"expert": "expert", "random": random_policy},
        a.case,
        actions=a.actions,
        periods=a.periods,
        backend=a.backend,
        cache_dir=a.cache,
    )
    print(ev.table, end="")


if __name__ == "__main__":
    main()
