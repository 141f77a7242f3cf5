"""Controllers: clamping, zero action equals the baseline, IK failures hold the last targets;
commands (validation, ramp, twist-following stance, heading, stroke correction), patterns, and
the bitwise-unchanged behaviour without a command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import FailingBackend

from quadctl.commands import BodyCommand, CommandConfig, CommandError, CommandRanges, twist_flow
from quadctl.controller import AdaptiveController, BaselineController
from quadctl.errors import ActionError, ConfigError
from quadctl.gait import GAIT_PATTERNS, GaitParams, GaitRanges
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


def test_parameter_offsets_replace_each_other_and_clamp_to_ranges(robot):
    """param_action="offset": the parameters are the nominal ones plus the last offsets, clamped;
    repeating an offset changes nothing (the same entries as deltas would walk to the limits)."""
    nominal = GaitParams(step_length=0.09, cycle_time=0.3)
    c = AdaptiveController(robot, params=nominal, param_action="offset")
    ranges = GaitRanges()
    offsets = [0.01, -0.02, 0.05, -0.01]
    for _ in range(50):
        c.apply_action(np.array(offsets), None)
    n = nominal
    expected = [n.step_height + 0.01, n.step_length - 0.02, n.cycle_time + 0.05, n.body_height - 0.01]
    assert c.params.as_array().tolist() == expected  # bitwise: one sum each, no accumulation
    c.apply_action(np.array([1.0, -1.0, 1.0, -1.0]), None)
    assert (c.params.step_height, c.params.step_length) == (ranges.step_height.max, ranges.step_length.min)
    assert (c.params.cycle_time, c.params.body_height) == (ranges.cycle_time.max, ranges.body_height.min)
    c.apply_action(np.zeros(4), None)
    assert c.params == nominal
    with pytest.raises(ConfigError, match=r"param_action.*'delta', 'offset'"):
        AdaptiveController(robot, param_action="absolute")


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


# ---------------------------------------------------------------------------- commands

#: q_target and foot targets of the seeded 300-tick run below, written by the code before commands
#: existed (commit 925d7f5; np.savez_compressed, read without pickle). Foot targets are compared
#: bitwise; joint targets to 1e-9 rad: the IK's floating-point kernels differ across CPUs in the
#: last bits (SHA-256 of the adaptive q_target: 7d20a050... on the machine that first recorded it,
#: 38edce4e... on an AMD EPYC, where 925d7f5 and this code give the same bytes).
NO_COMMAND_REFERENCE = Path(__file__).parent / "data" / "no_command_reference.npz"


def _no_command_run(controller) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(2026)
    q, p = [], []
    for t in range(300):
        rpy = np.array([rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.1)])
        if isinstance(controller, AdaptiveController):
            deltas = rng.uniform(-1, 1, 4) * np.array([0.002, 0.004, 0.01, 0.002])
            controller.apply_action(deltas, rng.uniform(-0.01, 0.01, 12).tolist())
        out = controller.step(0.02, None if t % 7 == 3 else rpy)
        q.append(np.array(out.q_target, dtype=np.float64))
        p.append(np.array(out.p_feet_target, dtype=np.float64))
    return np.array(q), np.array(p)


def _assert_before_commands(run: tuple[np.ndarray, np.ndarray], kind: str) -> None:
    with np.load(NO_COMMAND_REFERENCE, allow_pickle=False) as ref:
        np.testing.assert_array_equal(run[1], ref[f"{kind}_p"])
        np.testing.assert_allclose(run[0], ref[f"{kind}_q"], rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("kind", ["baseline", "adaptive"])
def test_no_command_is_the_code_before_commands(robot, kind):
    """With no command ever set, a seeded 300-tick run (tilt, heading, open-loop ticks, random
    actions) gives the foot targets (bitwise) and joint targets (to 1e-9 rad) the code gave before
    commands existed; a body_velocity given without a command changes nothing."""
    make = BaselineController if kind == "baseline" else AdaptiveController
    _assert_before_commands(_no_command_run(make(robot)), kind)
    _assert_before_commands(_no_command_run(make(robot, params=GaitParams(pattern="trot", duty_factor=0.5))), kind)
    c = make(robot)
    assert c.command is None
    c.set_command(0.3, 0.0, 0.0)
    c.clear_command()
    c.reset()
    _assert_before_commands(_no_command_run(c), kind)
    a, b = make(robot), make(robot)
    for t in range(20):
        assert_equal_outputs(a.step(0.02, np.zeros(3)), b.step(0.02, np.zeros(3), body_velocity=np.full(3, 0.1 * t)))


def assert_equal_outputs(a, b):
    np.testing.assert_array_equal(a.q_target, b.q_target)
    np.testing.assert_array_equal(a.p_feet_target, b.p_feet_target)
    np.testing.assert_array_equal(a.swing, b.swing)


@pytest.mark.parametrize(
    ("args", "component", "allowed"),
    [
        ((1.3, 0.0, 0.0), "vx", r"\[-0.5, 1.2\] m/s"),
        ((-0.6, 0.0, 0.0), "vx", r"\[-0.5, 1.2\] m/s"),
        ((0.0, 0.41, 0.0), "vy", r"\[-0.4, 0.4\] m/s"),
        ((0.0, -0.5, 0.0), "vy", r"\[-0.4, 0.4\] m/s"),
        ((0.0, 0.0, 1.6), "yaw_rate", r"\[-1.5, 1.5\] rad/s"),
        ((0.0, 0.0, -2.0), "yaw_rate", r"\[-1.5, 1.5\] rad/s"),
        ((float("nan"), 0.0, 0.0), "vx", r"\[-0.5, 1.2\] m/s"),
        ((0.0, float("inf"), 0.0), "vy", r"\[-0.4, 0.4\] m/s"),
        ((True, 0.0, 0.0), "vx", r"\[-0.5, 1.2\] m/s"),
        ((0.0, 0.0, False), "yaw_rate", r"\[-1.5, 1.5\] rad/s"),
        (("0.5", 0.0, 0.0), "vx", r"\[-0.5, 1.2\] m/s"),
        ((0.0, None, 0.0), "vy", r"\[-0.4, 0.4\] m/s"),
        ((0.0, 0.0, np.array([0.1])), "yaw_rate", r"\[-1.5, 1.5\] rad/s"),
    ],
)
def test_bad_commands_raise_naming_the_component_and_range(robot, args, component, allowed):
    for c in (BaselineController(robot), AdaptiveController(robot)):
        c.set_command(0.2, 0.1, -0.3)
        with pytest.raises(CommandError, match=rf"command {component} = .*allowed: .*{allowed}") as info:
            c.set_command(*args)
        assert isinstance(info.value, ActionError) and info.value.component == component
        assert c.command == (0.2, 0.1, -0.3)  # unchanged


def test_commands_at_the_range_ends_and_numpy_scalars_are_accepted(robot):
    c = BaselineController(robot)
    c.set_command(np.float64(1.2), -0.4, np.float32(1.5))
    assert c.command == BodyCommand(1.2, -0.4, 1.5)
    c.set_command(-0.5, 0.4, -1.5)
    c.set_command(0, -0.0, 0)
    assert c.command.is_zero and all(type(v) is float for v in c.command)
    narrow = BaselineController(robot, command_ranges=CommandRanges(vx=(-0.1, 0.1)))
    with pytest.raises(CommandError, match=r"vx .*\[-0.1, 0.1\]"):
        narrow.set_command(0.2, 0.0, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"vx": (0.5, 0.2)}, "vx"),
        ({"vx": (0.1, 1.0)}, "vx"),  # must contain zero
        ({"vy": (-0.4, float("nan"))}, "vy"),
        ({"vy": (-0.4,)}, "vy"),
        ({"yaw_rate": (True, 1.0)}, "yaw_rate"),
        ({"yaw_rate": "1.5"}, "yaw_rate"),
    ],
)
def test_bad_command_ranges_raise_config_error(kwargs, field):
    with pytest.raises(ConfigError, match=rf"CommandRanges\.{field}"):
        CommandRanges(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"raibert_gain": -0.01}, "raibert_gain"),
        ({"raibert_gain": True}, "raibert_gain"),
        ({"max_offset": 0.0}, "max_offset"),
        ({"idle": "sit"}, "idle"),
        ({"max_acceleration": float("inf")}, "max_acceleration"),
        ({"max_yaw_acceleration": -1.0}, "max_yaw_acceleration"),
    ],
)
def test_bad_command_config_raises_config_error(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        CommandConfig(**kwargs)


def test_a_command_config_that_is_not_one_is_refused(robot):
    with pytest.raises(ConfigError, match="command_config"):
        BaselineController(robot, command_config={"raibert_gain": 0.03})


def test_body_velocity_is_checked_under_a_command(robot):
    c = BaselineController(robot)
    c.set_command(0.3, 0.0, 0.0)
    for bad in (np.array([0.1, np.nan, 0.0]), [0.1, 0.2], "abc"):
        with pytest.raises(ActionError, match="body_velocity"):
            c.step(0.02, None, bad)
    c.step(0.02, None, [0.1, 0.0, 0.0])


def test_command_ramps_and_stance_feet_follow_it(robot):
    """The followed command reaches the set one at max_acceleration; the stance feet of the
    controller's targets (no levelling, no heading hold) move with the followed twist."""
    cfg = CommandConfig(max_acceleration=2.0, max_yaw_acceleration=5.0)
    c = BaselineController(robot, attitude_gain=0.0, command_config=cfg)
    c.set_command(0.5, -0.2, 1.0)
    dt = 0.02
    previous = None
    for k in range(1, 30):
        out = c.step(dt)
        f = c.followed_command
        assert f.vx == pytest.approx(min(0.04 * k, 0.5)) and f.vy == pytest.approx(max(-0.04 * k, -0.2))
        assert f.yaw_rate == pytest.approx(min(0.1 * k, 1.0))
        if previous is not None:
            both = ~out.swing & ~previous.swing
            flow = twist_flow(dt, *f)
            p0 = previous.p_feet_target
            x = flow.c * p0[:, 0] + flow.s * p0[:, 1] + flow.tx
            y = -flow.s * p0[:, 0] + flow.c * p0[:, 1] + flow.ty
            np.testing.assert_allclose(out.p_feet_target[both, 0], x[both], atol=1e-15)
            np.testing.assert_allclose(out.p_feet_target[both, 1], y[both], atol=1e-15)
        previous = out
    assert c.followed_command == c.command  # reached exactly, not to within rounding


