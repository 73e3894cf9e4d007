"""The GIL is released while the tanks step: a Python thread keeps running during a step."""

from __future__ import annotations

import threading
import time

import numpy as np

import slosh


def test_a_python_thread_runs_while_the_tanks_step(quick, cache_dir):
    env = slosh.VecEnv(case_toml=quick, num_envs=2, cache_dir=cache_dir, progress=False)
    env.reset(seed=0)
    zero = np.zeros((2, 1), dtype=np.float32)
    done = threading.Event()
    gaps = []

    def spin():
        last = time.perf_counter()
        widest = 0.0
        while not done.is_set():
            now = time.perf_counter()
            widest = max(widest, now - last)
            last = now
        gaps.append(widest)

    thread = threading.Thread(target=spin)
    thread.start()
    steps = []
    try:
        for _ in range(4):
            t0 = time.perf_counter()
            env.step(zero)
            steps.append(time.perf_counter() - t0)
    finally:
        done.set()
        thread.join()
    # Were the GIL held during a step, the thread would stall for that step's whole length;
    # released, it waits at most for the interpreter's switch interval (5 ms) and the OS.
    assert max(gaps) < 0.5 * min(steps), (gaps, steps)
