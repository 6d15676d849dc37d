"""Native runs (`splkeeper.agents.run_native`): every agent of every task, result shapes and metric
names, determinism per seed (and regardless of threads), the same scenarios for every agent of a
seed, learning that beats the simple baselines, greedy evaluation of trained weights, the
progress callback (stopping, exceptions) and refusal of bad arguments. Budgets are tiny."""

from __future__ import annotations

import numpy as np
import pytest

from splkeeper.agents import BASELINES, LEARNED, SarsaSettings, run_native, task_settings
from splkeeper.agents.native import MAX_EPISODE_STEPS, OUTCOMES

CATCH_METRICS = [
    "decision_accuracy", "outcome", "saved", "goal", "shot_on_target", "blocked", "block_needed",
    "unnecessary_block", "late_block", "block_out_of_reach", "block_time_s",
]
POSITION_METRICS = [
    "outcome", "goal", "final_angle_error_deg", "final_distance_error_mm", "mean_angle_error_deg",
    "mean_distance_error_mm", "time_to_position_s", "ball_touched", "ball_cleared",
]
ALL_AGENTS = [(task, agent) for task in ("catch", "position") for agent in LEARNED[task] + BASELINES[task]]
# Position episodes are cut short to keep the suite fast.
SHORT = {"catch": None, "position": 25}


def num_features(task: str) -> int:
    """Features of the task's tuned tile coder: num_tilings * prod(tiles_per_dim + 1) (exact
    indexing, features.hpp) over the observation's (or the transform's) dimensions."""
    settings = task_settings(task)
    dims = len(settings.transform) if settings.transform else (4 if task == "catch" else 5)
    tiles = settings.tiles_per_dim if isinstance(settings.tiles_per_dim, list) else [settings.tiles_per_dim] * dims
    assert settings.features == "tile" and settings.memory_size == 0
    return settings.num_tilings * int(np.prod([t + 1 for t in tiles]))


CATCH_WEIGHTS = num_features("catch") * 2


def tiny(task: str, agent: str, **kwargs):
    options = dict(episodes=3, seeds=2, seed=0, max_episode_steps=SHORT[task], threads=1)
    options.update(kwargs)
    return run_native(task, agent, **options)


def per_step_reward(run, last: int) -> float:
    """Reward per decision over the last `last` episodes of every seed."""
    return float(run.episode_return[:, -last:].sum() / run.episode_length[:, -last:].sum())


@pytest.fixture(scope="module")
def trained_catch():
    """A Catch SARSA agent per seed after 1000 episodes (about 0.1 s)."""
    return run_native("catch", "sarsa", episodes=1000, seeds=2, seed=0, threads=1)


# --------------------------------------------------------------------------------------------
# Shapes and names
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("task, agent", ALL_AGENTS)
def test_every_agent_returns_arrays_of_the_right_shapes(task, agent):
    run = tiny(task, agent)
    assert (run.task, run.agent, run.seeds, run.episodes) == (task, agent, 2, 3)
    for name in ("episode_return", "episode_length", "mean_reward"):
        assert getattr(run, name).shape == (2, 3), name
    assert run.episode_length.dtype == np.int32
    assert np.all(run.episode_length >= 1)
    assert np.all(run.episode_length <= (SHORT[task] or MAX_EPISODE_STEPS[task]))
    np.testing.assert_allclose(run.mean_reward, run.episode_return / run.episode_length)
    assert list(run.metrics) == (CATCH_METRICS if task == "catch" else POSITION_METRICS)
    for name, values in run.metrics.items():
        assert values.shape == (2, 3), name
    outcomes = run.metrics["outcome"]
    assert np.all((outcomes >= 0) & (outcomes < len(OUTCOMES)) & (outcomes == np.round(outcomes)))
    np.testing.assert_array_equal(run.completed, [3, 3])
    assert run.stopped is False
    assert len(run.weights) == 2
    if agent in LEARNED[task]:
        assert all(w is not None and w.dtype == np.float64 and w.ndim == 1 for w in run.weights)
        assert run.weights[0].size == run.weights[1].size > 0
        assert run.settings and "lambda" in run.settings
    else:
        assert run.weights == [None, None]
        assert run.settings == {}


def test_weight_counts_of_the_learned_agents():
    catch = tiny("catch", "sarsa", seeds=1, episodes=1)
    assert catch.weights[0].size == CATCH_WEIGHTS
    features = num_features("position")
    joint = tiny("position", "sarsa", seeds=1, episodes=1, max_episode_steps=2)
    assert joint.weights[0].size == features * 125
    decentralized = tiny("position", "sarsa_decentralized", seeds=1, episodes=1, max_episode_steps=2)
    assert decentralized.weights[0].size == features * 15