def test_heading_hold_advances_with_the_commanded_yaw_rate(robot):
    """A body that turns exactly as commanded gets no heading correction: the targets equal those
    of a controller given no yaw at all; a body that does not turn gets the correcting stroke."""
    rate, dt = 0.8, 0.02
    cfg = CommandConfig(max_yaw_acceleration=None)
    tracking = BaselineController(robot, attitude_gain=0.0, command_config=cfg)
    reference = BaselineController(robot, attitude_gain=0.0, heading_gain=0.0, command_config=cfg)
    stuck = BaselineController(robot, attitude_gain=0.0, command_config=cfg)
    for c in (tracking, reference, stuck):
        c.set_command(0.0, 0.0, rate)
    yaw = 0.3
    right = np.array([False, True, False, True])  # FL, FR, RL, RR
    previous = None
    compared = 0
    for _ in range(40):
        a = tracking.step(dt, np.array([0.0, 0.0, yaw]))
        b = reference.step(dt, np.array([0.0, 0.0, 0.3]))
        d = stuck.step(dt, np.array([0.0, 0.0, 0.3]))
        np.testing.assert_allclose(a.p_feet_target, b.p_feet_target, atol=1e-12)
        yaw = (yaw + rate * dt + np.pi) % (2 * np.pi) - np.pi
        # The stuck body lags the held heading (a left turn is due): over a tick in stance, the
        # right feet sweep back faster than without the correction and the left feet slower.
        offset = d.p_feet_target[:, 0] - b.p_feet_target[:, 0]
        if previous is not None:
            stance = ~d.swing & ~previous[1]
            sweep = offset - previous[0]
            assert (sweep[stance & right] < 0).all() and (sweep[stance & ~right] > 0).all()
            compared += int(stance.sum())
        previous = offset, d.swing.copy()
    assert compared > 50  # stance ticks of every leg


