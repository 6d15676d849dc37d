"""Learning curves in the style of the paper's Fig. 5 (catching) and Fig. 6 (positioning).

Each curve is the mean reward per episode of several independent runs (seeds) of one
setting; the plot shows the mean across seeds and its 95 % confidence band,

    mean +- t_{(1 + level)/2, n - 1} * std / sqrt(n)       (std with n - 1 in the denominator),

the usual Student-t interval for the mean of n runs, with the t quantile from scipy.special.

matplotlib is imported inside the functions, and only its object-oriented API with the Agg
canvas is used (no pyplot, no global backend switch), so importing splkeeper stays fast and
plotting works headless and from threads.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Mapping

import numpy as np

from splkeeper._files import atomic_path

__all__ = ["confidence_band", "moving_average", "plot_learning_curves", "student_t_quantile"]


def student_t_quantile(p: float, df: float) -> float:
    """The p-quantile of Student's t distribution with ``df`` > 0 degrees of freedom, e.g.
    ``student_t_quantile(0.975, 2) = 4.3027``."""
    if not (0.0 < p < 1.0):
        raise ValueError(f"p must lie in (0, 1), got {p!r}")
    if not (df > 0.0 and math.isfinite(df)):
        raise ValueError(f"df must be positive and finite, got {df!r}")
    # scipy.special's inverse of the t CDF (what scipy.stats.t.ppf calls), imported here: it
    # loads in about a third of scipy.stats' time, which `train` and `evaluate` would pay.
    from scipy.special import stdtrit

    return float(stdtrit(df, p))


# ---------------------------------------------------------------------------------------
# Statistics of runs
# ---------------------------------------------------------------------------------------


def _check_runs(values: object, name: str) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array, got {type(values).__name__}") from None
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{name} contains NaN ({int(np.isnan(arr).sum())} of {arr.size} "
                         "values)")
    if np.isinf(arr).any():
        raise ValueError(f"{name} contains infinite values")
    return arr


def confidence_band(values: np.ndarray, level: float = 0.95
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean across runs and the Student-t confidence interval of that mean.

    Args:
        values: runs along axis 0, e.g. (seeds, episodes) or (seeds,).
        level: confidence level in (0, 1).

    Returns:
        (mean, low, high), each of shape ``values.shape[1:]`` (a 0-d array for 1-D input):
        ``mean +- t_{(1+level)/2, n-1} * std / sqrt(n)`` with the n - 1 standard
        deviation. With a single run (n = 1) there is no interval: low = high = mean.

    Raises:
        ValueError: empty ``values``, 0-d ``values``, NaN or infinite entries, ``level``
            outside (0, 1).
    """
    arr = _check_runs(values, "values")
    if arr.ndim == 0:
        raise ValueError("values must have at least one axis (runs along axis 0), got a scalar")
    try:
        level_value = float(level)
    except (TypeError, ValueError):
        raise ValueError(f"level must be a number in (0, 1), got {level!r}") from None
    if not (0.0 < level_value < 1.0):
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    n = arr.shape[0]
    mean = arr.mean(axis=0)
    if n == 1:
        return mean, mean.copy(), mean.copy()
    t = student_t_quantile(0.5 * (1.0 + level_value), n - 1)
    half = t * arr.std(axis=0, ddof=1) / math.sqrt(n)
    return mean, mean - half, mean + half


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis, same length as the input.

    Entry e averages entries max(0, e - window + 1) .. e, so the first ``window - 1``
    entries average fewer values (no padding that would bias the start of a curve).
    """
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
        raise ValueError(f"window must be an int >= 1, got {window!r}")
    arr = np.asarray(values, dtype=float)
    if window == 1 or arr.shape[-1] == 0:
        return arr.copy()
    cumsum = np.cumsum(arr, axis=-1)
    out = cumsum.copy()
    out[..., window:] = cumsum[..., window:] - cumsum[..., :-window]
    counts = np.minimum(np.arange(1, arr.shape[-1] + 1), window)
    return out / counts


# ---------------------------------------------------------------------------------------
# Plot
# ---------------------------------------------------------------------------------------


def plot_learning_curves(curves: Mapping[str, np.ndarray], path: str | os.PathLike[str], *,
                         title: str, ylabel: str = "mean reward per episode",
                         xlabel: str = "episode",
                         baselines: Mapping[str, float] | None = None,
                         smooth: int = 1) -> Path:
    """Plot learning curves (mean across seeds with a 95 % band) and save them as PNG.

    Args:
        curves: label -> array (seeds, episodes) of the mean reward per episode of each
            run. Curves may differ in seeds and episodes; episodes are numbered from 1.
        path: destination PNG (suffix ``.png``), written atomically (temporary file in the
            same directory, then ``os.replace``); missing parent directories are created.
        title, ylabel, xlabel: axis texts.
        baselines: label -> value of fixed policies (e.g. the always-stand keeper), drawn as
            horizontal dashed lines; None or {} for none.
        smooth: trailing moving-average window in episodes applied to each run before the
            mean and band are taken (1 = no smoothing).

    The legend gives each curve's number of seeds; a curve with one seed has no band.

    Returns:
        The path written.

    Raises:
        ValueError: empty ``curves``, a curve that is not 2-D or is empty or holds NaN or
            infinite values, a non-finite baseline, ``smooth`` < 1, a ``path`` not ending
            in .png.
    """
    if not isinstance(curves, Mapping) or len(curves) == 0:
        raise ValueError("curves must be a non-empty dict of label -> (seeds, episodes) array")
    if isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or smooth < 1:
        raise ValueError(f"smooth must be an int >= 1, got {smooth!r}")
    runs: dict[str, np.ndarray] = {}
    for label, values in curves.items():
        name = f"curves[{label!r}]"
        arr = _check_runs(values, name)
        if arr.ndim != 2:
            raise ValueError(f"{name} must be 2-D (seeds, episodes), got shape {arr.shape}")
        runs[str(label)] = arr
    lines: dict[str, float] = {}
    for label, value in (baselines or {}).items():
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"baselines[{label!r}] must be a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ValueError(f"baselines[{label!r}] must be finite, got {value!r}")
        lines[str(label)] = number
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise ValueError(f"path must end in .png, got {str(path)!r}")

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    colours = [f"C{i}" for i in range(10)]
    for i, (label, arr) in enumerate(runs.items()):
        colour = colours[i % len(colours)]
        mean, low, high = confidence_band(moving_average(arr, int(smooth)))
        episodes = np.arange(1, arr.shape[1] + 1)
        n = arr.shape[0]
        ax.plot(episodes, mean, color=colour, linewidth=1.4,
                label=f"{label} (n = {n} seed{'s' if n != 1 else ''})")
        if n > 1:
            ax.fill_between(episodes, low, high, color=colour, alpha=0.22, linewidth=0)
    for j, (label, value) in enumerate(lines.items()):
        # Baselines take colours after the curves', so no line shares a curve's colour.
        colour = colours[(len(runs) + j) % len(colours)]
        ax.axhline(value, color=colour, linestyle="--", linewidth=1.2,
                   label=f"{label} ({value:.3g})")
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    longest = max(arr.shape[1] for arr in runs.values())
    ax.set_xlim(1, max(longest, 2))
    ax.grid(True, alpha=0.35, linewidth=0.6)
    notes = []
    if any(arr.shape[0] > 1 for arr in runs.values()):
        notes.append("band: 95 % CI of the mean")
    if smooth > 1:
        notes.append(f"moving average, {int(smooth)} episodes")
    # The notes go in the legend title, where they cannot cover a curve.
    legend = ax.legend(loc="best", fontsize="small", framealpha=0.85,
                       title="; ".join(notes) or None, title_fontsize="x-small")
    legend.get_title().set_color("0.35")

    with atomic_path(out, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    return out
