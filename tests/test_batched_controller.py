"""Batched controller: bitwise equal to N independent AdaptiveControllers fed the same inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import FailingBackend

from quadctl.batched import BatchedAdaptiveController, BatchedWholeLegIK, closed_form_steps, jacobian_columns
from quadctl.batched.ik import SCALAR_TAIL
from quadctl.commands import CommandConfig, CommandError, CommandRanges
from quadctl.controller import AdaptiveController, ControlOutput
from quadctl.envs import PARAM_DELTA_SCALES
from quadctl.errors import ActionError, ConfigError, IKInputError
from quadctl.gait import GAIT_PATTERNS, PARAM_NAMES, GaitParams, GaitRanges
from quadctl.ik import IKConfig, closed_form_step
from quadctl.kinematics import LegKinematics

DT = 0.02
DELTA_SCALES = np.array([PARAM_DELTA_SCALES[n] for n in PARAM_NAMES])


def assert_bitwise(actual: np.ndarray, expected: np.ndarray) -> None:
    """Equal bit for bit (so 0.0 differs from -0.0, and NaN equals only the same NaN)."""
    a = np.ascontiguousarray(actual, dtype=np.float64)
    b = np.ascontiguousarray(expected, dtype=np.float64)
    assert a.shape == b.shape
    np.testing.assert_array_equal(a.view(np.uint64), b.view(np.uint64))


def assert_outputs_equal(outs: list[ControlOutput], batched, rows: list[int] | None = None) -> None:
    """The batched output (rows ``rows`` of it, all by default) equals the scalar outputs."""
    rows = list(range(len(outs))) if rows is None else rows
    assert_bitwise(batched.q_target[rows], np.array([o.q_target for o in outs]))
    assert_bitwise(batched.p_feet_target[rows], np.array([o.p_feet_target for o in outs]))
    assert_bitwise(batched.leg_phase[rows], np.array([o.leg_phase for o in outs], dtype=float))
    assert_bitwise(batched.params[rows], np.array([o.params.as_array() for o in outs]))
    assert_bitwise(batched.duty_factor[rows], np.array([o.params.duty_factor for o in outs], dtype=float))
    assert_bitwise(batched.ik_error_per_leg[rows], np.array([o.ik.error_per_leg for o in outs]))
    np.testing.assert_array_equal(batched.swing[rows], np.array([o.swing for o in outs], dtype=bool))
    np.testing.assert_array_equal(batched.ik_failed[rows], [o.ik_failed for o in outs])
    np.testing.assert_array_equal(batched.ik_iterations[rows], [o.ik.iterations for o in outs])
    np.testing.assert_array_equal(batched.ik_backend_solves[rows], [o.ik.backend_solves for o in outs])
    assert [batched.ik_status[r] for r in rows] == [o.ik.status for o in outs]


def assert_states_equal(scalars: list[AdaptiveController], batched: BatchedAdaptiveController) -> None:
    assert_bitwise(batched.params, np.array([c.params.as_array() for c in scalars]))
    assert_bitwise(batched.residuals, np.array([c.residuals for c in scalars]))
    np.testing.assert_array_equal(batched.ik_failures, [c.ik_failures for c in scalars])


def env_reset(scalars, batched, env_ids, rng=None):
    """The environments' reset (reset, stand, reset at the standing targets), on both sides."""
    phases = np.zeros(len(env_ids)) if rng is None else rng.uniform(-0.5, 2.0, len(env_ids))
    standing = []
    for e, phase in zip(env_ids, phases.tolist(), strict=True):
        c = scalars[e]
        c.reset()
        standing.append(c.standing_targets())
        c.reset(standing[-1].q_target, phase=phase)
    batched.reset(env_ids)
    stand = batched.standing_targets(env_ids)
    assert_outputs_equal(standing, stand)
    batched.reset(env_ids, stand.q_target, phase=phases)