def test_step_length_is_an_additive_stroke_correction_under_a_command(robot):
    """At the nominal step length the stroke is the commanded one; a +2 cm step-length delta adds
    2 cm of stroke per stance: 1 cm further ahead at touch-down, 2 cm / T_stance faster backwards."""
    cfg = CommandConfig(max_acceleration=None)
    base = AdaptiveController(robot, attitude_gain=0.0, command_config=cfg)
    longer = AdaptiveController(robot, attitude_gain=0.0, command_config=cfg)
    longer.apply_action(np.array([0.0, 0.02, 0.0, 0.0]), None)
    assert longer.params.step_length == pytest.approx(0.08)
    for c in (base, longer):
        c.set_command(0.4, 0.0, 0.0)
    dt = 0.02
    t_stance = 0.5 * 0.4
    prev_a = prev_b = None
    for _ in range(40):
        a, b = base.step(dt), longer.step(dt)
        if prev_a is not None:
            stance = ~a.swing & ~prev_a.swing
            np.testing.assert_allclose(
                a.p_feet_target[stance, 0] - prev_a.p_feet_target[stance, 0], -0.4 * dt, atol=1e-12
            )
            np.testing.assert_allclose(
                b.p_feet_target[stance, 0] - prev_b.p_feet_target[stance, 0],
                -0.4 * dt - 0.02 * dt / t_stance,
                atol=1e-12,
            )
            down = ~a.swing & prev_a.swing  # touch-down: the landing points differ by half the extra
            np.testing.assert_allclose(b.p_feet_target[down, 0] - a.p_feet_target[down, 0], 0.01, atol=1e-12)
        prev_a, prev_b = a, b


