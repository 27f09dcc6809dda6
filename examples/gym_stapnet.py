"""STAPNet in the Gymnasium environment: argmax of phi over the legal moves, one episode.

Run from the repository root: ``python examples/gym_stapnet.py`` (needs ``pip install
'imipath[gym]'``). The environment's observation is the network's input, so the shipped model
reads it as it is.
"""

import gymnasium as gym
import numpy as np

import imipath.envs  # noqa: F401  (registers imipath/GridNav-v0)
from imipath.prior import resolve

prior = resolve("default")  # the shipped STAPNet: fov 11, gamma 0.9, polar cues
env = gym.make("imipath/GridNav-v0", size=32)  # maps of the MP-dataset families
for seed in range(10):
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        phi = prior.probs(obs[None])[0]  # (8,) move probabilities
        action = int(np.argmax(np.where(info["action_mask"] == 1, phi, -np.inf)))
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        done = terminated or truncated
    end = "goal reached" if terminated else "truncated"
    print(f"seed {seed}: {end} in {info['steps']} steps, return {total:.3f}")
