"""The engine learns a classic control task: MountainCar-v0 through the Python facade.

The classic setup of Sutton & Barto (2018, sec. 10.1 and 12.7, Figure 12.10): tile coding over
the space's bounds (position, velocity) with 8 offset tilings of 8 x 8 tiles, alpha = 0.5 per unit
of active features (settings alpha=0.5, i.e. 0.5/8 per weight), lambda = 0.9, replacing traces,
gamma = 1, epsilon = 0 and initial weights 0 (optimistic with respect to the -1 per step rewards,
which is all the exploration needed). The env is Gymnasium's registered `MountainCar-v0`, with
its 200-step time limit (the cut episodes bootstrap through `truncate`).

Documented level: over the last 20 of 200 episodes the car reaches the goal in under 200 steps
on average. Measured on seeds 0-39 (agent and env seeded alike): the mean over the last 20
episodes lies in 98-137 steps (seeds 0, 1, 2: 114.9, 103.5, 101.3) and every one of those last
episodes reached the goal (longest 192 steps). Each seed takes about 0.3-0.7 s.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from splkeeper.agents import SarsaLambda

EPISODES = 200
LAST = 20
CLASSIC = dict(num_tilings=8, tiles_per_dim=8, alpha=0.5, lambda_=0.9, gamma=1.0, epsilon_start=0.0, initial_weight=0.0)


def learn_mountain_car(seed: int, episodes: int = EPISODES) -> tuple[np.ndarray, np.ndarray]:
    """(steps, reached goal) per episode of one learning run."""
    env = gym.make("MountainCar-v0")
    agent = SarsaLambda(env.observation_space, env.action_space, seed=seed, **CLASSIC)
    steps, reached = [], []
    obs, _ = env.reset(seed=seed)
    for episode in range(episodes):
        if episode:
            obs, _ = env.reset()
        action = agent.start(obs)
        n = 0
        while True:
            obs, reward, terminated, truncated, _ = env.step(action)
            n += 1
            if terminated:
                agent.end(reward)
                break
            if truncated:
                agent.truncate(reward, obs)
                break
            action = agent.step(reward, obs)
        steps.append(n)
        reached.append(terminated)
    env.close()
    assert agent.episodes == episodes
    return np.array(steps), np.array(reached)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mountain_car_reaches_the_goal_in_under_200_steps(seed):
    steps, reached = learn_mountain_car(seed)
    # Early on the optimistic agent explores and the time limit cuts most episodes.
    assert not reached[:3].all()
    last = steps[-LAST:]
    assert last.mean() < 200, f"mean of the last {LAST} episodes: {last.mean():.1f} steps"
    # Measured 101-115 on these seeds; well within the classic figure's level.
    assert last.mean() < 150, f"mean of the last {LAST} episodes: {last.mean():.1f} steps"
    assert reached[-LAST:].sum() >= LAST - 1
    # Learning, not luck: the last episodes are much shorter than the first ones.
    assert last.mean() < steps[:LAST].mean() - 30


def test_mountain_car_learning_is_reproducible():
    a, _ = learn_mountain_car(seed=5, episodes=30)
    b, _ = learn_mountain_car(seed=5, episodes=30)
    np.testing.assert_array_equal(a, b)
