"""`splkeeper export` and the robot-side C++ runtime: exported policies (files and compiled-in
headers) decide exactly as Python's greedy `act` on 100,000 observations per task, and bad files
are refused with a status naming what is wrong."""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest

from splkeeper import SarsaLambda
from splkeeper.cli import main
from splkeeper.deploy import POLICY_FORMAT_VERSION, PolicyRuntime, export_run, policy_status
from splkeeper.experiments import runs

REPO = Path(__file__).resolve().parents[1]
OBSERVATIONS = 100_000
# task, agent, episodes: small trainings, enough that the greedy policies use every action axis.
RUNS = {
    "catch": ("catch", "sarsa", 300),
    "position": ("position", "sarsa", 60),
    "position_decentralized": ("position", "sarsa_decentralized", 60),
}


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for key, (task, agent, episodes) in RUNS.items():
        code = main(["train", task, "--agent", agent, "--episodes", str(episodes), "--seeds", "2", "--threads", "1",
                     "--no-eval", "--no-plot", "--quiet", "--runs-dir", str(root), "--name", key])
        assert code == 0
        out[key] = root / key
    return out


def observations(agent: SarsaLambda, seed: int) -> np.ndarray:
    """Observations over the env's bounds, a tenth of them beyond (to the clip), float32 as the envs give."""
    rng = np.random.default_rng(seed)
    spec = {"catch": ((0, 0, 0, 0), (2750, 2750, 1500, 1500)), "position": ((-90, -120, -120, 0, 0), (90, 120, 120, 1500, 1500))}
    low, high = (np.asarray(v, dtype=np.float64) for v in spec["catch" if agent.observation_space.shape[0] == 4 else "position"])
    margin = np.where(rng.random((OBSERVATIONS, low.size)) < 0.1, 0.2 * (high - low), 0.0)
    return rng.uniform(low - margin, high + margin).astype(np.float32)


def python_actions(agent: SarsaLambda, obs: np.ndarray) -> np.ndarray:
    """Python's greedy act of every row: the catching decision, or the (vx, vy, vtheta) levels."""
    return np.array([np.atleast_1d(agent.act(o)) for o in obs], dtype=np.int64)


def runtime_levels(runtime: PolicyRuntime, agent: SarsaLambda, actions: np.ndarray) -> np.ndarray:
    """Runtime decisions as Python's act gives them: a joint index of a MultiDiscrete agent is
    split into levels (Vx major); a Discrete agent's index and per-axis levels stay as they are."""
    if agent.action_type == "multidiscrete" and not agent.decentralized:
        return np.stack(np.unravel_index(actions[:, 0], agent.action_levels), axis=1)
    return actions.astype(np.int64)


@pytest.mark.parametrize("key", list(RUNS))
def test_exported_file_decides_as_python_act_on_100k_observations(trained, tmp_path, key):
    [out] = export_run(trained[key], seed=1, out=tmp_path / f"{key}.splkpol")
    agent = SarsaLambda.load(runs.agent_path(trained[key], 1))
    runtime = PolicyRuntime(out.read_bytes())
    obs = observations(agent, seed=len(key))
    expected = python_actions(agent, obs)
    got = runtime_levels(runtime, agent, runtime.decide(obs))
    np.testing.assert_array_equal(got, expected)
    # The policies are not constant: every action axis takes more than one value.
    assert all(np.unique(expected[:, k]).size > 1 for k in range(expected.shape[1]))


def compiler() -> str:
    for name in (os.environ.get("CXX"), "c++", "g++", "clang++"):
        if name and shutil.which(name):
            return name
    pytest.skip("no C++ compiler on PATH (install g++; .ci/run does)")


@pytest.mark.parametrize("key", list(RUNS))
def test_exported_header_compiles_and_decides_as_python_act(trained, tmp_path, key):
    [header] = export_run(trained[key], seed=0, out=tmp_path / f"{key}_policy.hpp", format="header", name=f"{key}_policy")
    binary = tmp_path / "policy_main"
    subprocess.run(
        [compiler(), "-std=c++17", "-O1", "-ffp-contract=off", "-I", str(REPO / "cpp" / "include"),
         f'-DSPLKEEPER_POLICY_HEADER="{header}"', f"-DSPLKEEPER_POLICY_NAMESPACE={key}_policy",
         str(REPO / "examples" / "policy_main" / "main.cpp"), "-o", str(binary)],
        check=True, capture_output=True, text=True, timeout=600,
    )
    agent = SarsaLambda.load(runs.agent_path(trained[key], 0))
    obs = observations(agent, seed=10 + len(key))
    result = subprocess.run([str(binary)], input=obs.tobytes(), capture_output=True, check=True, timeout=120)
    width = 3 if key == "position_decentralized" else 1
    actions = np.frombuffer(result.stdout, dtype=np.int32).reshape(-1, width)
    runtime = PolicyRuntime(export_run(trained[key], seed=0, out=tmp_path / "same.splkpol")[0].read_bytes())
    np.testing.assert_array_equal(runtime_levels(runtime, agent, actions), python_actions(agent, obs))


def test_policy_file_is_versioned_and_checksummed_like_agent_files(trained, tmp_path):
    data = export_run(trained["catch"], out=tmp_path / "c.splkpol")[0].read_bytes()
    assert data[:8] == b"SPLKPOLI"
    assert struct.unpack_from("<I", data, 8)[0] == POLICY_FORMAT_VERSION
    assert struct.unpack_from("<Q", data, 12)[0] == len(data)
    assert struct.unpack_from("<I", data, len(data) - 4)[0] == zlib.crc32(data[:-4])
    assert policy_status(data) == ("ok", "", "")