def make_pair(robot, n, params=None, scalar_tail=SCALAR_TAIL, kinematics="numpy", **kwargs):
    """n scalar controllers and the batched one, reset alike; ``kinematics`` "pinocchio" makes
    the batched IK ask Pinocchio per environment instead of its NumPy kinematics."""
    per_env = params if isinstance(params, list) else [params] * n
    scalars = [AdaptiveController(robot, params=p, **kwargs) for p in per_env]
    batched = BatchedAdaptiveController(robot, n, params=params, scalar_tail=scalar_tail, **kwargs)
    if kwargs.get("ik_config") is None or kwargs["ik_config"].closed_form:
        assert batched.ik.batched_kinematics is not None  # the NumPy kinematics is Pinocchio's here
    if kinematics == "pinocchio":
        batched.ik.batched_kinematics = None
    env_reset(scalars, batched, list(range(n)))
    return scalars, batched


def step_both(scalars, batched, deltas, residuals, rpy):
    outs = []
    for i, c in enumerate(scalars):
        c.apply_action(None if deltas is None else deltas[i].tolist(), residuals[i].tolist())
        outs.append(c.step(DT, None if rpy is None else rpy[i]))
    batched.apply_action(deltas, residuals)
    out = batched.step(DT, rpy)
    assert_outputs_equal(outs, out)
    return out


# Scalar tails: 0 keeps every IK iteration vectorised, 2 mixes both, 8 hands most of them over;
# the kinematics from the NumPy pass (the default) or from Pinocchio per environment.
@pytest.mark.parametrize("kinematics", ["numpy", "pinocchio"])
@pytest.mark.parametrize("scalar_tail", [0, 2, SCALAR_TAIL])
def test_random_run_equals_scalar_controllers(robot, scalar_tail, kinematics):
    """300 ticks of random actions, tilt and a yaw drifting through +-pi, with mid-run resets:
    every output and the state agree bit for bit, and every branch of the pipeline is visited."""
    rng = np.random.default_rng(7)
    n, ticks = 6, 300
    params = [
        GaitParams(),
        GaitParams(duty_factor=0.6, cycle_time=0.5),
        GaitParams(step_length=0.0, duty_factor=0.45),
        GaitParams(step_height=0.03, body_height=0.15),
        GaitParams(duty_factor=0.55, step_length=0.1),
        GaitParams(cycle_time=0.3),
    ]
    scalars, batched = make_pair(
        robot,
        n,
        params,
        scalar_tail=scalar_tail,
        kinematics=kinematics,
        attitude_gain=0.7,
        heading_gain=0.3,
        max_stride_delta=0.03,
    )
    ranges = GaitRanges()
    lo, hi = ranges.lows(), ranges.highs()
    yaw = rng.uniform(-3.0, 3.0, n)
    held = np.full(n, np.nan)  # the heading each controller holds: the yaw of its first tick with one
    seen = {"low": np.zeros(4, bool), "high": np.zeros(4, bool), "wrap": False, "zero_stroke": False, "swing": False}
    for t in range(ticks):
        # Phases pushing the parameters to both ends of their ranges, between random phases.
        bias = 0.0 if t % 100 < 40 else (0.9 if t % 100 < 70 else -0.9)
        a = np.clip(rng.uniform(-1, 1, (n, 16)) + np.r_[[bias] * 4, [0.0] * 12], -1, 1)
        deltas = a[:, :4] * DELTA_SCALES
        residuals = a[:, 4:] * batched.residual_scale
        yaw += rng.normal(0, 0.5, n)
        rpy = np.column_stack([rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), yaw])
        if t % 37 == 5:
            rpy = None  # open loop on some ticks
            out = step_both(scalars, batched, None, residuals, rpy)
        else:
            out = step_both(scalars, batched, deltas, residuals, rpy)
            held = np.where(np.isnan(held), yaw, held)
            seen["wrap"] |= bool((np.abs(yaw - held) > math.pi).any())
            yaw_error = np.remainder(yaw - held + math.pi, 2 * math.pi) - math.pi
            seen["zero_stroke"] |= bool(((out.params[:, 1] == 0.0) & (np.abs(yaw_error) > 1e-3)).any())
        assert_states_equal(scalars, batched)
        seen["low"] |= (out.params == lo).any(axis=0)
        seen["high"] |= (out.params == hi).any(axis=0)
        seen["swing"] |= bool(out.swing.any() and not out.swing.all())
        if t % 50 == 25:
            env_ids = sorted(rng.choice(n, size=3, replace=False).tolist())
            env_reset(scalars, batched, env_ids, rng)
            held[env_ids] = np.nan
    assert seen["low"].all() and seen["high"].all(), seen
    assert seen["wrap"] and seen["zero_stroke"] and seen["swing"], seen


