"""Settings of the SARSA(lambda) learner, with documented defaults.

The same settings drive the Python facade (:class:`splkeeper.SarsaLambda`) and the native
trainer. `TASK_DEFAULTS` holds the settings tuned for the paper's two tasks.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

FEATURES = ("tile", "rbf")
TRACES = ("replacing", "accumulating")
EXPLORATIONS = ("epsilon_greedy", "softmax")


@dataclass
class SarsaSettings:
    """SARSA(lambda) with linear function approximation over tile-coded or RBF features."""

    features: str = "tile"
    """feature coder: "tile" (tile coding, Sutton's tiles3 style) or "rbf" (Gaussian RBFs on a grid)"""
    num_tilings: int = 8
    """tile coding: offset tilings, i.e. active features per state"""
    tiles_per_dim: int | list[int] = 8
    """tile coding: tiles across each observation dimension's bounds (one int for all, or a list)"""
    memory_size: int = 0
    """tile coding: entries of the hashed feature table; 0 indexes every tile exactly"""
    rbf_centers: int | list[int] = 6
    """RBF: centres along each dimension (one int for all, or a list)"""
    rbf_width_factor: float = 1.0
    """RBF: standard deviation as a multiple of the centre spacing"""
    rbf_cutoff_sigmas: float = 3.0
    """RBF: centres farther than this many standard deviations are not evaluated"""
    rbf_normalize: bool = False
    """RBF: divide the features by their sum"""
    alpha: float = 0.1
    """step size per unit of active features (each update uses alpha / sum of squared features)"""
    gamma: float = 0.99
    """discount factor per decision"""
    lambda_: float = 0.9
    """eligibility trace decay (key "lambda" in dicts)"""
    trace: str = "replacing"
    """eligibility traces: "replacing" or "accumulating\""""
    clear_other_actions: bool = False
    """replacing traces: clear the other actions' traces of the visited features"""
    exploration: str = "epsilon_greedy"
    """"epsilon_greedy" or "softmax" (Boltzmann)"""
    epsilon_start: float = 0.2
    """epsilon of the first episode"""
    epsilon_decay: float = 0.995
    """factor applied to epsilon after every episode"""
    epsilon_min: float = 0.0
    """floor of the decayed epsilon"""
    temperature_start: float = 1.0
    """softmax temperature of the first episode (units of reward)"""
    temperature_decay: float = 0.995
    """factor applied to the temperature after every episode"""
    temperature_min: float = 0.01
    """floor of the decayed temperature"""
    initial_weight: float = 0.0
    """starting value of every weight (> 0 is optimistic)"""
    trace_threshold: float = 1e-4
    """traces that decay below this are dropped"""
    max_traces: int = 0
    """most live traces; 0 chooses from gamma, lambda and trace_threshold"""
    transform: list[list[float]] | None = None
    """rows of a matrix M: features are computed on M @ obs instead of obs (None: identity)"""
    transform_low: list[float] | None = None
    """with transform: lower bounds of M @ obs, one per row"""
    transform_high: list[float] | None = None
    """with transform: upper bounds of M @ obs, one per row"""

    def to_dict(self) -> dict[str, Any]:
        """The settings as the core's dict (key "lambda" for lambda_)."""
        out = dataclasses.asdict(self)
        out["lambda"] = out.pop("lambda_")
        return out

    @classmethod
    def from_dict(cls, values: Mapping[str, Any] | None = None, **overrides: Any) -> "SarsaSettings":
        """Settings from a dict and keyword overrides; an unknown key raises ValueError."""
        merged = dict(values or {})
        merged.update(overrides)
        if "lambda" in merged:
            merged["lambda_"] = merged.pop("lambda")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(merged) - known)
        if unknown:
            names = sorted(k if k != "lambda_" else "lambda" for k in known)
            raise ValueError(f"unknown SARSA(lambda) setting {unknown[0]!r} (known settings: {', '.join(names)})")
        settings = cls(**merged)
        settings.check()
        return settings

    def check(self) -> None:
        """Refuses words the core does not know; numeric ranges are checked by the core."""
        for name, allowed in (("features", FEATURES), ("trace", TRACES), ("exploration", EXPLORATIONS)):
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f"{name} = {value!r} must be one of {allowed}")


# Settings tuned for the paper's tasks (1000 episodes x 10 seeds, paper preset; see the README's
# learning figures). Keys not given take SarsaSettings' defaults.
#
# Catch: the observation (x0, x-1, |y0|, |y-1|) is tiled after the change of coordinates
# (x0, x0 - x-1, |y0|, |y0| - |y-1|): the ball's motion in one frame (at most about 60 mm) lies on
# a diagonal of the raw observation, which axis-aligned tiles over 2750 mm resolve poorly. Blocking
# ends the episode and standing while it is safe earns +1 per frame, so a short horizon
# (gamma = lambda = 0.5) keeps the value of standing from swamping the one-step value of a block.
# Position: the keeper moves about 12 mm per decision at the paper's speeds, so coarse tiles
# (2 per dimension, 8 offset tilings) and a large step size generalise best.
CATCH_TRANSFORM = [[1.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, -1.0]]
TASK_DEFAULTS: dict[str, dict[str, Any]] = {
    "catch": {
        "num_tilings": 48,
        "tiles_per_dim": [4, 6, 4, 6],
        "alpha": 0.15,
        "gamma": 0.5,
        "lambda_": 0.5,
        "transform": CATCH_TRANSFORM,
        "transform_low": [0.0, -60.0, 0.0, -60.0],
        "transform_high": [2750.0, 60.0, 1500.0, 60.0],
    },
    "position": {"num_tilings": 8, "tiles_per_dim": 2, "alpha": 0.6, "gamma": 0.99, "lambda_": 0.9},
}


def task_settings(task: str, overrides: Mapping[str, Any] | None = None) -> SarsaSettings:
    """The tuned settings of a task with overrides applied."""
    if task not in TASK_DEFAULTS:
        raise ValueError(f"task = {task!r} must be one of {sorted(TASK_DEFAULTS)}")
    return SarsaSettings.from_dict(TASK_DEFAULTS[task], **dict(overrides or {}))


__all__ = ["SarsaSettings", "TASK_DEFAULTS", "task_settings"]