def resealed(data: bytes) -> bytes:
    """`data` with its CRC-32 recomputed (zlib's), so that only an edited field is wrong."""
    return data[:-4] + struct.pack("<I", zlib.crc32(data[:-4]))


def test_bad_policy_files_are_refused_naming_what_is_wrong(trained, tmp_path):
    data = export_run(trained["position_decentralized"], out=tmp_path / "p.splkpol")[0].read_bytes()
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0x01
    version = bytearray(data)
    version[8:12] = struct.pack("<I", POLICY_FORMAT_VERSION + 1)
    levels = bytearray(data)
    # velocity_levels: after the prefix (20 bytes), 4 uint32 and 12 doubles.
    levels[20 + 16 + 96 : 20 + 16 + 96 + 4] = struct.pack("<I", 1)
    cases = {
        "truncated": (data[: len(data) // 3], "truncated", "file_bytes"),
        "empty": (b"", "truncated", "file_bytes"),
        "corrupt": (bytes(flipped), "bad_checksum", "crc32"),
        "version": (resealed(bytes(version)), "wrong_version", "format_version"),
        "oversized": (data + b"\0" * 64, "oversized", "file_bytes"),
        "magic": (b"SPLKAGNT" + data[8:], "bad_magic", "magic"),
        "levels": (resealed(bytes(levels)), "bad_value", "velocity_levels"),
    }
    for name, (bad, status, field) in cases.items():
        got_status, got_field, message = policy_status(bad)
        assert (got_status, got_field) == (status, field), name
        assert field in message, name
        with pytest.raises(ValueError, match=field.replace("[", r"\[")):
            PolicyRuntime(bad)


def test_export_command_writes_the_file_and_refuses_bad_arguments(trained, tmp_path, capsys):
    out = tmp_path / "k.splkpol"
    assert main(["export", str(trained["catch"]), "--seed", "1", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert policy_status(out.read_bytes())[0] == "ok"
    assert main(["export", str(trained["catch"]), "--seed", "7", "--out", str(out)]) == 2
    assert "--seed 7" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["export", str(trained["catch"]), "--format", "header", "--name", "1bad", "--out", str(out)]) == 2
    assert "C++ identifier" in capsys.readouterr().err


def test_fuzz_seed_corpus_holds_valid_policies_of_this_format():
    """The loader's fuzz corpus (cpp/fuzz/make_corpus.cpp) must be regenerated when the format changes."""
    corpus = sorted((REPO / "cpp" / "fuzz" / "corpus" / "policy_loader").iterdir())
    assert len(corpus) >= 4
    for path in corpus:
        assert policy_status(path.read_bytes()) == ("ok", "", ""), path.name


# the joined keeper -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def keeper_run(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("keeper")
    assert main(["train", "keeper", "--episodes", "400", "--seeds", "1", "--threads", "1", "--no-eval", "--no-plot",
                 "--quiet", "--runs-dir", str(root), "--name", "keeper"]) == 0
    return root / "keeper"


def test_the_keeper_runtime_plays_as_the_native_learned_keeper_every_frame(keeper_run, tmp_path):
    from splkeeper.deploy import KeeperRuntime, keeper_paths
    from splkeeper.experiments.evaluate import load_weights
    from splkeeper.experiments.render_run import keeper_actor
    from splkeeper.experiments.train import env_for

    written = export_run(keeper_run, out=tmp_path / "keeper.splkpol")
    assert written == list(keeper_paths(tmp_path / "keeper.splkpol"))
    assert [p.name for p in written] == ["keeper.positioning.splkpol", "keeper.catching.splkpol"]
    assert [PolicyRuntime(p.read_bytes()).task for p in written] == ["position", "keeper_catch"]
    runtime = KeeperRuntime(*(p.read_bytes() for p in written))
    info, config = runs.read_json(keeper_run / runs.RUN_FILE), runs.read_config(keeper_run)
    assert runtime.walk_hold == round(config["keeper_task"]["positioning_period_s"] / config["keeper_task"]["decision_period_s"])
    env = env_for("keeper", config, action_type="multidiscrete")
    native = keeper_actor(env, info["agent"], config, info["settings"], load_weights(keeper_run, 1)[0])
    decisions = motions = 0
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        runtime.restart()
        done = False
        while not done:
            got = runtime.decide(obs)
            expected = native(obs)
            assert list(got) == expected.tolist(), (seed, decisions)
            decisions, motions = decisions + 1, motions + (got[3] != 0)
            obs, _, terminated, truncated, _ = env.step(expected)
            done = terminated or truncated
    assert decisions > 1000 and motions > 0


def test_a_keeper_exports_as_one_header_with_both_policies_and_bad_pairs_are_refused(keeper_run, tmp_path):
    from splkeeper.deploy import KeeperRuntime

    [header] = export_run(keeper_run, out=tmp_path / "keeper_policy.hpp", format="header", name="goalie")
    text = header.read_text()
    assert "namespace goalie_positioning {" in text and "namespace goalie_catching {" in text
    positioning, catching = (p.read_bytes() for p in export_run(keeper_run, out=tmp_path / "k.splkpol"))
    with pytest.raises(ValueError, match="positioning: .*task"):
        KeeperRuntime(catching, positioning)
    with pytest.raises(ValueError, match="catching: .*truncated"):
        KeeperRuntime(positioning, catching[:-9])
