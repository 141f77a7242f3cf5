"""Controllers: clamping, zero action equals the baseline, IK failures hold the last targets."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import FailingBackend

from quadctl.controller import AdaptiveController, BaselineController
from quadctl.errors import ActionError, ConfigError
from quadctl.gait import GaitParams, GaitRanges
from quadctl.ik import IKConfig


def test_parameter_deltas_accumulate_and_clamp_to_ranges(robot):
    c = AdaptiveController(robot)
    ranges = GaitRanges()
    c.apply_action(np.array([0.01, 0.01, -0.05, 0.0]), None)
    assert c.params.step_height == pytest.approx(GaitParams().step_height + 0.01)
    assert c.params.cycle_time == pytest.approx(GaitParams().cycle_time - 0.05)
    for _ in range(200):
        c.apply_action(np.array([1.0, 1.0, -1.0, -1.0]), None)
    assert c.params.step_height == ranges.step_height.max
    assert c.params.step_length == ranges.step_length.max
    assert c.params.cycle_time == ranges.cycle_time.min
    assert c.params.body_height == ranges.body_height.min
    c.reset()
    assert c.params == GaitParams()


def test_residuals_are_clamped_to_residual_scale(robot):
    c = AdaptiveController(robot, residual_scale=0.01)
    r = np.array([[0.05, -0.05, 0.002]] * 4)
    c.apply_action(None, r)
    np.testing.assert_allclose(c.residuals, [[0.01, -0.01, 0.002]] * 4)
    out = c.step(0.02)
    base = BaselineController(robot).step(0.02)
    np.testing.assert_allclose(out.p_feet_target - base.p_feet_target, c.residuals, atol=1e-12)


def test_adaptive_with_zero_action_equals_baseline(robot):
    base = BaselineController(robot)
    adapt = AdaptiveController(robot)
    rng = np.random.default_rng(0)
    for _ in range(100):
        rpy = rng.normal(scale=0.05, size=3)
        adapt.apply_action(np.zeros(4), np.zeros((4, 3)))
        a, b = adapt.step(0.02, rpy), base.step(0.02, rpy)
        np.testing.assert_array_equal(a.q_target, b.q_target)
        np.testing.assert_array_equal(a.p_feet_target, b.p_feet_target)


def test_bad_actions_raise(robot):
    c = AdaptiveController(robot)
    with pytest.raises(ActionError, match="param_deltas"):
        c.apply_action(np.array([np.nan, 0, 0, 0]), None)
    with pytest.raises(ActionError, match="residuals"):
        c.apply_action(None, np.zeros(12))
    with pytest.raises(ActionError, match="body_rpy"):
        c.step(0.02, np.array([0.0, np.inf, 0.0]))
    with pytest.raises(ConfigError, match="dt"):
        c.step(0.0)


def test_params_outside_ranges_are_rejected(robot):
    with pytest.raises(ConfigError, match="step_length"):
        BaselineController(robot, params=GaitParams(step_length=0.5))


def test_attitude_levelling_rotates_targets_into_the_body_frame(robot):
    c = BaselineController(robot, attitude_gain=1.0, heading_gain=0.0)
    level = BaselineController(robot, attitude_gain=1.0, heading_gain=0.0)
    pitch = 0.1
    tilted = c.step(0.02, np.array([0.0, pitch, 0.0])).p_feet_target
    flat = level.step(0.02, np.zeros(3)).p_feet_target
    rot = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    np.testing.assert_allclose(tilted @ rot.T, flat, atol=1e-12)  # R p_body = p_level


def test_heading_hold_lengthens_the_outer_side(robot):
    c = BaselineController(robot, heading_gain=0.15, max_stride_delta=0.02)
    c.step(0.02, np.zeros(3))  # holds heading 0
    yawed = np.array([0.0, 0.0, 0.05])  # turned left: left legs must stride longer
    c.gait.reset(0.0)
    out = c.step(1e-9, yawed)
    # At the start of stance the foot is at +stroke/2: the left front foot (FL) reaches further.
    assert out.p_feet_target[0, 0] - c.gait.p_neutral[0, 0] > out.p_feet_target[3, 0] - c.gait.p_neutral[3, 0]


def test_ik_failure_holds_last_good_targets(robot):
    c = BaselineController(robot, ik_config=IKConfig(closed_form=False))  # every QP reaches the backend
    good = c.step(0.02).q_target
    c.ik.backend = FailingBackend()
    c.ik.reset()  # force a real solve from the nominal pose
    out = c.step(0.02)
    assert out.ik_failed
    np.testing.assert_array_equal(out.q_target, good)
    assert c.ik_failures == 1
