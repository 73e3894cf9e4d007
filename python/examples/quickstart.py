"""The README's ten lines: four tiny tanks driven by the expert cosine for one episode."""

import numpy as np
import slosh

env = slosh.VecEnv("test_tiny", num_envs=4, seed=0)  # warm start computed once into ./cache
obs, info = env.reset()
total = np.zeros(env.num_envs)
for _ in range(200):  # one episode: 200 actions of 0.05 s
    obs, reward, terminated, truncated, info = env.step(env.expert_actions())
    total += reward
print(f"episode returns {np.round(total, 3)}, left gauge now {info['eta_l'][0]:.4f} m")