def test_catch_metrics_are_consistent():
    run = run_native("catch", "random", episodes=60, seeds=1, seed=2)
    m = run.metrics
    for name in ("saved", "goal", "shot_on_target", "blocked", "block_needed", "unnecessary_block", "late_block"):
        assert set(np.unique(m[name])) <= {0.0, 1.0}, name
    np.testing.assert_array_equal(m["saved"], m["outcome"] == OUTCOMES.index("saved"))
    np.testing.assert_array_equal(m["goal"], m["outcome"] == OUTCOMES.index("goal"))
    np.testing.assert_array_equal(m["block_needed"] + m["unnecessary_block"], m["blocked"])
    assert np.all(m["late_block"] <= m["blocked"]) and np.all(m["late_block"] <= m["goal"])
    assert np.all(np.isnan(m["block_time_s"]) == (m["blocked"] == 0))
    assert np.all((m["decision_accuracy"] >= 0) & (m["decision_accuracy"] <= 1))
    # The paper reward is +1 per agreeing decision and -1 otherwise.
    np.testing.assert_allclose(run.mean_reward, 2 * m["decision_accuracy"] - 1, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Determinism and shared scenarios
# --------------------------------------------------------------------------------------------


def assert_same_run(a, b) -> None:
    np.testing.assert_array_equal(a.episode_return, b.episode_return)
    np.testing.assert_array_equal(a.episode_length, b.episode_length)
    for name in a.metrics:
        np.testing.assert_array_equal(a.metrics[name], b.metrics[name])
    for wa, wb in zip(a.weights, b.weights):
        assert (wa is None and wb is None) or np.array_equal(wa, wb)


@pytest.mark.parametrize("task, agent", ALL_AGENTS)
def test_same_seed_same_results_other_seed_other(task, agent):
    episodes = 12 if task == "catch" else 2
    a = tiny(task, agent, episodes=episodes, seed=4)
    assert_same_run(a, tiny(task, agent, episodes=episodes, seed=4))
    c = tiny(task, agent, episodes=episodes, seed=5)
    assert not np.array_equal(a.episode_return, c.episode_return)
    # The seeds of one run play different scenarios, too.
    assert not np.array_equal(a.episode_return[0], a.episode_return[1])


@pytest.mark.parametrize("task, agent", [("catch", "sarsa"), ("position", "sarsa_decentralized"), ("catch", "random")])
def test_results_do_not_depend_on_the_thread_count(task, agent):
    episodes = 40 if task == "catch" else 2
    one = tiny(task, agent, seeds=3, episodes=episodes, threads=1)
    assert_same_run(one, tiny(task, agent, seeds=3, episodes=episodes, threads=2))
    assert_same_run(one, tiny(task, agent, seeds=3, episodes=episodes, threads=0))


def test_every_catch_agent_faces_the_same_shots():
    shots = {}
    for agent in LEARNED["catch"] + BASELINES["catch"]:
        run = run_native("catch", agent, episodes=40, seeds=2, seed=7)
        shots[agent] = run.metrics["shot_on_target"]
    reference = shots.pop("always_stand")
    assert 0 < reference.mean() < 1, "a mix of shots on and off target"
    for agent, on_target in shots.items():
        np.testing.assert_array_equal(on_target, reference, err_msg=agent)
    # always_stand never blocks, so a seed's goals are exactly the shots its feet miss; another
    # seed's shots are other shots.
    other = run_native("catch", "always_stand", episodes=40, seeds=2, seed=8).metrics["shot_on_target"]
    assert not np.array_equal(other, reference)


def test_position_agents_face_the_same_start_states():
    """The first step's errors of two agents differ only by one step of walking, so their
    greatest difference is small, while another seed's starts differ a lot."""
    a = run_native("position", "random", episodes=10, seeds=1, seed=2, max_episode_steps=1)
    b = run_native("position", "geometric", episodes=10, seeds=1, seed=2, max_episode_steps=1)
    c = run_native("position", "random", episodes=10, seeds=1, seed=3, max_episode_steps=1)
    name = "final_distance_error_mm"
    same = np.abs(a.metrics[name] - b.metrics[name]).max()
    other = np.abs(a.metrics[name] - c.metrics[name]).max()
    assert same < 50.0 < other


def test_first_episode_shifts_the_scenarios():
    whole = run_native("catch", "always_stand", episodes=20, seeds=2, seed=1)
    tail = run_native("catch", "always_stand", episodes=5, seeds=2, seed=1, first_episode=15)
    np.testing.assert_array_equal(tail.episode_return, whole.episode_return[:, 15:])


# --------------------------------------------------------------------------------------------
# Learning and greedy evaluation
# --------------------------------------------------------------------------------------------


def test_trained_catch_agent_beats_always_stand_and_random(trained_catch):
    last = 200
    baselines = {agent: run_native("catch", agent, episodes=1000, seeds=2, seed=0) for agent in ("always_stand", "random")}
    learned = per_step_reward(trained_catch, last)
    for agent, run in baselines.items():
        # Measured (TASK_DEFAULTS of this commit): learned ~0.76 per decision, always_stand ~0.15,
        # random ~-0.09.
        assert learned > per_step_reward(run, last) + 0.1, agent


def test_learning_improves_on_the_first_episodes(trained_catch):
    first = float(trained_catch.episode_return[:, :100].sum() / trained_catch.episode_length[:, :100].sum())
    assert per_step_reward(trained_catch, 200) > first


def test_greedy_evaluation_of_trained_weights(trained_catch):
    weights = trained_catch.weights
    evaluation = run_native("catch", "sarsa", episodes=100, seeds=2, seed=50, learn=False, weights=weights, threads=1)
    again = run_native("catch", "sarsa", episodes=100, seeds=2, seed=50, learn=False, weights=weights, threads=1)
    assert_same_run(evaluation, again)
    for before, after in zip(weights, evaluation.weights):
        np.testing.assert_array_equal(before, after)  # greedy evaluation learns nothing
    stand = run_native("catch", "always_stand", episodes=100, seeds=2, seed=50)
    assert per_step_reward(evaluation, 100) > per_step_reward(stand, 100)
    # One array serves every seed; a list gives one per seed.
    shared = run_native("catch", "sarsa", episodes=10, seeds=2, seed=50, learn=False, weights=weights[0], threads=1)
    np.testing.assert_array_equal(shared.episode_return[0], evaluation.episode_return[0, :10])
    # Untrained weights play otherwise.
    zeros = run_native("catch", "sarsa", episodes=100, seeds=2, seed=50, learn=False, weights=np.zeros(CATCH_WEIGHTS))
    assert not np.array_equal(zeros.episode_return, evaluation.episode_return)


def test_training_continues_from_given_weights(trained_catch):
    continued = run_native("catch", "sarsa", episodes=5, seeds=1, seed=9, weights=trained_catch.weights[0])
    fresh = run_native("catch", "sarsa", episodes=5, seeds=1, seed=9)
    assert not np.array_equal(continued.weights[0], fresh.weights[0])
    assert not np.array_equal(continued.weights[0], trained_catch.weights[0]), "it kept learning"


def test_per_seed_weights_reach_their_own_seed_with_threads(trained_catch):
    """Seed s evaluates weights[s] whatever the thread count.

    Fails today (intermittently per run, reliably over the repetitions): bind_learn.cpp's run_with
    hands the weights out in the order the workers call make_agent(), not by seed index, so with
    threads > 1 two seeds can swap their weights."""
    weights = [trained_catch.weights[0], trained_catch.weights[1]] * 2
    kwargs = dict(episodes=30, seeds=4, seed=3, learn=False, weights=weights)
    reference = run_native("catch", "sarsa", threads=1, **kwargs)
    assert not np.array_equal(reference.episode_return[0], reference.episode_return[1])
    for _ in range(40):
        run = run_native("catch", "sarsa", threads=4, **kwargs)
        np.testing.assert_array_equal(run.episode_return, reference.episode_return)


# --------------------------------------------------------------------------------------------
# Progress
# --------------------------------------------------------------------------------------------


def test_progress_is_reported_to_the_end():
    calls = []
    run = run_native("catch", "sarsa", episodes=3000, seeds=2, threads=1, progress=lambda *a: calls.append(a))
    assert calls, "the callback was called"
    done = [c[0] for c in calls]
    assert done == sorted(done) and done[-1] == 6000
    assert all(c[1] == 6000 for c in calls)
    assert all(np.isfinite(c[2]) and -1.0 <= c[2] <= 1.0 for c in calls)
    assert run.stopped is False and run.completed.tolist() == [3000, 3000]


def test_progress_returning_false_stops_early():
    calls = []

    def stop(done, total, mean):
        calls.append(done)
        return False

    run = run_native("catch", "sarsa", episodes=200_000, seeds=2, threads=1, progress=stop)
    assert len(calls) == 1
    assert run.stopped is True
    assert np.all(run.completed < 200_000)
    for s, completed in enumerate(run.completed):
        assert np.all(run.episode_length[s, :completed] > 0)
        assert np.all(run.episode_length[s, completed:] == 0)
    assert run.episode_return.shape == (2, 200_000)
    assert all(w is not None and w.size == CATCH_WEIGHTS for w in run.weights)


def test_progress_returning_none_or_true_keeps_going():
    run = run_native("catch", "always_stand", episodes=50, seeds=1, progress=lambda *a: None)
    assert not run.stopped and run.completed.tolist() == [50]
    run = run_native("catch", "always_stand", episodes=50, seeds=1, progress=lambda *a: True)
    assert not run.stopped and run.completed.tolist() == [50]


class Interrupted(Exception):
    pass


def test_a_raising_callback_propagates_with_the_partial_result():
    def boom(done, total, mean):
        raise Interrupted(f"stopped at {done}")

    with pytest.raises(Interrupted, match="stopped at") as caught:
        run_native("catch", "sarsa", episodes=200_000, seeds=2, threads=1, progress=boom)
    partial = caught.value.partial_result
    assert partial.stopped is True
    assert partial.episode_return.shape == (2, 200_000)
    assert np.all(np.asarray(partial.completed) < 200_000)
    assert list(partial.metrics) == CATCH_METRICS
    assert len(partial.weights) == 2


# --------------------------------------------------------------------------------------------
# Bad arguments
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        (("soccer", "sarsa"), {}, "task = 'soccer'"),
        (("catch", "goalie"), {}, "agent = 'goalie' is not an agent of task 'catch'"),
        (("position", "always_stand"), {}, "agent = 'always_stand' is not an agent of task 'position'"),
        (("catch", "sarsa"), {"episodes": 0}, "episodes = 0"),
        (("catch", "sarsa"), {"episodes": 2.5}, "episodes = 2.5"),
        (("catch", "sarsa"), {"episodes": True}, "episodes = True"),
        (("catch", "sarsa"), {"seeds": 0}, "seeds = 0"),
        (("catch", "sarsa"), {"seeds": "2"}, "seeds = '2'"),
        (("catch", "sarsa"), {"seed": -1}, "seed = -1"),
        (("catch", "sarsa"), {"threads": -1}, "threads = -1"),
        (("catch", "sarsa"), {"max_episode_steps": 0}, "max_episode_steps = 0"),
        (("catch", "sarsa"), {"first_episode": -1}, "first_episode = -1"),
        (("catch", "sarsa"), {"learn": False}, "needs weights"),
        (("catch", "sarsa"), {"settings": {"alpah": 0.1}}, "unknown SARSA\\(lambda\\) setting 'alpah'"),
        (("catch", "sarsa"), {"settings": {"alpha": 2.0}}, "alpha"),
        (("catch", "sarsa"), {"settings": {"trace": "foo"}}, "trace = 'foo'"),
        (("catch", "always_stand"), {"settings": {"alpha": 0.1}}, "hand-coded and takes no settings"),
        (("catch", "sarsa"), {"weights": np.zeros(3)}, "weights has 3 entries"),
        (("catch", "sarsa"), {"weights": [np.zeros(CATCH_WEIGHTS)]}, "weights has 1 arrays for 2 seeds"),
        (("catch", "sarsa"), {"weights": np.full(CATCH_WEIGHTS, np.nan)}, "non-finite weight"),
        (("catch", "sarsa"), {"config": {"catch": {"catching_threshold_mm": -1.0}}}, "catching_threshold_mm"),
    ],
)
def test_bad_arguments_are_refused_by_name(args, kwargs, match):
    options = dict(episodes=2, seeds=2)
    options.update(kwargs)
    with pytest.raises(ValueError, match=match):
        run_native(*args, **options)


def test_settings_object_is_accepted_for_learners():
    run = run_native("catch", "sarsa", episodes=2, seeds=1, settings=SarsaSettings(num_tilings=4, tiles_per_dim=4))
    assert run.weights[0].size == 4 * 5**4 * 2
    assert run.settings["num_tilings"] == 4


def test_the_keepers_weight_count_refuses_a_walk_setting_that_is_not_a_table():
    from splkeeper import _core
    from splkeeper import config as config_lib

    config = config_lib.to_core(config_lib.load_preset("nao"), "keeper")
    with pytest.raises(ValueError, match="agent setting walk"):
        _core.keeper_agent_num_weights(config, {"walk": 3})
