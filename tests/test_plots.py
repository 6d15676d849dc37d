"""Tests of the learning-curve plots (splkeeper.plots), as the paper's Fig. 5 and Fig. 6."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from splkeeper import plots  # noqa: E402


def learning_runs(seeds: int, episodes: int = 200, seed: int = 0) -> np.ndarray:
    """Runs whose reward rises from -1 towards 1 (two rewards per step, as in Fig. 5)."""
    rng = np.random.default_rng(seed)
    trend = 1.0 - 2.0 * np.exp(-np.arange(episodes) / 40.0)
    return np.clip(trend + rng.normal(0.0, 0.2, (seeds, episodes)), -1.0, 1.0)


def test_writes_a_png_pillow_can_open(tmp_path):
    target = tmp_path / "fig5.png"
    out = plots.plot_learning_curves(
        {"SARSA(lambda)": learning_runs(5), "SARSA": learning_runs(5, seed=1)},
        target, title="Catching goalie", baselines={"always stand": 0.0}, smooth=10)
    assert Path(out) == target
    assert target.stat().st_size > 10_000
    with Image.open(target) as img:
        assert img.format == "PNG"
        assert img.width > 600 and img.height > 400
        pixels = np.asarray(img.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50  # not a blank canvas
    assert [p.name for p in tmp_path.iterdir()] == ["fig5.png"]  # no temp file left


def test_single_seed_curve_plots_without_band(tmp_path):
    out = plots.plot_learning_curves({"one run": learning_runs(1)}, tmp_path / "one.png",
                                     title="Positioning")
    with Image.open(out) as img:
        assert img.format == "PNG"


def test_replaces_existing_file_and_creates_directories(tmp_path):
    target = tmp_path / "reports" / "fig6.png"
    plots.plot_learning_curves({"a": learning_runs(2)}, target, title="first")
    first = target.read_bytes()
    plots.plot_learning_curves({"a": learning_runs(3)}, target, title="second")
    assert target.read_bytes() != first


def test_band_matches_a_hand_computed_example():
    # 3 seeds, 2 episodes: means (2, 4), sample std (1, 2), t_{0.975, 2} = 4.302653.
    values = np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]])
    mean, low, high = plots.confidence_band(values)
    half = 4.302653 * np.array([1.0, 2.0]) / math.sqrt(3.0)  # = (2.48414, 4.96828)
    np.testing.assert_allclose(mean, [2.0, 4.0])
    np.testing.assert_allclose(low, mean - half, rtol=1e-6)
    np.testing.assert_allclose(high, mean + half, rtol=1e-6)


def test_band_at_another_level_and_for_one_axis():
    # t_{0.95, 4} = 2.131847; values 0..4: mean 2, std sqrt(2.5).
    mean, low, high = plots.confidence_band(np.arange(5.0), level=0.90)
    assert mean == pytest.approx(2.0)
    assert high - mean == pytest.approx(2.131847 * math.sqrt(2.5) / math.sqrt(5.0), rel=1e-6)
    assert mean - low == pytest.approx(high - mean)


def test_one_seed_has_no_band():
    values = np.array([[0.5, -1.0, 1.0]])
    mean, low, high = plots.confidence_band(values)
    np.testing.assert_array_equal(mean, values[0])
    np.testing.assert_array_equal(low, values[0])
    np.testing.assert_array_equal(high, values[0])


@pytest.mark.parametrize(
    "p, df, expected",  # Student t table
    [(0.975, 1, 12.706205), (0.975, 2, 4.302653), (0.975, 4, 2.776445), (0.975, 9, 2.262157),
     (0.975, 24, 2.063899), (0.975, 120, 1.979930), (0.995, 3, 5.840909), (0.9, 10, 1.372184),
     (0.025, 5, -2.570582), (0.5, 7, 0.0)],
)
def test_student_t_quantile_matches_tables(p, df, expected):
    assert plots.student_t_quantile(p, df) == pytest.approx(expected, abs=2e-6)


def test_band_narrows_with_more_seeds():
    few = plots.confidence_band(learning_runs(3))
    many = plots.confidence_band(learning_runs(30))
    assert np.mean(few[2] - few[1]) > 2.0 * np.mean(many[2] - many[1])


def test_moving_average_is_trailing_and_keeps_length():
    values = np.array([[0.0, 3.0, 6.0, 9.0, 12.0]])
    np.testing.assert_allclose(plots.moving_average(values, 3), [[0.0, 1.5, 3.0, 6.0, 9.0]])
    np.testing.assert_array_equal(plots.moving_average(values, 1), values)


@pytest.mark.parametrize(
    "curves, kwargs, name",
    [
        ({}, {}, "curves"),
        ({"flat": np.zeros(10)}, {}, "curves"),
        ({"cube": np.zeros((2, 3, 4))}, {}, "curves"),
        ({"empty": np.zeros((0, 10))}, {}, "curves"),
        ({"gap": np.array([[0.0, np.nan, 1.0]])}, {}, "curves"),
        ({"ok": np.zeros((2, 10))}, {"smooth": 0}, "smooth"),
        ({"ok": np.zeros((2, 10))}, {"smooth": -3}, "smooth"),
        ({"ok": np.zeros((2, 10))}, {"baselines": {"stand": float("nan")}}, "baselines"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(tmp_path, curves, kwargs, name):
    with pytest.raises(ValueError, match=name):
        plots.plot_learning_curves(curves, tmp_path / "x.png", title="t", **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_path_must_be_png(tmp_path):
    with pytest.raises(ValueError, match="path"):
        plots.plot_learning_curves({"a": learning_runs(2)}, tmp_path / "x.pdf", title="t")


@pytest.mark.parametrize(
    "values, kwargs, name",
    [(np.zeros((0, 3)), {}, "values"), (np.array([1.0, np.nan]), {}, "values"),
     (np.ones((3, 2)), {"level": 1.0}, "level"), (np.ones((3, 2)), {"level": 0.0}, "level")],
)
def test_confidence_band_rejects_bad_input(values, kwargs, name):
    with pytest.raises(ValueError, match=name):
        plots.confidence_band(values, **kwargs)


def test_importing_plots_does_not_import_matplotlib_or_scipy():
    code = (
        "import sys\n"
        "import splkeeper.plots\n"
        "assert 'matplotlib' not in sys.modules and 'scipy' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