@pytest.mark.parametrize("kinematics", ["numpy", "pinocchio"])
@pytest.mark.parametrize("scalar_tail", [0, 2, SCALAR_TAIL])
def test_active_bounds_reach_each_environments_backend(robot, scalar_tail, kinematics):
    """Residuals of 8 cm and body heights at the range limits put targets out of reach or joints
    at their limits: the QPs with an active bound go to OSQP (each environment's Pinocchio object
    brought to its configuration first), and the results still agree."""
    rng = np.random.default_rng(3)
    n = 5
    scalars, batched = make_pair(robot, n, residual_scale=0.08, scalar_tail=scalar_tail, kinematics=kinematics)
    backend_solves = 0
    statuses = set()
    for t in range(60):
        a = rng.uniform(-1, 1, (n, 16))
        a[:, 3] = 1.0 if t < 30 else -1.0  # body height to the top, then the bottom of its range
        rpy = np.column_stack([rng.normal(0, 0.2, (n, 2)), rng.normal(0, 0.1, n)])
        out = step_both(scalars, batched, a[:, :4] * DELTA_SCALES, a[:, 4:] * 0.08, rpy)
        backend_solves += int(out.ik_backend_solves.sum())
        statuses.update(out.ik_status)
    assert backend_solves > 20
    assert "stationary" in statuses and "converged" in statuses


def test_every_qp_through_the_backend_equals_scalar(robot):
    """IKConfig(closed_form=False): every QP goes to each environment's own warm-started OSQP."""
    rng = np.random.default_rng(4)
    n = 4
    scalars, batched = make_pair(robot, n, ik_config=IKConfig(closed_form=False))
    assert batched.ik.batched_kinematics is None  # each QP needs its environment's Pinocchio object
    for _ in range(25):
        a = rng.uniform(-1, 1, (n, 16))
        out = step_both(scalars, batched, a[:, :4] * DELTA_SCALES, a[:, 4:] * 0.01, rng.normal(0, 0.05, (n, 3)))
        np.testing.assert_array_equal(out.ik_backend_solves, out.ik_iterations)


def test_failing_backend_holds_targets_as_the_scalar_controller(robot):
    rng = np.random.default_rng(5)
    n = 5
    scalars = [AdaptiveController(robot, residual_scale=0.08) for _ in range(n)]
    for c in scalars:
        c.ik.backend = FailingBackend()
    batched = BatchedAdaptiveController(robot, n, residual_scale=0.08, backend_factory=FailingBackend)
    env_reset(scalars, batched, list(range(n)))
    previous = step_both(scalars, batched, None, np.zeros((n, 12)), np.zeros((n, 3))).q_target
    failed_ticks = held_ok = 0
    for _ in range(40):
        a = rng.uniform(-1, 1, (n, 16))
        out = step_both(scalars, batched, a[:, :4] * DELTA_SCALES, a[:, 4:] * 0.08, rng.normal(0, 0.1, (n, 3)))
        assert all(
            s.startswith("qp_failed:max_iter_reached") for s, f in zip(out.ik_status, out.ik_failed, strict=True) if f
        )
        assert_bitwise(out.q_target[out.ik_failed], previous[out.ik_failed])
        failed_ticks += int(out.ik_failed.sum())
        held_ok += int((~out.ik_failed).sum())
        previous = out.q_target
        assert_states_equal(scalars, batched)
    assert failed_ticks > 5 and held_ok > 5


