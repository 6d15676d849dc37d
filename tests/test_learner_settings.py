"""The learner settings as the core declares them (`_core.learner_settings()`): the Python
`SarsaSettings`, the generated command-line flags and docs/learner_settings.md all follow it."""

from __future__ import annotations

import argparse
import dataclasses
import pickle
from pathlib import Path

import numpy as np
import pytest
from gymnasium import spaces

from splkeeper import _core
from splkeeper.agents import SarsaLambda, SarsaSettings, task_settings
from splkeeper.agents.settings import (
    DECLARATION,
    add_cli_arguments,
    flag_of,
    settings_from_cli,
    settings_markdown,
)

DOCS = Path(__file__).resolve().parents[1] / "docs" / "learner_settings.md"
KEYS = [setting["key"] for setting in DECLARATION]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="train", exit_on_error=True)
    add_cli_arguments(p.add_argument_group("agent"))
    return p


def parse(*argv: str) -> dict:
    return settings_from_cli(parser().parse_args(list(argv)))


def refusal(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as exit_info:
        parser().parse_args(list(argv))
    assert exit_info.value.code == 2
    return capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# The declaration and SarsaSettings
# --------------------------------------------------------------------------------------------


def test_every_setting_the_issue_names_is_declared_once_with_help():
    assert KEYS == [
        "features", "num_tilings", "tiles_per_dim", "memory_size", "rbf_centers", "rbf_width_factor",
        "rbf_cutoff_sigmas", "rbf_normalize", "alpha", "gamma", "lambda", "trace", "clear_other_actions",
        "exploration", "epsilon_start", "epsilon_decay", "epsilon_min", "temperature_start", "temperature_decay",
        "temperature_min", "initial_weight", "trace_threshold", "max_traces", "transform", "transform_low",
        "transform_high",
    ]
    for setting in DECLARATION:
        assert len(setting["help"]) > 10, setting
        assert (setting["choices"] is not None) == (setting["kind"] == "word"), setting
        numeric = setting["kind"] in ("number", "integer", "per_dimension")
        assert (setting["range"] is not None and setting["range"][0] in "[(") or not numeric, setting


def test_sarsa_settings_fields_are_the_declaration_with_its_defaults():
    fields = dataclasses.fields(SarsaSettings)
    assert [f.name for f in fields] == [("lambda_" if k == "lambda" else k) for k in KEYS]
    defaults = SarsaSettings()
    for f, setting in zip(fields, DECLARATION):
        assert getattr(defaults, f.name) == setting["default"], f.name
        assert f.metadata["help"] == setting["help"]
    assert defaults.alpha == 0.1 and defaults.lambda_ == 0.9 and defaults.tiles_per_dim == 8
    assert defaults.trace == "replacing" and defaults.transform is None


def test_exported_defaults_are_the_defaults_the_core_uses_when_a_setting_is_missing():
    # Every default given explicitly must train exactly as no settings at all (the core's own).
    box = spaces.Box(0.0, 1.0, (2,), dtype=np.float64)
    rng = np.random.default_rng(0)
    observations = rng.uniform(0.0, 1.0, size=(400, 2))
    rewards = rng.normal(size=400)
    runs = []
    for settings in ({}, SarsaSettings().to_dict()):
        core = _core.SarsaLambdaCore([0.0, 0.0], [1.0, 1.0], [3], False, settings, 7)
        actions = [core.start(observations[0])]
        for obs, reward in zip(observations[1:], rewards):
            actions.append(core.step(float(reward), obs))
        core.end(1.0)
        runs.append((actions, core.weights()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    assert SarsaLambda(box, spaces.Discrete(3)).settings == SarsaSettings()


def test_docstring_lists_every_setting_with_its_help():
    doc = SarsaSettings.__doc__
    for setting in DECLARATION:
        name = "lambda_" if setting["key"] == "lambda" else setting["key"]
        assert f"    {name} (" in doc and setting["help"] in doc, name


def test_dict_round_trip_keeps_the_core_keys():
    settings = SarsaSettings.from_dict({"lambda": 0.4, "tiles_per_dim": [2, 3]}, alpha=0.2)
    assert settings.lambda_ == 0.4 and settings.alpha == 0.2
    as_dict = settings.to_dict()
    assert set(as_dict) == set(KEYS) and as_dict["lambda"] == 0.4
    assert SarsaSettings.from_dict(as_dict) == settings
    # Sweeps send settings to worker processes.
    assert pickle.loads(pickle.dumps(settings)) == settings


@pytest.mark.parametrize(
    "values, message",
    [
        ({"alpha": -1.0}, r"agent setting alpha = -1 is out of range \(0, 1\]"),
        ({"num_tilings": 5000}, r"agent setting num_tilings = 5000 is out of range \[1, 4096\]"),
        ({"max_traces": 2**40}, r"agent setting max_traces = 1099511627776 is out of range \[0, 4294967295\]"),
        ({"tiles_per_dim": [4, 0]}, r"agent setting tiles_per_dim = 0 is out of range \[1, 1000000\]"),
        ({"epsilon_min": 0.5}, r"agent setting epsilon_min = 0.5 must be <= epsilon_start = 0.2"),
        ({"trace": "dutch"}, r"agent setting trace = 'dutch' must be one of replacing, accumulating"),
        ({"transform": [[1.0, "x"]]}, r"agent setting transform = 'x' must be a number"),
    ],
)
def test_from_dict_refuses_bad_values_naming_the_setting(values, message):
    with pytest.raises(ValueError, match=message):
        SarsaSettings.from_dict(values)


def test_task_defaults_are_valid_settings():
    for task in ("catch", "position"):
        assert task_settings(task).check() is None
    assert task_settings("catch").num_tilings == 48 and task_settings("position").alpha == 0.6


# --------------------------------------------------------------------------------------------
# Command-line flags
# --------------------------------------------------------------------------------------------


def test_one_flag_per_setting_with_the_historic_names():
    flags = {flag_of(key) for key in KEYS}
    assert len(flags) == len(KEYS)
    assert {"--tilings", "--epsilon", "--temperature", "--lambda", "--tiles-per-dim", "--trace-threshold"} <= flags
    text = parser().format_help()
    for flag in flags:
        assert flag in text


def test_help_shows_each_settings_help_and_range():
    text = " ".join(parser().format_help().split())
    assert "step size per unit of active features (each update uses alpha / sum of squared features); in (0, 1]" in text
    assert "--tilings N" in text and "in [1, 4096]" in text
    assert "--rbf-normalize, --no-rbf-normalize" in text


def test_flags_give_the_settings_under_the_core_keys():
    assert parse() == {}
    given = parse(
        "--tilings", "4", "--epsilon", "0.3", "--temperature", "2", "--lambda", "0.7", "--tiles-per-dim", "3,3,4,4",
        "--rbf-centers", "5", "--trace", "accumulating", "--rbf-normalize", "--no-clear-other-actions",
        "--max-traces", "1000", "--transform", "1,0;1,-1", "--transform-low=-1,-2", "--transform-high", "1,2",
    )
    assert given == {
        "num_tilings": 4, "epsilon_start": 0.3, "temperature_start": 2.0, "lambda": 0.7, "tiles_per_dim": [3, 3, 4, 4],
        "rbf_centers": 5, "trace": "accumulating", "rbf_normalize": True, "clear_other_actions": False,
        "max_traces": 1000, "transform": [[1.0, 0.0], [1.0, -1.0]], "transform_low": [-1.0, -2.0],
        "transform_high": [1.0, 2.0],
    }
    assert type(given["num_tilings"]) is int and type(given["temperature_start"]) is float
    # What the flags give is what the tasks' settings take.
    settings = task_settings("position", parse("--alpha", "0.05", "--lambda", "0.7"))
    assert (settings.alpha, settings.lambda_, settings.num_tilings) == (0.05, 0.7, 8)


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--alpha", "-1"], r"argument --alpha: agent setting alpha = -1 is out of range (0, 1]"),
        (["--alpha", "fast"], "argument --alpha: agent setting alpha = 'fast' must be a number"),
        (["--alpha", "nan"], "argument --alpha: agent setting alpha = nan must be finite"),
        (["--tilings", "0"], "argument --tilings: agent setting num_tilings = 0 is out of range [1, 4096]"),
        (["--tilings", "2.5"], "argument --tilings: agent setting num_tilings = '2.5' must be an integer"),
        (["--memory-size", "-1"], "argument --memory-size: agent setting memory_size = -1 is out of range"),
        (["--tiles-per-dim", "4,0"], "argument --tiles-per-dim: agent setting tiles_per_dim = 0 is out of range"),
        (["--epsilon", "1.5"], "argument --epsilon: agent setting epsilon_start = 1.5 is out of range [0, 1]"),
        (["--lambda", "2"], "argument --lambda: agent setting lambda = 2 is out of range [0, 1]"),
        (["--trace", "dutch"], "argument --trace: invalid choice: 'dutch'"),
        (["--transform", "1,x"], "argument --transform: agent setting transform = '1,x' must be rows of numbers"),
    ],
)
def test_bad_flag_values_are_refused_naming_the_flag_and_value(capsys, argv, named):
    assert named in refusal(capsys, *argv)


def test_flags_are_checked_each_on_its_own():
    # epsilon_min 0.5 exceeds the default epsilon_start, but the user raises that too: both pass
    # here, and the core checks them together when the learner is made.
    given = parse("--epsilon-min", "0.5", "--epsilon", "0.8")
    assert task_settings("catch", given).epsilon_min == 0.5


def test_settings_from_cli_names_the_flag_of_a_bad_value_given_otherwise():
    args = parser().parse_args([])
    args.temperature_start = 0.0
    with pytest.raises(ValueError, match=r"^--temperature 0.0: agent setting temperature_start = 0 is out of range"):
        settings_from_cli(args)
    args = parser().parse_args([])
    args.tiles_per_dim = [3, -2]
    with pytest.raises(ValueError, match=r"^--tiles-per-dim 3,-2: agent setting tiles_per_dim = -2"):
        settings_from_cli(args)


# --------------------------------------------------------------------------------------------
# Docs
# --------------------------------------------------------------------------------------------


def test_the_committed_docs_table_is_what_the_declaration_generates():
    assert DOCS.read_text() == settings_markdown(), (
        "docs/learner_settings.md is stale; regenerate it with: python -c \"from splkeeper.agents.settings import "
        "settings_markdown; print(settings_markdown(), end='')\" > docs/learner_settings.md"
    )


def test_docs_table_has_a_row_per_setting_with_flag_default_and_range():
    rows = [line for line in settings_markdown().splitlines() if line.startswith("| `")]
    assert len(rows) == len(KEYS)
    alpha = next(row for row in rows if row.startswith("| `alpha`"))
    assert "`--alpha`" in alpha and "`0.1`" in alpha and "(0, 1]" in alpha
    assert "catch" in settings_markdown() and "`num_tilings = 48`" in settings_markdown()
