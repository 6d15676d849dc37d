"""Presets and configs (splkeeper.config): loading, merging, resolving, TOML round trips, enum
words, and refusal of unknown or out-of-range keys with the key's name."""

from __future__ import annotations

import copy
import sys
from importlib import resources

import numpy as np
import pytest

from splkeeper import config as cfg

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

WALK_LIMITS = {
    "keeper": ("max_forward_mm_s", "max_backward_mm_s", "max_sideways_mm_s", "max_turn_deg_s"),
    "position": ("vx_min_mm_s", "vx_max_mm_s", "vy_min_mm_s", "vy_max_mm_s", "vtheta_min_deg_s", "vtheta_max_deg_s"),
}


def test_presets_lists_paper_and_nao():
    names = cfg.presets()
    assert "paper" in names and "nao" in names
    assert names == sorted(names)


def test_paper_preset_is_complete_and_matches_the_paper():
    paper = cfg.load_preset("paper")
    assert set(paper) == set(cfg.SECTIONS)
    schema = cfg.schema()
    for section in cfg.SECTIONS:
        assert set(paper[section]) == {row[0] for row in schema[section]}, section
    # Table III, the paper's catching threshold, goalRadius = 750 and its reward.
    position = paper["position"]
    assert (position["vx_min_mm_s"], position["vx_max_mm_s"]) == (-20.0, 60.0)
    assert (position["vy_min_mm_s"], position["vy_max_mm_s"]) == (-40.0, 40.0)
    assert (position["vtheta_min_deg_s"], position["vtheta_max_deg_s"]) == (-20.0, 20.0)
    assert 800.0 <= paper["catch"]["catching_threshold_mm"] <= 1200.0
    assert paper["field"]["goal_inner_width_mm"] / 2 == 750.0
    assert paper["catch"]["reward"] == "paper"
    assert paper["catch"]["observation_source"] == "estimate"
    assert paper["catch"]["ball_distance_min_mm"] == 800.0 and paper["catch"]["ball_distance_max_mm"] == 2250.0
    cfg.check(paper, "catch")
    cfg.check(paper, "position")


def test_nao_preset_overrides_walking_limits_and_keeps_the_rest():
    paper, nao = cfg.load_preset("paper"), cfg.load_preset("nao")
    assert set(nao) == set(paper)
    for section in paper:
        assert set(nao[section]) == set(paper[section]), section
    nao_file = tomllib.loads((resources.files("splkeeper.scenarios") / "nao.toml").read_text(encoding="utf-8"))
    for section, keys in WALK_LIMITS.items():
        for key in keys:
            assert nao[section][key] == nao_file[section][key]
            assert nao[section][key] != paper[section][key], f"{section}.{key} should differ from the paper"
    for section in paper:
        for key, value in paper[section].items():
            if key not in nao_file.get(section, {}):
                assert nao[section][key] == value, f"{section}.{key} should keep the paper's value"
    assert nao["keeper"]["max_forward_mm_s"] > paper["keeper"]["max_forward_mm_s"]
    cfg.check(nao, "catch")
    cfg.check(nao, "position")


def test_load_preset_returns_independent_copies():
    a = cfg.load_preset("paper")
    a["ball"]["radius_mm"] = 1.0
    assert cfg.load_preset("paper")["ball"]["radius_mm"] == 50.0


@pytest.mark.parametrize("name", ["", "Paper", "nao.toml", "../paper", "robocup"])
def test_unknown_preset_is_refused(name):
    with pytest.raises(ValueError, match="preset") as error:
        cfg.load_preset(name)
    assert repr(name) in str(error.value)
    with pytest.raises(ValueError, match="preset"):
        cfg.resolve(preset=name)


def test_merge_flat_and_nested():
    base = cfg.load_preset("paper")
    snapshot = copy.deepcopy(base)
    merged = cfg.merge(
        base,
        {
            "ball.rolling_deceleration_mm_s2": 450.0,
            "catch": {"catching_threshold_mm": 800.0, "reward": "outcome"},
            "position.velocity_levels": 3,
        },
    )
    assert merged["ball"]["rolling_deceleration_mm_s2"] == 450.0
    assert merged["catch"]["catching_threshold_mm"] == 800.0
    assert merged["catch"]["reward"] == "outcome"
    assert merged["position"]["velocity_levels"] == 3
    # Everything else is untouched, and so is the base.
    assert merged["ball"]["radius_mm"] == base["ball"]["radius_mm"]
    assert merged["catch"]["unnecessary_block_cost"] == base["catch"]["unnecessary_block_cost"]
    assert base == snapshot
    merged["keeper"]["max_forward_mm_s"] = 1.0
    assert base["keeper"]["max_forward_mm_s"] == snapshot["keeper"]["max_forward_mm_s"]