def test_closed_form_steps_equal_the_scalar_closed_form(robot):
    """Random configurations and errors, some beyond the bounds: x where the scalar gives one,
    ``ok`` False exactly where it gives None, and the Jacobian columns of LegKinematics."""
    rng = np.random.default_rng(11)
    n = 200
    cfg = IKConfig()
    kin = LegKinematics(robot)
    q = rng.uniform(robot.q_min, robot.q_max, (n, 12))
    jac, p_feet = np.empty((6, 12, n)), np.empty((12, n))
    expected_cols = []
    for e in range(n):
        kin.update(q[e])
        jac[:, :, e] = kin.data.J
        p_feet[:, e] = kin.foot_positions_flat()
        expected_cols.append(kin.jacobian_columns(kin.foot_positions_flat()))
    cols = jacobian_columns(jac, p_feet)
    # C[i, k, m, e] is component i of column 3k + m.
    assert_bitwise(cols.reshape(3, 12, n).transpose(2, 1, 0), np.array(expected_cols))
    errors = rng.normal(0, 10.0 ** rng.uniform(-4, -0.5, (n, 1)), (n, 12))
    e2 = (errors.reshape(n, 4, 3) ** 2).sum(axis=2)  # any e2 will do; both sides get the same
    x, ok = closed_form_steps(cols, errors.T.copy(), e2.T.copy(), q.T.copy(), robot.q_min, robot.q_max, cfg)
    n_none = 0
    q_min, q_max = robot.q_min.tolist(), robot.q_max.tolist()
    for e in range(n):
        ref = closed_form_step(expected_cols[e], errors[e].tolist(), e2[e].tolist(), q[e].tolist(), q_min, q_max, cfg)
        assert ok[e] == (ref is not None)
        if ref is None:
            n_none += 1
        else:
            assert_bitwise(x[:, e], np.array(ref))
    assert 10 < n_none < n - 10


def test_offset_run_equals_scalar_controllers(robot):
    """param_action="offset": random offsets up to both ends of every range (half a range per unit,
    as the environment scales them), with resets: states and outputs bitwise the scalar ones', and
    the parameters are each environment's nominal ones plus the last offsets, clamped."""
    rng = np.random.default_rng(3)
    n = 4
    params = [
        GaitParams(),
        GaitParams(cycle_time=0.3, step_length=0.1),
        GaitParams(body_height=0.15, cycle_time=0.6),
        GaitParams(step_height=0.03),
    ]  # nominal values near each end of every range, so the offsets reach both
    scalars, batched = make_pair(robot, n, params, param_action="offset")
    ranges = GaitRanges()
    lo, hi = ranges.lows(), ranges.highs()
    half = 0.5 * (hi - lo)
    nominal = np.array([p.as_array() for p in params])
    seen_low, seen_high = np.zeros(4, bool), np.zeros(4, bool)
    for t in range(120):
        offsets = np.clip(rng.uniform(-1.2, 1.2, (n, 4)), -1, 1) * half
        out = step_both(scalars, batched, offsets, rng.uniform(-1, 1, (n, 12)) * batched.residual_scale, None)
        assert_states_equal(scalars, batched)
        assert_bitwise(out.params, np.clip(nominal + offsets, lo, hi))
        seen_low |= (out.params == lo).any(axis=0)
        seen_high |= (out.params == hi).any(axis=0)
        if t % 40 == 20:
            env_reset(scalars, batched, [0, 2], rng)
    assert seen_low.all() and seen_high.all()
    with pytest.raises(ConfigError, match="param_action"):
        BatchedAdaptiveController(robot, 2, param_action="absolute")


def test_zero_action_and_body_rpy_none_stand_still_as_scalar(robot):
    """No levelling and no heading hold (gains 0), no actions: the plain trot, bitwise."""
    scalars, batched = make_pair(robot, 3, attitude_gain=0.0, heading_gain=0.0)
    for t in range(30):
        rpy = None if t % 2 else np.full((3, 3), 0.1)
        step_both(scalars, batched, None, np.zeros((3, 12)), rpy)


