"""Sweeps on a local Ray with 2 CPUs: the sweep folder, the same table from the same seed, ASHA's
early stops, resuming, and the command without Ray. One Ray for the whole module (its start-up
is the slow part). CI installs splkeeper[sweep] (.ci/run), so there a missing Ray fails."""

from __future__ import annotations

import logging
import os

import pytest

try:
    import ray
except ImportError:
    if os.environ.get("CI"):
        raise
    pytest.skip('Ray Tune is not installed (pip install "splkeeper[sweep]")', allow_module_level=True)

from splkeeper import config as config_lib
from splkeeper.cli import main
from splkeeper.experiments import runs
from splkeeper.experiments.sweep import SweepSpec, read_results, resume_sweep, sweep
from splkeeper.experiments.train import TrainSpec, train

SPACE = {"agent": {"alpha": {"low": 0.05, "high": 0.5, "log": True}, "lambda": [0.5, 0.9]},
         "catch": {"catching_threshold_mm": {"low": 800.0, "high": 1000.0}}}


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=100 * 2**20, logging_level=logging.WARNING,
             log_to_driver=False)
    yield
    ray.shutdown()


def _scores(rows):
    return [(row["trial"], row["agent.alpha"], row["agent.lambda"], row["score"], row["score_ci95"], row["episodes"])
            for row in rows]


def test_a_sweep_writes_its_folder_and_the_same_seed_gives_the_same_table(tmp_path):
    spec = SweepSpec("catch", SPACE, episodes=100, seeds=2, samples=4, seed=7, early_stop=False, max_concurrent=2)
    out = sweep(spec, tmp_path / "a")
    rows = read_results(out)
    assert len(rows) == 4 and all(row["status"] == "finished" and row["episodes"] == "100" for row in rows)
    assert [float(r["score"]) for r in rows] == sorted((float(r["score"]) for r in rows), reverse=True)
    for row in rows:  # every trial is a run folder as `train` writes it, with its settings
        info = runs.read_json(runs.check_run_dir(out / "trials" / row["trial"]) / runs.RUN_FILE)
        assert info["status"] == "finished" and info["completed"] == [100, 100] and info["threads"] == 1
        assert info["settings"]["alpha"] == float(row["agent.alpha"])
        assert 800.0 <= runs.read_config(out / "trials" / row["trial"])["catch"]["catching_threshold_mm"] <= 1000.0
    assert (out / "results.md").read_text().count("| trial-") == 4 and (out / "scores.png").stat().st_size > 0
    # best.toml is a config `train` takes, with the best trial's settings
    best = train(TrainSpec("catch", config_file=str(out / "best.toml"), episodes=2, seeds=1, threads=1),
                 tmp_path / "runs", "best", evaluate=False, plot=False, progress=False)
    assert runs.read_json(best / runs.RUN_FILE)["settings"]["alpha"] == float(rows[0]["agent.alpha"])
    assert config_lib.load_toml(out / "best.toml")["catch"]["catching_threshold_mm"] == float(rows[0]["catch.catching_threshold_mm"])

    again = read_results(sweep(spec, tmp_path / "b"))
    assert _scores(again) == _scores(rows)
    # Resuming a finished sweep keeps every trial: the same table again.
    assert _scores(read_results(resume_sweep(out))) == _scores(rows)


def test_asha_stops_the_trial_whose_curve_falls_behind(tmp_path):
    # A keeper that explores at random forever against a greedy learner; one trial at a time, so
    # ASHA sees them in grid order and its decision is deterministic.
    space = {"agent": {"epsilon_start": [0.0, 1.0], "epsilon_decay": 1.0}}
    out = sweep(SweepSpec("catch", space, episodes=300, seeds=2, seed=1, max_concurrent=1), tmp_path / "asha")
    rows = {float(row["agent.epsilon_start"]): row for row in read_results(out)}
    assert rows[0.0]["status"] == "finished" and rows[0.0]["episodes"] == "300"
    assert rows[1.0]["status"] == "stopped early" and int(rows[1.0]["episodes"]) < 300
    episodes = runs.read_json(out / "trials" / rows[1.0]["trial"] / runs.RUN_FILE)["completed"]
    assert episodes == [int(rows[1.0]["episodes"])] * 2  # its folder is a finished run of what it trained


def test_the_sweep_command_without_ray_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    space = tmp_path / "space.toml"
    space.write_text("[agent]\nalpha = [0.1, 0.2]\n")
    monkeypatch.setitem(__import__("sys").modules, "ray", None)
    assert main(["sweep", "catch", "--space", str(space), "--out", str(tmp_path / "s")]) == 2
    assert 'pip install "splkeeper[sweep]"' in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_optuna_search_samples_the_ranges_within_their_bounds(tmp_path):
    pytest.importorskip("optuna")
    out = sweep(SweepSpec("catch", SPACE, episodes=20, seeds=2, samples=3, search="optuna", early_stop=False),
                tmp_path / "optuna")
    rows = read_results(out)
    assert len(rows) == 3 and all(row["status"] == "finished" for row in rows)
    assert all(0.05 <= float(row["agent.alpha"]) <= 0.5 and row["agent.lambda"] in ("0.5", "0.9") for row in rows)
    assert (out / "best.toml").is_file()


def test_resume_takes_no_new_space(tmp_path, capsys):
    assert main(["sweep", "catch", "--resume", str(tmp_path), "--space", "x.toml"]) == 2
    assert "cannot be given" in capsys.readouterr().err