def test_merge_nested_section_keeps_unmentioned_keys():
    base = cfg.load_preset("paper")
    merged = cfg.merge(base, {"ball": {"radius_mm": 60.0}})
    assert merged["ball"] == dict(base["ball"], radius_mm=60.0)


def test_merge_without_overrides_is_a_copy():
    base = cfg.load_preset("paper")
    for overrides in (None, {}):
        merged = cfg.merge(base, overrides)
        assert merged == base and merged is not base
        assert all(merged[s] is not base[s] for s in base)


def test_flat_and_nested_of_the_same_key_in_one_override():
    merged = cfg.merge(cfg.load_preset("paper"), {"ball": {"radius_mm": 60.0}, "ball.post_restitution": 0.4})
    assert merged["ball"]["radius_mm"] == 60.0 and merged["ball"]["post_restitution"] == 0.4


@pytest.mark.parametrize(
    "overrides,name",
    [
        ({"ball.spin": 1.0}, "ball.spin"),
        ({"ball": {"spin": 1.0}}, "ball.spin"),
        ({"weather.rain": 1.0}, "weather"),
        ({"weather": {"rain": 1.0}}, "weather"),
        ({"radius_mm": 50.0}, "radius_mm"),
        ({"ball": 5.0}, "ball"),
    ],
)
def test_merge_refuses_unknown_keys_and_sections(overrides, name):
    with pytest.raises(ValueError) as error:
        cfg.merge(cfg.load_preset("paper"), overrides)
    assert name in str(error.value)