def test_bad_inputs_raise_typed_errors_and_change_nothing(robot):
    n = 3
    c = BatchedAdaptiveController(robot, n)
    before = c.params
    with pytest.raises(ActionError, match="param_deltas"):
        c.apply_action(np.array([[np.nan, 0, 0, 0]] * n), np.zeros((n, 12)))
    with pytest.raises(ActionError, match="param_deltas"):
        c.apply_action(np.zeros(4), None)
    with pytest.raises(ActionError, match="residuals"):
        c.apply_action(np.ones((n, 4)), np.zeros((n, 11)))  # checked before the deltas are applied
    with pytest.raises(ActionError, match="residuals"):
        c.apply_action(None, np.full((n, 4, 3), np.inf))
    with pytest.raises(ActionError, match="numbers"):
        c.apply_action(None, [["a"] * 12] * n)
    assert_bitwise(c.params, before)
    with pytest.raises(ActionError, match="body_rpy"):
        c.step(DT, np.zeros((n, 2)))
    with pytest.raises(ActionError, match="body_rpy"):
        c.step(DT, np.array([[0.0, np.nan, 0.0]] * n))
    with pytest.raises(ConfigError, match="dt"):
        c.step(0.0)
    with pytest.raises(ConfigError, match="env_ids"):
        c.reset([0, n])
    with pytest.raises(ConfigError, match="env_ids"):
        c.reset([1, 1])
    with pytest.raises(ConfigError, match="env_ids"):
        c.standing_targets([0.5])
    with pytest.raises(IKInputError, match="q"):
        c.reset([0], np.full((1, 12), np.nan))
    with pytest.raises(IKInputError, match="q"):
        c.reset([0, 1], np.zeros((1, 12)))
    with pytest.raises(ConfigError, match="phase"):
        c.reset([0, 1], None, phase=[0.1, np.nan])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"n_envs": 0}, "n_envs"),
        ({"params": GaitParams(step_length=0.5)}, "step_length"),
        ({"params": [GaitParams()] * 2}, "params"),
        ({"attitude_gain": 1.5}, "attitude_gain"),
        ({"heading_gain": -0.1}, "heading_gain"),
        ({"max_stride_delta": float("nan")}, "max_stride_delta"),
        ({"residual_scale": -0.01}, "residual_scale"),
        ({"ik_config": IKConfig(extrapolate=True)}, "extrapolate"),
    ],
)
def test_bad_configuration_raises_config_error(robot, kwargs, field):
    kwargs = {"n_envs": 3, **kwargs}
    with pytest.raises(ConfigError, match=field):
        BatchedAdaptiveController(robot, **kwargs)


def test_ik_rejects_bad_targets(robot):
    ik = BatchedWholeLegIK(robot, 2)
    with pytest.raises(IKInputError, match="p_feet_target"):
        ik.solve(np.zeros((2, 12)))
    with pytest.raises(IKInputError, match="p_feet_target"):
        ik.solve(np.full((1, 4, 3), np.nan), env_ids=[1])


def test_numpy_remainder_is_python_float_modulo():
    """The phase and yaw wraps rely on np.remainder being Python's float %, signs and edges included."""
    rng = np.random.default_rng(2)
    values = [0.0, -0.0, 5e-324, -5e-324, 1e-17, -1e-17, -1e-300, 1.0, -1.0, 0.9999999999999999, 7.5, -7.5]
    values += [2 * math.pi, -2 * math.pi, math.pi, -math.pi, 1e16, -1e16, *rng.uniform(-20, 20, 2000).tolist()]
    for modulus in (1.0, 2 * math.pi):
        assert_bitwise(np.remainder(np.array(values), modulus), np.array([v % modulus for v in values]))


# ---------------------------------------------------------------------------- commands, patterns


def step_both_commanded(scalars, batched, deltas, residuals, rpy, velocity):
    outs = []
    for i, c in enumerate(scalars):
        c.apply_action(None if deltas is None else deltas[i].tolist(), residuals[i].tolist())
        outs.append(c.step(DT, None if rpy is None else rpy[i], None if velocity is None else velocity[i]))
    batched.apply_action(deltas, residuals)
    out = batched.step(DT, rpy, velocity)
    assert_outputs_equal(outs, out)
    return out


