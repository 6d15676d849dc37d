"""What the single-scene and batch envs of every task share: config, seeding, rendering."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from splkeeper import config as config_lib

RENDER_MODES = ("rgb_array",)


def resolve_env_config(
    task: str,
    preset: str,
    config: Mapping[str, Any] | None,
    config_file: str | None,
    task_overrides: Mapping[str, Any],
) -> tuple[dict, dict]:
    """(resolved config with words, config for the core) of an env's arguments."""
    merged = config_lib.resolve(preset, config_file, config)
    overrides = {f"{task}.{key}": value for key, value in task_overrides.items() if value is not None}
    merged = config_lib.merge(merged, overrides)
    return merged, config_lib.to_core(merged, task)


def reseed_core(env, seed: int | None, seed_core) -> None:
    """After `super().reset(seed=seed)`: seeds the core with the user's seed, or the first time
    with one drawn from Gymnasium's np_random; later unseeded resets continue the core's streams."""
    if seed is None and env._seeded:
        return  # the usual reset: nothing to seed, and np_random is not even looked up
    value = core_seed(seed, env.np_random, env._seeded)
    if value is not None:
        seed_core(value)
        env._seeded = True


def render_single(env, caption) -> np.ndarray | None:
    """The top-down frame of a single env's scene with `caption(state)` as its text; None (and a
    warning, as Gymnasium's envs do) without a render mode."""
    import gymnasium as gym

    if env.render_mode is None:
        gym.logger.warn(f"{type(env).__name__}.render() called without a render_mode; pass render_mode='rgb_array'.")
        return None
    from splkeeper.render import render_frame

    state = env._core.scene_state()
    return render_frame(env._core.field(), state, text=caption(state))


def check_render_mode(render_mode: str | None) -> None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode = {render_mode!r} must be None or one of {RENDER_MODES}")


def core_seed(seed: int | None, np_random: np.random.Generator, seeded: bool) -> int | None:
    """The seed to give the core: the user's, or one drawn from Gymnasium's np_random the first time."""
    if seed is not None:
        check_seed(seed)
        return int(seed)
    if not seeded:
        return int(np_random.integers(0, 2**63 - 1))
    return None


_INT32_MIN, _INT32_MAX = -(2**31), 2**31 - 1
_NATIVE_INTS = (np.dtype(np.int32), np.dtype(np.int64))


def check_seed(seed: Any) -> None:
    """Refuses a seed that is not a non-negative integer, naming it."""
    if seed is None:
        return
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed!r} must be an integer in [0, 2**64)")


def check_count(name: str, value: Any, least: int) -> int:
    """An integer argument such as num_envs, refused with its name unless whole and >= least."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not least <= value < 2**31:
        raise ValueError(f"{name} = {value!r} must be an integer in [{least}, 2**31)")
    return int(value)


def check_batch_size(num_envs: Any, max_episode_steps: Any) -> tuple[int, int]:
    """A batch env's scene count and episode limit (None: no limit, passed to the core as 0)."""
    count = check_count("num_envs", num_envs, 1)
    return count, 0 if max_episode_steps is None else check_count("max_episode_steps", max_episode_steps, 0)


def as_action_index(action: Any) -> int:
    """A single Discrete action as a Python int small enough for the core (which range-checks)."""
    if type(action) is int:
        if 0 <= action < 2**62:
            return action
        raise ValueError(f"action = {action} is out of range for an action index")
    return int(as_int_actions(action, (), name="action"))


def as_int_actions(actions: Any, shape: tuple[int, ...], name: str = "actions") -> np.ndarray:
    """Actions as a C-contiguous int32 or int64 array of `shape` (the core range-checks the
    values against the action space); floats must be whole and finite."""
    if (
        type(actions) is np.ndarray
        and actions.dtype in _NATIVE_INTS
        and actions.shape == shape
        and actions.flags.c_contiguous
    ):
        return actions
    array = np.asarray(actions)
    if array.dtype.kind == "f":
        if not np.all(np.isfinite(array)):
            bad = array[~np.isfinite(array)].ravel()[0]
            raise ValueError(f"{name} has a non-finite value ({bad}); actions are integer indices")
        if not np.all(array == np.floor(array)):
            raise ValueError(f"{name} must be integer indices, got dtype {array.dtype} with fractional values")
    elif array.dtype.kind not in "iub":
        raise ValueError(f"{name} must be integer indices, got dtype {array.dtype}")
    if array.size and array.dtype.kind != "b":
        # Range-check before the cast to int32, which would wrap large values around.
        low, high = array.min(), array.max()
        if low < _INT32_MIN or high > _INT32_MAX:
            bad = low if low < _INT32_MIN else high
            raise ValueError(f"{name} = {bad!r} is out of range for an action index")
    if array.shape != shape:
        if array.size == int(np.prod(shape)) and len(shape) == 2 and shape[1] == 1:
            array = array.reshape(shape)
        else:
            raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    return np.asarray(array, dtype=np.int32, order="C")


VECTOR_METADATA = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": list(RENDER_MODES)}


class BatchBuffers:
    """Preallocated arrays a batch core writes into; step returns copies."""

    def __init__(self, num_envs: int, obs_size: int):
        self.obs = np.zeros((num_envs, obs_size), dtype=np.float32)
        self.rewards = np.zeros(num_envs, dtype=np.float64)
        self.terminated = np.zeros(num_envs, dtype=np.bool_)
        self.truncated = np.zeros(num_envs, dtype=np.bool_)
        self.outcomes = np.zeros(num_envs, dtype=np.int32)
        self.ended = np.zeros(num_envs, dtype=np.bool_)  # the episodes that ended with an outcome

    def step(self, core, actions: np.ndarray, num_actions: int):
        ended = core.step(
            actions, self.obs, self.rewards, self.terminated, self.truncated, self.outcomes, self.ended, num_actions
        )
        infos: dict[str, Any] = {}
        if ended:
            infos["outcome"] = self.outcomes.copy()
            infos["_outcome"] = self.ended.copy()
        return self.obs.copy(), self.rewards.copy(), self.terminated.copy(), self.truncated.copy(), infos


class NativeVectorEnv(VectorEnv):
    """What the tasks' batch envs share: reseeding, stepping the native batch into preallocated
    buffers, rendering every scene. Subclasses set `_core`, `_buffers`, `_action_shape` (the
    shape actions must have) and `_num_actions` (actions per entry, for the core's range check)."""

    _seeded = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        check_seed(seed)
        super().reset(seed=seed)
        reseed_core(self, seed, self._core.seed)
        self._core.reset(self._buffers.obs)
        return self._buffers.obs.copy(), {}

    def step(self, actions):
        actions = as_int_actions(actions, self._action_shape)
        return self._buffers.step(self._core, actions, self._num_actions)

    def render(self):
        if self.render_mode is None:
            return None
        from splkeeper.render import render_frame

        field = self._core.field()
        return tuple(render_frame(field, self._core.scene_state(i)) for i in range(self.num_envs))
