"""The presets against B-Human's code release and DOMAIN.md, recomputed independently.

Each figure here is worked out from the source (the keyframe durations of
``keyframeMotionEngine.cfg``, the formulas of DOMAIN.md) and compared with what the core does
under the preset, so a preset value that drifts from its source fails here.
"""

from __future__ import annotations

import math

import pytest

from splkeeper import _core, config


def _phase_ends(preset: str, motion: str) -> list[tuple[str, float]]:
    rows = {m["name"]: m for m in _core.motion_table(config.to_core(config.load_preset(preset), "catch"))}
    t, ends = 0.0, []
    for phase in rows[motion]["phases"]:
        t += phase["duration_s"]
        ends.append((phase["name"], t))
    return ends


def test_nao_genuflect_follows_bhumans_keyframes():
    # genuflectFromStand 48 + 35 ms, genuflect 1 + 152 + 200 ms, held until 2 s after the request
    # (InterceptBall), recoverGenuflect 250 ms, fromSitting 400+300+100+300+300+200+500 ms.
    spread = (48 + 35 + 1 + 152 + 200) / 1000
    closed = 2.0 + 0.250
    upright = closed + (400 + 300 + 100 + 300 + 300 + 200 + 500) / 1000
    ends = [t for _, t in _phase_ends("nao", "genuflect")]
    assert ends[1] == pytest.approx(spread, abs=1e-9)
    assert ends[2] == pytest.approx(2.0, abs=1e-9)
    assert ends[3] == pytest.approx(closed, abs=1e-9)
    assert ends[4] == pytest.approx(upright, abs=1e-9)
    assert upright == pytest.approx(4.35, abs=1e-9)


def test_paper_genuflect_keeps_the_papers_two_seconds():
    assert [n for n, _ in _phase_ends("paper", "genuflect")] == ["blocking", "down", "getting_up"]
    assert _phase_ends("paper", "genuflect")[-1][1] == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize("preset", ["paper", "nao"])
def test_jumps_reach_600_mm_to_their_side_at_half_a_second(preset):
    rows = {m["name"]: m for m in _core.motion_table(config.to_core(config.load_preset(preset), "catch"))}
    for name, sign in (("jump_left", 1.0), ("jump_right", -1.0)):
        ends = _phase_ends(preset, name)
        assert ends[1][1] == pytest.approx(0.5, abs=1e-12)  # SimulatedRobot2D moves the body at 0.5 s
        assert ends[2][1] == pytest.approx(3.0, abs=1e-12)  # and ends the dive at 3 s
        lying = rows[name]["phases"][1]["end"]
        far = lying["lateral_offset_mm"] + sign * lying["half_width_mm"]
        assert far == pytest.approx(sign * 600.0)  # behaviorParameters.cfg jumpRadius
        assert math.copysign(1.0, lying["lateral_offset_mm"]) == sign


def test_the_fidelity_sheet_is_generated_from_the_presets():
    from pathlib import Path

    from splkeeper.fidelity import fidelity_markdown

    docs = Path(__file__).resolve().parents[1] / "docs" / "fidelity.md"
    assert docs.read_text(encoding="utf-8") == fidelity_markdown(), (
        "docs/fidelity.md is stale; regenerate it with: python -c \"from splkeeper.fidelity import "
        "fidelity_markdown; print(fidelity_markdown(), end='')\" > docs/fidelity.md")


def test_every_physical_key_has_a_source():
    from splkeeper.fidelity import PHYSICAL_SECTIONS, source_of

    for section in PHYSICAL_SECTIONS:
        for key, *_ in config.schema()[section]:
            source, tests = source_of(f"{section}.{key}")
            assert source and tests