def test_reset_keeps_the_command_and_restarts_from_the_neutral_stance(robot):
    c = BaselineController(robot, attitude_gain=0.0)
    c.set_command(0.0, 0.0, 0.0)  # stand
    c.step(0.02)
    c.set_command(0.5, 0.0, 0.0)
    for _ in range(20):
        c.step(0.02)
    c.reset()
    assert c.command == (0.5, 0.0, 0.0) and c.followed_command is None
    c.set_command(0.0, 0.0, 0.0)
    neutral = c.gait.p_neutral.copy()
    neutral[:, 2] = -c.params.body_height
    for _ in range(30):
        out = c.step(0.02)
        assert not out.swing.any()
        np.testing.assert_array_equal(out.p_feet_target, neutral)
    # Open loop again: the targets are the open-loop gait's at the current phase.
    c.clear_command()
    out = c.step(0.02)
    np.testing.assert_array_equal(out.p_feet_target, c.gait.foot_targets(c.params).p_feet)


def test_set_pattern_changes_offsets_and_duty_and_survives_reset(robot):
    c = AdaptiveController(robot)
    c.set_pattern("walk")
    assert c.params.pattern == c.nominal_params.pattern == "walk" and c.params.duty_factor == 0.75
    np.testing.assert_array_equal(c.gait.offsets, GAIT_PATTERNS["walk"].offsets)
    c.apply_action(np.array([0.0, 0.01, 0.0, 0.0]), None)
    assert c.params.pattern == "walk" and c.params.duty_factor == 0.75
    c.reset()
    assert c.params.pattern == "walk"
    c.set_pattern("bound", duty_factor=0.4)
    assert c.params.duty_factor == 0.4
    with pytest.raises(ConfigError, match="pattern"):
        c.set_pattern("canter")
    d = BaselineController(robot, params=GaitParams(pattern="pace"))
    np.testing.assert_array_equal(d.gait.offsets, GAIT_PATTERNS["pace"].offsets)
    out = d.step(0.02)
    np.testing.assert_array_equal(out.swing, (d.gait.phase + d.gait.offsets) % 1.0 >= 0.5)