def assert_commands_equal(scalars, batched):
    none = [np.nan] * 3
    assert_bitwise(batched.commands, np.array([none if c.command is None else c.command for c in scalars]))
    followed = [none if c.command is None or c.followed_command is None else c.followed_command for c in scalars]
    assert_bitwise(batched.followed_commands, np.array(followed))
    assert batched.patterns == tuple(c.params.pattern for c in scalars)
    for i, c in enumerate(scalars):
        assert batched.gait_params(i) == c.params


@pytest.mark.parametrize(("idle", "hold_params"), [("stand", False), ("step", False), ("stand", True)])
def test_commanded_run_equals_scalar_controllers(robot, idle, hold_params):
    """400 ticks, 8 environments of every pattern and several duty factors: random commands
    resampled mid-run (zeros, components at the range ends, cleared), measured velocities on some
    ticks, random actions, tilt and yaw, resets and pattern switches: bitwise equal throughout."""
    rng = np.random.default_rng(21)
    n, ticks = 8, 400
    params = [
        GaitParams(),
        GaitParams(pattern="walk"),
        GaitParams(pattern="pace", cycle_time=0.3),
        GaitParams(pattern="bound", duty_factor=0.45),
        GaitParams(pattern="walk", duty_factor=0.7, cycle_time=0.6),
        GaitParams(pattern="trot", duty_factor=0.6, body_height=0.15),
        GaitParams(pattern="bound", step_length=0.1),
        GaitParams(pattern="pace", duty_factor=0.55),
    ]
    config = CommandConfig(
        idle=idle, raibert_gain=0.05, max_acceleration=3.0, max_yaw_acceleration=8.0, hold_params=hold_params
    )
    scalars, batched = make_pair(robot, n, params, attitude_gain=0.6, heading_gain=0.3, command_config=config)
    ranges = CommandRanges()
    highs = np.array([ranges.vx[1], ranges.vy[1], ranges.yaw_rate[1]])
    lows = np.array([ranges.vx[0], ranges.vy[0], ranges.yaw_rate[0]])
    yaw = rng.uniform(-3.0, 3.0, n)
    seen = {"zero_stand": False, "fast": False, "commanded": False, "open": False, "lift": False, "land": False}
    previous_swing = np.zeros((n, 4), bool)
    for t in range(ticks):
        if t % 40 == 0:  # resample the commands of some environments
            ids = sorted(rng.choice(n, size=rng.integers(1, n + 1), replace=False).tolist())
            cmds = rng.uniform(lows, highs, (len(ids), 3))
            kind = rng.integers(0, 4, len(ids))
            cmds[kind == 0] = 0.0  # stand / step in place
            cmds[kind == 1] = np.where(rng.uniform(size=3) < 0.5, lows, highs)  # range ends
            for e, cmd in zip(ids, cmds, strict=True):
                scalars[e].set_command(*cmd.tolist())
            batched.set_command(cmds, ids)
        if t % 90 == 60:
            e = int(rng.integers(n))
            scalars[e].clear_command()
            batched.clear_command([e])
        if t % 130 == 100:
            e, name = int(rng.integers(n)), str(rng.choice(list(GAIT_PATTERNS)))
            duty = None if rng.uniform() < 0.5 else float(rng.uniform(0.4, 0.7))
            scalars[e].set_pattern(name, duty)
            batched.set_pattern(name, [e], duty)
        a = np.clip(rng.uniform(-1, 1, (n, 16)), -1, 1)
        deltas = a[:, :4] * DELTA_SCALES * (t % 3 == 0)
        residuals = a[:, 4:] * batched.residual_scale
        yaw += rng.normal(0, 0.3, n)
        rpy = None if t % 11 == 4 else np.column_stack([rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), yaw])
        velocity = None if t % 5 == 0 else rng.normal(0, 0.6, (n, 3))
        out = step_both_commanded(scalars, batched, deltas, residuals, rpy, velocity)
        assert_states_equal(scalars, batched)
        assert_commands_equal(scalars, batched)
        has = batched.has_command
        followed = batched.followed_commands
        seen["commanded"] |= bool(has.any())
        seen["open"] |= bool((~has).any())
        seen["zero_stand"] |= bool((has & (followed == 0.0).all(axis=1) & ~out.swing.any(axis=1)).any())
        seen["fast"] |= bool((has & (np.abs(followed[:, 0]) > 1.0)).any())
        seen["lift"] |= bool((has[:, None] & out.swing & ~previous_swing).any())
        seen["land"] |= bool((has[:, None] & ~out.swing & previous_swing).any())
        previous_swing = out.swing
        if t % 70 == 35:
            env_ids = sorted(rng.choice(n, size=3, replace=False).tolist())
            env_reset(scalars, batched, env_ids, rng)
    assert all(seen.values()), seen


