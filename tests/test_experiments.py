"""Experiments: the evaluation metrics on hand-made scenarios and on the real simulator, run
folder files (episodes.csv round trip, atomic writes), and the comparison table's helpers."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

import splkeeper
from splkeeper.experiments import metrics, runs
from splkeeper.experiments.compare import format_metric, gap_closed, ordered, policies_table

NAN = float("nan")


def catch_columns(shots: list[dict], seeds: int = 1) -> dict[str, np.ndarray]:
    """(seeds, episodes) columns of the native catch metrics from a list of episodes; every
    seed plays the same list unless given a list of lists."""
    defaults = {"decision_accuracy": 1.0, "episode_length": 10, "goal": 0, "shot_on_target": 1, "blocked": 0,
                "block_needed": 0, "unnecessary_block": 0, "late_block": 0, "block_out_of_reach": 0, "saved": 0,
                "outcome": 0, "block_time_s": NAN}
    rows = [[{**defaults, **shot} for shot in shots]] * seeds
    names = list(defaults)
    columns = {name: np.array([[shot[name] for shot in row] for row in rows], dtype=np.float64) for name in names}
    # The paper's reward: +1 per agreeing decision, -1 otherwise.
    agreed = columns["decision_accuracy"] * columns["episode_length"]
    columns["episode_return"] = 2 * agreed - columns["episode_length"]
    columns["mean_reward"] = columns["episode_return"] / columns["episode_length"]
    return columns


SAVED = {"shot_on_target": 1, "blocked": 1, "block_needed": 1, "saved": 1}
GOAL = {"shot_on_target": 1, "goal": 1, "decision_accuracy": 0.5, "episode_length": 20}
WIDE_BLOCKED = {"shot_on_target": 0, "blocked": 1, "unnecessary_block": 1, "decision_accuracy": 0.0, "episode_length": 5}
LATE = {"shot_on_target": 1, "blocked": 1, "block_needed": 1, "goal": 1, "late_block": 1, "decision_accuracy": 0.8,
        "episode_length": 5}
# Blocked and conceded, but the kick crossed beyond the spread legs' reach: not a late block.
OUT_OF_REACH = {"shot_on_target": 1, "blocked": 1, "block_needed": 1, "goal": 1, "block_out_of_reach": 1,
                "episode_length": 5}


def test_catch_metrics_of_hand_made_shots():
    m = metrics.summarize("catch", catch_columns([SAVED, GOAL, WIDE_BLOCKED, LATE]))
    # Shots on target: the save, the goal and the late block; two of them went in.
    assert m["shots"] == 4 and m["shots_on_target"] == 3
    assert m["save_rate"] == pytest.approx(1 / 3)
    assert m["goals_conceded"] == 2 and m["goal_rate"] == pytest.approx(0.5)
    assert m["unnecessary_blocks"] == 1 and m["unnecessary_block_rate"] == pytest.approx(0.25)
    assert m["late_blocks"] == 1
    assert m["block_rate"] == pytest.approx(0.75)
    # Pooled over decisions (10 + 10 + 0 + 4 of 40), not the mean of the episodes' accuracies.
    assert m["decision_accuracy"] == pytest.approx(24 / 40)
    assert m["decision_accuracy"] != pytest.approx(np.mean([1.0, 0.5, 0.0, 0.8]))
    assert m["reward_per_step"] == pytest.approx((2 * 24 - 40) / 40)
    assert m["mean_reward"] == pytest.approx(np.mean([1.0, 0.0, -1.0, 0.6]))
    assert set(metrics.CATCH_METRICS) <= set(m)


def test_a_blocked_shot_on_target_is_a_save_and_a_goal_lowers_the_save_rate():
    assert metrics.summarize("catch", catch_columns([SAVED]))["save_rate"] == 1.0
    before = metrics.summarize("catch", catch_columns([SAVED, SAVED, SAVED]))["save_rate"]
    after = metrics.summarize("catch", catch_columns([SAVED, SAVED, GOAL]))["save_rate"]
    assert before == 1.0 and after == pytest.approx(2 / 3)
    # A wide shot is not on target: blocking it counts against the keeper as unnecessary, not as a save.
    wide = metrics.summarize("catch", catch_columns([SAVED, WIDE_BLOCKED]))
    assert wide["save_rate"] == 1.0 and wide["shots_on_target"] == 1 and wide["unnecessary_blocks"] == 1
    # Blocked and conceded within the block's reach is a late block and a goal.
    late = metrics.summarize("catch", catch_columns([LATE]))
    assert (late["late_blocks"], late["goals_conceded"], late["save_rate"]) == (1, 1, 0.0)
    # Beyond the reach it is a goal the block could not stop, not a late block.
    far = metrics.summarize("catch", catch_columns([OUT_OF_REACH]))
    assert (far["late_blocks"], far["out_of_reach_blocks"], far["goals_conceded"]) == (0, 1, 1)


def test_catch_metrics_ignore_unfinished_episodes_and_give_a_ci_over_seeds():
    columns = catch_columns([SAVED, GOAL, LATE], seeds=2)
    # Seed 1 finished only its first episode (as episodes.csv leaves NaN behind).
    for values in columns.values():
        values[1, 1:] = NAN
    m = metrics.summarize("catch", columns)
    assert m["shots"] == 4 and m["shots_on_target"] == 4
    assert m["save_rate"] == pytest.approx(2 / 4)
    assert math.isfinite(m["save_rate_ci95"]) and m["save_rate_ci95"] > 0


def position_columns(episodes: list[dict]) -> dict[str, np.ndarray]:
    defaults = {"episode_length": 200, "episode_return": 100.0, "mean_reward": 0.5, "goal": 0, "outcome": 0,
                "final_angle_error_deg": 5.0, "final_distance_error_mm": 50.0, "mean_angle_error_deg": 10.0,
                "mean_distance_error_mm": 80.0, "time_to_position_s": NAN, "ball_touched": 0, "ball_cleared": 0}
    rows = [{**defaults, **e} for e in episodes]
    return {name: np.array([[row[name] for row in rows]], dtype=np.float64) for name in defaults}


def test_position_metrics_of_hand_made_episodes():
    columns = position_columns([
        {"time_to_position_s": 2.0, "final_angle_error_deg": 1.0},
        {"time_to_position_s": NAN, "final_angle_error_deg": 30.0, "goal": 1},  # never reached the position
        {"time_to_position_s": 4.0, "ball_touched": 1, "ball_cleared": 1},
        {"time_to_position_s": 10.0, "ball_touched": 1},  # touched, not cleared
    ])
    m = metrics.summarize("position", columns)
    # The median over the episodes that reached the position; NaN (never) is left out, not counted as 0.
    assert m["time_to_position_s"] == pytest.approx(4.0)
    assert m["reached_position_rate"] == pytest.approx(0.75)
    assert m["balls_cleared"] == 1 and m["clear_rate"] == pytest.approx(0.25)
    assert m["goals_conceded"] == 1
    assert m["angle_error_deg"] == pytest.approx(np.mean([1.0, 30.0, 5.0, 5.0]))
    assert m["distance_error_mm"] == pytest.approx(50.0)
    assert set(metrics.POSITION_METRICS) <= set(m)
    never = metrics.summarize("position", position_columns([{}, {}]))
    assert math.isnan(never["time_to_position_s"]) and never["reached_position_rate"] == 0.0


def test_unknown_task_is_refused():
    with pytest.raises(ValueError, match="task = 'kick'"):
        metrics.summarize("kick", {})


# The real simulator ------------------------------------------------------------------------------


def play_catch(env, seed: int, block_at: int | None) -> dict:
    """Plays one episode: stand, or block at decision `block_at`; returns the final info."""
    env.reset(seed=seed)
    for step in range(400):
        _, _, terminated, truncated, info = env.step(1 if step == block_at else 0)
        if terminated or truncated:
            return info
    raise AssertionError("the episode did not end")


@pytest.fixture(scope="module")
def noiseless_catch():
    return splkeeper.CatchEnv(config={"perception": {"percept_noise_scale": 0.0}})


def find_seed(env, condition) -> int:
    for seed in range(500):
        if condition(play_catch(env, seed, block_at=None)):
            return seed
    raise AssertionError("no such scenario in 500 seeds")


def test_a_shot_straight_at_a_blocking_keeper_is_a_save(noiseless_catch):
    seed = find_seed(noiseless_catch, lambda i: i["shot_on_target"] and abs(i["shot_crossing_y_mm"]) < 50)
    info = play_catch(noiseless_catch, seed, block_at=0)
    assert info["shot_on_target"] and info["blocked"]
    assert info["outcome"] == "saved"


def test_a_shot_beside_the_standing_keeper_needs_the_block(noiseless_catch):
    # Beyond the standing footprint (about 80 mm a side), within the spread legs' (about 200 mm).
    seed = find_seed(
        noiseless_catch, lambda i: i["shot_on_target"] and 120 < abs(i["shot_crossing_y_mm"]) < 160 and i["outcome"] == "goal"
    )
    standing = play_catch(noiseless_catch, seed, block_at=None)
    blocking = play_catch(noiseless_catch, seed, block_at=0)
    assert standing["outcome"] == "goal" and not standing["blocked"]
    assert blocking["outcome"] == "saved" and blocking["block_needed"]


def test_native_metrics_of_always_block_count_its_saves_and_needless_blocks():
    from splkeeper.agents import run_native

    run = run_native("catch", "always_block", episodes=200, seeds=2, learn=False)
    columns = metrics.columns_of(run)
    m = metrics.summarize("catch", columns)
    assert m["block_rate"] == 1.0
    # Every block that standing would not have needed is unnecessary...
    np.testing.assert_array_equal(columns["unnecessary_block"], 1.0 - columns["block_needed"])
    assert m["unnecessary_blocks"] == np.sum(1.0 - columns["block_needed"]) > 0
    # ...and every goal it concedes came after its block: late when the kick crossed within the
    # block's reach, out of reach otherwise (most of them: the kicks aim up to 1500 mm wide).
    assert m["late_blocks"] + m["out_of_reach_blocks"] == m["goals_conceded"] > 0
    assert m["out_of_reach_blocks"] > m["late_blocks"]


# Run folders ---------------------------------------------------------------------------------------


def test_episodes_csv_round_trip_keeps_nan_and_unfinished_seeds(tmp_path):
    columns = {
        "episode_return": np.array([[1.0, 2.5, -3.0], [4.0, 5.0, 0.0]]),
        "time_to_position_s": np.array([[NAN, 1.25, 3.0], [2.0, NAN, 0.0]]),
        "goal": np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
    }
    completed = np.array([3, 2])
    path = runs.write_episodes_csv(tmp_path / "episodes.csv", columns, completed)
    back, done = runs.read_episodes_csv(path)
    assert done.tolist() == [3, 2]
    assert list(back) == list(columns)
    for name, values in columns.items():
        expected = values.copy()
        expected[1, 2] = NAN  # seed 1 did not finish episode 2
        np.testing.assert_array_equal(back[name], expected)
    assert path.read_text().splitlines()[1] == "0,0,1,nan,0"


def test_atomic_writes_leave_no_temporary_files(tmp_path, monkeypatch):
    runs.write_json(tmp_path / "run.json", {"status": "running", "missing": NAN})
    runs.atomic_write_text(tmp_path / "config.toml", "[ball]\n")
    runs.write_episodes_csv(tmp_path / "episodes.csv", {"goal": np.zeros((1, 2))}, np.array([2]))
    assert sorted(os.listdir(tmp_path)) == ["config.toml", "episodes.csv", "run.json"]
    assert json.loads((tmp_path / "run.json").read_text()) == {"missing": None, "status": "running"}

    # A write that fails half-way keeps the old file whole and removes its temporary file.
    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        runs.write_json(tmp_path / "run.json", {"status": "complete"})
    monkeypatch.undo()
    assert sorted(os.listdir(tmp_path)) == ["config.toml", "episodes.csv", "run.json"]
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "running"


def test_an_interrupt_as_the_temporary_file_is_made_leaves_no_file(tmp_path, monkeypatch):
    # Ctrl+C raises KeyboardInterrupt wherever Python is; here just after mkstemp made the file.
    def interrupted_chmod(path, mode):
        raise KeyboardInterrupt("signal 2")

    monkeypatch.setattr(os, "chmod", interrupted_chmod)
    with pytest.raises(KeyboardInterrupt):
        runs.write_json(tmp_path / "run.json", {"status": "running"})
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


def test_remove_temporaries_takes_only_what_atomic_writes_leave(tmp_path):
    from splkeeper._files import remove_temporaries

    (tmp_path / "checkpoints").mkdir()
    stray = [tmp_path / "checkpoints" / ".seed_001.ckpt.mwr1q7v9", tmp_path / ".run.json.k2_8abcd"]
    kept = [tmp_path / ".gitignore", tmp_path / "run.json", tmp_path / "checkpoints" / "seed_001.ckpt"]
    for p in stray + kept:
        p.write_text("x")
    assert sorted(remove_temporaries(tmp_path)) == sorted(stray)
    assert all(p.exists() for p in kept) and not any(p.exists() for p in stray)


def test_check_run_dir_names_what_is_missing(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        runs.check_run_dir(tmp_path / "nope")
    with pytest.raises(ValueError, match="config.toml is missing"):
        runs.check_run_dir(tmp_path)


# Comparison helpers ------------------------------------------------------------------------------


def test_gap_closed_and_table_order():
    assert gap_closed(0.5, -0.2, 0.8) == pytest.approx(0.7)
    assert gap_closed(-0.2, -0.2, 0.8) == 0.0 and gap_closed(0.8, -0.2, 0.8) == 1.0
    assert math.isnan(gap_closed(0.5, 0.3, 0.3))
    # summary.json stores policies sorted; tables show the learned one first, then BASELINES' order.
    assert ordered("position", ["bhuman", "geometric", "learned", "random"]) == ["learned", "random", "geometric", "bhuman"]
    assert format_metric("save_rate", {"save_rate": 0.4342}) == "43.4 %"
    assert format_metric("goals_conceded", {"goals_conceded": 12.0}) == "12"
    assert format_metric("mean_reward", {"mean_reward": 0.5, "mean_reward_ci95": 0.01}) == "0.500 ± 0.010"
    assert format_metric("time_to_position_s", {"time_to_position_s": NAN}) == "-"
    table = policies_table("catch", {"model_based": {"save_rate": 0.5}, "learned": {"save_rate": 0.25}}, markdown=True)
    lines = table.splitlines()
    assert lines[0].startswith("| policy | decision_accuracy | save_rate |")
    assert lines[2].startswith("| learned | - | 25.0 % |") and lines[3].startswith("| model_based |")


# Progress bar and report template ------------------------------------------------------------------


def test_progress_bar_shows_episodes_and_recent_reward_and_quiet_shows_nothing():
    import io

    from splkeeper.experiments.progress import ProgressBar

    stream = io.StringIO()
    with ProgressBar("train catch/sarsa", stream=stream) as bar:
        assert bar(50, 100, float("nan")) is True and bar(100, 100, 0.5) is True
    text = stream.getvalue()
    assert "train catch/sarsa" in text and "100/100" in text and "recent mean reward +0.500" in text
    quiet = io.StringIO()
    with ProgressBar("train catch/sarsa", stream=quiet, enabled=False) as bar:
        assert bar(1, 2, 0.0) is True
    assert quiet.getvalue() == ""


def test_progress_bar_of_an_interrupted_run_ends_its_line():
    import io

    from splkeeper.experiments.progress import ProgressBar

    stream = io.StringIO()
    with pytest.raises(KeyboardInterrupt), ProgressBar("train position/sarsa", stream=stream) as bar:
        bar(10, 100, 0.1)
        raise KeyboardInterrupt
    assert "10/100" in stream.getvalue() and stream.getvalue().endswith("\n")


def test_the_report_template_ships_in_the_package_and_refuses_missing_figures():
    from importlib import resources

    import jinja2

    from splkeeper.experiments import reproduce

    template = resources.files("splkeeper.experiments").joinpath("templates", reproduce.REPORT_TEMPLATE)
    assert template.is_file()
    assert os.path.dirname(splkeeper.__file__) in str(template)  # the installed package, not the source tree
    text = template.read_text(encoding="utf-8")
    for figure in ("Fig. 5", "Fig. 6", "yet to be defined", "random -> geometric"):
        assert figure in text, figure
    # A figure the code does not supply is an error, never a blank in the report.
    with pytest.raises(jinja2.UndefinedError):
        reproduce.report_text({})
