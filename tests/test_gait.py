"""Trot gait generator: swing curve, stance stroke, phase relations."""

from __future__ import annotations

import numpy as np
import pytest

from quadctl.errors import ConfigError
from quadctl.gait import GaitParams, GaitRanges, ParamRange, TrotGait, bezier5, foot_offset

PARAMS = GaitParams(step_height=0.045, step_length=0.07, cycle_time=0.36, body_height=0.16)


def _swing(s):
    return foot_offset(PARAMS.duty_factor + s * (1 - PARAMS.duty_factor), PARAMS)


def test_swing_height_is_zero_at_lift_off_and_touch_down_and_peaks_at_step_height():
    assert _swing(0.0)[0][2] == pytest.approx(0.0, abs=1e-15)
    assert _swing(1.0 - 1e-12)[0][2] == pytest.approx(0.0, abs=1e-9)
    s = np.linspace(0, 1, 2001)
    z = np.array([bezier5(np.array([0, 0, 1.6, 1.6, 0, 0]) * PARAMS.step_height, v) for v in s])
    assert z.max() == pytest.approx(PARAMS.step_height, rel=1e-12)
    assert s[z.argmax()] == pytest.approx(0.5, abs=1e-3)


def test_swing_starts_and_ends_with_zero_vertical_velocity():
    h = 1e-6
    for s0 in (0.0, 1.0 - h):
        dz = (_swing(s0 + h)[0][2] - _swing(s0)[0][2]) / h
        assert abs(dz) < 1e-6


def test_stance_stroke_length_equals_step_length_and_is_straight():
    duty = PARAMS.duty_factor
    start = foot_offset(0.0, PARAMS)[0]
    end = foot_offset(duty - 1e-12, PARAMS)[0]
    assert start[0] - end[0] == pytest.approx(PARAMS.step_length, rel=1e-9)
    mid = foot_offset(0.5 * duty, PARAMS)[0]
    np.testing.assert_allclose(mid, 0.5 * (start + end), atol=1e-12)  # constant speed, straight line
    assert start[2] == end[2] == 0.0
    # Swing carries the foot from the stroke's end back to its start.
    np.testing.assert_allclose(_swing(0.0)[0][0], end[0], atol=1e-9)
    np.testing.assert_allclose(_swing(1.0)[0][0], start[0], atol=1e-9)


def test_diagonal_pairs_in_phase_and_pairs_in_anti_phase(robot):
    gait = TrotGait(robot)
    for _ in range(50):
        gait.advance(0.013, PARAMS)
        state = gait.foot_targets(PARAMS)
        fl, fr, rl, rr = state.leg_phase
        assert fl == pytest.approx(rr) and fr == pytest.approx(rl)
        assert (fl - fr) % 1.0 == pytest.approx(0.5)
        assert state.swing[0] == state.swing[3] and state.swing[1] == state.swing[2]
        assert state.swing[0] != state.swing[1]


def test_targets_are_relative_to_the_hip_at_body_height(robot):
    gait = TrotGait(robot)
    state = gait.foot_targets(PARAMS)
    for k, leg in enumerate(robot.legs):
        assert state.p_feet[k, 1] == pytest.approx(leg.p_hip_in_body[1] + leg.hip_offset[1])
    stance = ~state.swing
    np.testing.assert_allclose(state.p_feet[stance, 2], -PARAMS.body_height)


def test_vectorised_targets_equal_single_leg_offsets(robot):
    gait = TrotGait(robot)
    delta = np.array([0.01, -0.01, 0.005, 0.0])
    for phase in np.linspace(0, 1, 37)[:-1]:
        gait.reset(phase)
        state = gait.foot_targets(PARAMS, delta)
        for k in range(4):
            offset = foot_offset(float(state.leg_phase[k]), PARAMS, float(delta[k]))[0]
            expected = gait.p_neutral[k] + offset + [0, 0, -PARAMS.body_height]
            np.testing.assert_allclose(state.p_feet[k], expected, atol=1e-12)


def test_one_cycle_returns_to_the_same_phase(robot):
    gait = TrotGait(robot)
    n = 40
    for _ in range(n):
        gait.advance(PARAMS.cycle_time / n, PARAMS)
    assert min(gait.phase, 1 - gait.phase) < 1e-9


def test_nominal_speed():
    assert PARAMS.nominal_speed() == pytest.approx(0.07 / 0.18)


def test_params_validation_and_round_trip():
    with pytest.raises(ConfigError, match="cycle_time"):
        GaitParams(cycle_time=0.0)
    with pytest.raises(ConfigError, match="step_height"):
        GaitParams(step_height=float("nan"))
    with pytest.raises(ConfigError, match=r"unknown_key.*one of"):
        GaitParams.from_dict({"unknown_key": 1.0})
    assert GaitParams.from_dict(PARAMS.to_dict()) == PARAMS
    assert GaitParams.from_array(PARAMS.as_array()) == PARAMS
    with pytest.raises(ConfigError, match="default"):
        ParamRange(0.0, 1.0, 2.0)
    assert GaitRanges().defaults() == GaitParams()