def test_batched_commands_are_checked_before_any_is_applied(robot):
    n = 3
    c = BatchedAdaptiveController(robot, n)
    c.set_command(np.array([[0.2, 0.0, 0.1]] * n))
    before = c.commands
    with pytest.raises(CommandError, match=r"command vy = .*\[-0.4, 0.4\] m/s"):
        c.set_command(np.array([[0.1, 0.0, 0.0], [0.1, 0.9, 0.0], [0.1, 0.0, 0.0]]))
    with pytest.raises(CommandError, match="yaw_rate"):
        c.set_command([[0.1, 0.0, True]], [1])
    with pytest.raises(CommandError, match="vx"):
        c.set_command([["fast", 0.0, 0.0]], [2])
    with pytest.raises(CommandError, match="vx"):
        c.set_command(np.array([[np.nan, 0.0, 0.0]]), [0])
    with pytest.raises(ActionError, match="commands"):
        c.set_command(np.zeros((2, 3)))
    with pytest.raises(ActionError, match="commands"):
        c.set_command(np.zeros((n, 2)))
    with pytest.raises(ConfigError, match="env_ids"):
        c.set_command(np.zeros((1, 3)), [n])
    assert_bitwise(c.commands, before)
    with pytest.raises(ActionError, match="body_velocity"):
        c.step(DT, None, np.zeros((n, 2)))
    with pytest.raises(ConfigError, match="pattern"):
        c.set_pattern("gallop")
    with pytest.raises(ConfigError, match="duty_factor"):
        c.set_pattern("walk", [0], duty_factor=1.0)
    assert c.patterns == ("trot",) * n


@pytest.mark.parametrize("hold_params", [False, True])
def test_hold_params_keeps_the_gait_parameters_under_the_zero_command_only(robot, hold_params):
    """With CommandConfig.hold_params, gait-parameter deltas are not accumulated while the zero
    command is set (the residuals still act); under any other command, and without a command,
    they are; without it, always. Scalar and batched alike."""
    config = CommandConfig(hold_params=hold_params)
    scalars, batched = make_pair(robot, 3, [GaitParams()] * 3, command_config=config)
    commands = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.0]])
    for e in (0, 1):
        scalars[e].set_command(*commands[e].tolist())
    batched.set_command(commands[:2], [0, 1])  # environment 2 runs open loop
    deltas = np.tile([0.0, 0.0, 0.0, -0.01], (3, 1))
    residuals = np.full((3, 12), 0.004)
    before = batched.params
    for e, c in enumerate(scalars):
        c.apply_action(deltas[e], residuals[e].reshape(4, 3))
    batched.apply_action(deltas, residuals)
    moved = (batched.params != before).any(axis=1)
    assert moved.tolist() == [not hold_params, True, True]
    for e, c in enumerate(scalars):
        assert batched.gait_params(e) == c.params
        np.testing.assert_array_equal(c.residuals.ravel(), residuals[e])
    np.testing.assert_array_equal(batched.residuals.reshape(3, 12), residuals)
    with pytest.raises(ActionError):  # the deltas are still checked while they are held
        scalars[0].apply_action([np.nan, 0.0, 0.0, 0.0], None)