# ---------------------------------------------------------------------------- arguments checked at the door
@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda c: c.step(0.02, "123"), ActionError, r"body_rpy must be 3 finite angles \[rad\]; got the string '123'"),
        (lambda c: c.step(0.02, [True, 0.0, 0.0]), ActionError, r"body_rpy .*got True \(bool\)"),
        (lambda c: c.step(0.02, ["1", "2", "3"]), ActionError, r"body_rpy .*got '1' \(str\)"),
        (lambda c: c.step(0.02, np.array(["1", "2", "3"])), ActionError, r"body_rpy .*got '1' \(str\)"),
        (
            lambda c: c.step(0.02, [0.0, 0.0]),
            ActionError,
            r"body_rpy must be 3 finite angles \[rad\]; got shape \(2,\)",
        ),
        (lambda c: c.step(True), ConfigError, r"step\.dt = True is invalid; allowed: a finite number in \(0, inf\) s"),
        (lambda c: c.step("0.02"), ConfigError, r"step\.dt = '0\.02' is invalid"),
        (lambda c: c.apply_action(["0.01", "0", "0", "0"], None), ActionError, r"param_deltas .*got '0\.01' \(str\)"),
        (lambda c: c.apply_action(np.array(["0.01"] * 4), None), ActionError, r"param_deltas .*got '0\.01' \(str\)"),
        (lambda c: c.apply_action([True, 0.0, 0.0, 0.0], None), ActionError, r"param_deltas .*got True \(bool\)"),
        (lambda c: c.apply_action(np.ones(4, dtype=bool), None), ActionError, r"param_deltas .*\(bool\)"),
        (lambda c: c.apply_action(None, "0" * 12), ActionError, r"residuals .*got the string '000000000000'"),
        (lambda c: c.apply_action(None, [[0.0] * 3] * 3 + [[0.0, 0.0, "x"]]), ActionError, r"residuals .*'x' \(str\)"),
        (lambda c: c.apply_action(None, [0.0] * 11), ActionError, r"residuals must be numbers of shape \(4, 3\)"),
        (lambda c: c.reset(phase="0.5"), ConfigError, r"reset\.phase = '0\.5' is invalid; allowed: a finite number"),
        (lambda c: c.reset(phase=np.nan), ConfigError, r"reset\.phase = nan is invalid"),
        (lambda c: c.reset(q_measured="0" * 12), ActionError, r"q_measured .*the string"),
        (lambda c: c.set_pattern("walk", duty_factor=0.99), ConfigError, r"duty_factor = 0\.99 .*\[0\.2, 0\.95\]"),
    ],
)
def test_controller_refuses_strings_bools_and_shapes_naming_the_argument(robot, call, error, message):
    c = AdaptiveController(robot)
    params_before = c.params
    with pytest.raises(error, match=message):
        call(c)
    assert c.params == params_before


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"attitude_gain": True}, r"attitude_gain = True is invalid; allowed: a finite number in \[0, 1\]"),
        ({"attitude_gain": "0.5"}, r"attitude_gain = '0\.5' is invalid"),
        ({"heading_gain": np.nan}, r"heading_gain = nan is invalid"),
        (
            {"max_stride_delta": -0.01},
            r"max_stride_delta = -0\.01 is invalid; allowed: a finite number in \[0, inf\) m",
        ),
        ({"residual_scale": "0.01"}, r"residual_scale = '0\.01' is invalid"),
        (
            {"params": {"step_height": 0.05}},
            r"params = \{'step_height': 0\.05\} is invalid; allowed: None or a GaitParams",
        ),
        ({"ranges": "wide"}, r"ranges = 'wide' is invalid; allowed: None or a GaitRanges"),
        ({"ik_config": {}}, r"ik_config = \{\} is invalid; allowed: None or an IKConfig"),
    ],
)
def test_controller_construction_refuses_wrong_kinds(robot, kwargs, message):
    with pytest.raises(ConfigError, match=message):
        AdaptiveController(robot, **kwargs)


def test_controller_takes_numbers_of_any_numeric_type_alike(robot):
    a, b = AdaptiveController(robot), AdaptiveController(robot)
    a.apply_action(np.array([0.001, 0, 0, 0], dtype=np.float32), np.zeros((4, 3), dtype=np.int64))
    b.apply_action([float(np.float32(0.001)), 0.0, 0.0, 0.0], [0.0] * 12)
    assert a.params == b.params
    out_a = a.step(0.02, [0, 0, np.float32(0.1)])
    out_b = b.step(0.02, np.array([0.0, 0.0, float(np.float32(0.1))]))
    np.testing.assert_array_equal(out_a.q_target, out_b.q_target)