def test_resolve_order_preset_then_file_then_overrides(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(
        "# a run's config\n"
        "[ball]\n"
        "rolling_deceleration_mm_s2 = 450.0\n"
        "radius_mm = 55.0\n"
        "[catch]\n"
        'reward = "outcome"\n'
        "[keeper]\n"
        "max_forward_mm_s = 100.0\n",
        encoding="utf-8",
    )
    resolved = cfg.resolve("nao", path, {"ball.radius_mm": 60.0})
    nao = cfg.load_preset("nao")
    assert resolved["ball"]["rolling_deceleration_mm_s2"] == 450.0  # file over preset
    assert resolved["ball"]["radius_mm"] == 60.0  # overrides over file
    assert resolved["keeper"]["max_forward_mm_s"] == 100.0  # file over nao
    assert resolved["keeper"]["max_sideways_mm_s"] == nao["keeper"]["max_sideways_mm_s"]  # nao kept
    assert resolved["catch"]["reward"] == "outcome"
    assert resolved["ball"]["post_restitution"] == nao["ball"]["post_restitution"]
    # A string path works too, and no file gives the preset.
    assert cfg.resolve("nao", str(path), {"ball.radius_mm": 60.0}) == resolved
    assert cfg.resolve("nao") == nao
    assert cfg.resolve() == cfg.load_preset("paper")


def test_resolve_refuses_unknown_key_in_file_with_its_name(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text("[keeper]\nmax_forwad_mm_s = 100.0\n", encoding="utf-8")
    with pytest.raises(ValueError, match="keeper.max_forwad_mm_s"):
        cfg.resolve("paper", path)
    path.write_text("[keepers]\nmax_forward_mm_s = 100.0\n", encoding="utf-8")
    with pytest.raises(ValueError, match="keepers"):
        cfg.resolve("paper", path)
    path.write_text("seed = 3\n", encoding="utf-8")
    with pytest.raises(ValueError, match="seed"):
        cfg.resolve("paper", path)
    path.write_text("[ball]\nradius_mm = \n", encoding="utf-8")
    with pytest.raises(ValueError, match="TOML"):
        cfg.resolve("paper", path)
    with pytest.raises(ValueError, match="missing.toml"):
        cfg.resolve("paper", tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="is a directory"):
        cfg.load_toml(tmp_path)  # a directory is not a config file


def test_load_toml_reads_sections(tmp_path):
    path = tmp_path / "part.toml"
    path.write_text("[position]\nangle_factor_deg = 45.0\nball_rolling = true\n", encoding="utf-8")
    assert cfg.load_toml(path) == {"position": {"angle_factor_deg": 45.0, "ball_rolling": True}}


@pytest.mark.parametrize("preset", ["paper", "nao"])
def test_to_toml_round_trips_through_tomllib(preset, tmp_path):
    config = cfg.merge(
        cfg.load_preset(preset),
        {"catch.reward": "outcome", "position.ball_rolling": True, "position.velocity_levels": 7,
         "ball.radius_mm": 52.5, "catch.decision_period_s": 1.0 / 15.0},
    )
    text = cfg.to_toml(config)
    parsed = tomllib.loads(text)
    assert parsed == config
    # Types survive: ints stay ints, floats floats, booleans booleans, words strings.
    for section in config:
        for key, value in config[section].items():
            assert type(parsed[section][key]) is type(value), f"{section}.{key}"
    # The file resolves to the same config and the envs accept it.
    path = tmp_path / "config.toml"
    path.write_text(text, encoding="utf-8")
    assert cfg.resolve("paper", path) == config
    cfg.check(config, "catch")
    cfg.check(config, "position")


def test_to_toml_escapes_strings_and_refuses_other_types():
    text = cfg.to_toml({"catch": {"reward": 'pa"per\\x'}})
    assert tomllib.loads(text) == {"catch": {"reward": 'pa"per\\x'}}
    with pytest.raises(ValueError, match="ball.radius_mm .* cannot be written as TOML"):
        cfg.to_toml({"ball": {"radius_mm": [1, 2]}})
    # NumPy scalars (e.g. from a sweep) are written as the plain numbers they are.
    assert tomllib.loads(cfg.to_toml({"ball": {"radius_mm": np.float64(52.5)}})) == {"ball": {"radius_mm": 52.5}}


@pytest.mark.parametrize(
    "task,section,key,words",
    [
        ("catch", "catch", "reward", {"paper": 0, "outcome": 1}),
        ("catch", "catch", "observation_source", {"estimate": 0, "percept": 1, "true": 2}),
        ("position", "position", "observation_source", {"estimate": 0, "percept": 1, "true": 2}),
    ],
)
def test_enum_words_convert(task, section, key, words):
    for word, code in words.items():
        config = cfg.merge(cfg.load_preset("paper"), {f"{section}.{key}": word})
        core = cfg.to_core(config, task)
        assert core[section][key] == code
        assert config[section][key] == word  # the input is not changed
    # The core's integers are accepted as they are.
    config = cfg.merge(cfg.load_preset("paper"), {f"{section}.{key}": 1})
    assert cfg.to_core(config, task)[section][key] == 1


@pytest.mark.parametrize(
    "task,name,word",
    [("catch", "catch.reward", "win"), ("catch", "catch.observation_source", "oracle"),
     ("position", "position.observation_source", "Estimate")],
)
def test_unknown_enum_word_is_refused(task, name, word):
    config = cfg.merge(cfg.load_preset("paper"), {name: word})
    with pytest.raises(ValueError) as error:
        cfg.to_core(config, task)
    assert name in str(error.value) and word in str(error.value)


def test_to_core_converts_booleans_and_keeps_only_the_task():
    config = cfg.merge(cfg.load_preset("paper"), {"position.ball_rolling": True})
    core = cfg.to_core(config, "position")
    assert core["position"]["ball_rolling"] == 1 and type(core["position"]["ball_rolling"]) is int
    assert "catch" not in core
    assert "position" not in cfg.to_core(config, "catch")
    with pytest.raises(ValueError, match="task"):
        cfg.to_core(config, "dribble")


@pytest.mark.parametrize(
    "overrides,task,name",
    [
        ({"ball.rolling_deceleration_mm_s2": -300.0}, "catch", "ball.rolling_deceleration_mm_s2"),
        ({"ball.rolling_deceleration_mm_s2": -300.0}, "position", "ball.rolling_deceleration_mm_s2"),
        ({"ball.radius_mm": float("nan")}, "catch", "ball.radius_mm"),
        ({"catch.catching_threshold_mm": -1.0}, "catch", "catch.catching_threshold_mm"),
        ({"position.velocity_levels": 0}, "position", "position.velocity_levels"),
        ({"position.vtheta_max_deg_s": -30.0}, "position", "position.vtheta_max_deg_s"),
        ({"keeper.stand_half_width_mm": 500.0}, "position", "keeper.block_half_width_mm"),
        ({"perception.percept_noise_scale": -1.0}, "catch", "perception.percept_noise_scale"),
    ],
)
def test_check_refuses_out_of_range_values_naming_them(overrides, task, name):
    config = cfg.merge(cfg.load_preset("paper"), overrides)
    with pytest.raises(ValueError) as error:
        cfg.check(config, task)
    assert name in str(error.value)


def test_schema_rows_contain_the_paper_values():
    schema = cfg.schema()
    paper = cfg.load_preset("paper")
    for section, rows in schema.items():
        for key, default, low, high, doc in rows:
            assert low <= high, f"{section}.{key}"
            assert isinstance(doc, str) and doc, f"{section}.{key} has no doc"
            value = paper[section][key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                assert low <= value <= high, f"{section}.{key} = {value} outside [{low}, {high}]"
