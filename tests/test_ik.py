"""QP inverse kinematics: round trips, agreement with the closed form, unreachable and bad targets."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import FailingBackend

from quadctl.analytic_ik import analytic_ik
from quadctl.errors import ConfigError, IKInputError, UnknownNameError
from quadctl.ik import IKConfig, OSQPBackend, WholeLegIK, build_qp, closed_form_step
from quadctl.kinematics import LegKinematics, forward_kinematics

# Joint box of the walking workspace: feet below the hips, knee bent backwards.
WALK_LO = np.tile([-0.45, -0.6, -2.4], 4)
WALK_HI = np.tile([0.45, 1.8, -0.5], 4)


def _within_limits(robot, q):
    return bool(np.all(q >= robot.q_min - 1e-12) and np.all(q <= robot.q_max + 1e-12))


def _random_reachable_targets(robot, rng, n):
    """Seeded configurations of the walking workspace (every foot at least 6 cm below its hip)."""
    qs, targets = [], []
    while len(qs) < n:
        q = rng.uniform(WALK_LO, WALK_HI)
        p = forward_kinematics(robot, q)
        if np.all(p[:, 2] < -0.06):
            qs.append(q)
            targets.append(p)
    return np.array(qs), np.array(targets)


def test_round_trip_on_1000_random_targets_matches_analytic_ik(robot):
    rng = np.random.default_rng(42)
    qs, targets = _random_reachable_targets(robot, rng, 1000)
    ik = WholeLegIK(robot)
    worst_err, worst_dq = 0.0, 0.0
    for q_true, target in zip(qs, targets, strict=True):
        res = ik.solve(target, q_current=robot.q_nominal())  # cold start every time
        assert _within_limits(robot, res.q)
        assert res.converged, res.status
        err = np.abs(forward_kinematics(robot, res.q) - target).max()
        worst_err = max(worst_err, err)
        q_closed = analytic_ik(robot, target)
        worst_dq = max(worst_dq, np.abs(res.q - q_closed).max(), 0.0)
        np.testing.assert_allclose(q_closed, q_true, atol=1e-9)
    assert worst_err <= 1e-4
    # A 5e-5 m foot tolerance on a ~0.1 m lever arm allows about 1e-3 rad.
    assert worst_dq <= 2e-3


@pytest.mark.parametrize("extrapolate", [False, True])
def test_warm_started_gait_trajectory_converges_in_few_iterations(robot, extrapolate):
    ik = WholeLegIK(robot, IKConfig(extrapolate=extrapolate))
    base = forward_kinematics(robot, np.tile([0.0, 0.8, -1.6], 4))
    iterations = []
    for i in range(400):
        phase = 2 * np.pi * i / 20
        offset = np.array(
            [
                [
                    0.03 * np.cos(phase + np.pi * (k in (1, 2))),
                    0.0,
                    0.03 * max(0.0, np.sin(phase + np.pi * (k in (1, 2)))),
                ]
                for k in range(4)
            ]
        )
        res = ik.solve(base + offset)
        assert res.converged
        assert _within_limits(robot, res.q)
        assert np.abs(forward_kinematics(robot, res.q) - (base + offset)).max() <= 5e-5
        iterations.append(res.iterations)
    assert np.mean(iterations[10:]) <= 2.0


def _distance_to_workspace(robot, leg_index, target, n_abd=721, n_knee=721):
    """Distance from ``target`` to the set a leg reaches within its limits, by dense search.

    For each abduction angle the leg moves in a plane; in that plane, a knee angle fixes the
    foot's distance from the flexion joint and the flexion range sweeps it along an arc, whose
    closest point is found in closed form.
    """
    leg = robot.legs[leg_index]
    lo, hi = robot.q_min[3 * leg_index : 3 * leg_index + 3], robot.q_max[3 * leg_index : 3 * leg_index + 3]
    l1, l2 = leg.thigh_length, leg.shank_length
    abd = np.linspace(lo[0], hi[0], n_abd)[:, None]
    knee = np.linspace(lo[2], hi[2], n_knee)[None, :]
    d = target - leg.p_hip_in_body
    oy = leg.hip_offset[1]
    # Target in the abducted hip frame (rotate by -abd about x), relative to the flexion joint.
    c, s = np.cos(abd), np.sin(abd)
    y_h = c * d[1] + s * d[2] - oy
    z_h = -s * d[1] + c * d[2]
    x_h = np.full_like(y_h, d[0])
    # In-plane point (x, z) = R_y(flex) v(knee), v = (-l2 sin k, -l1 - l2 cos k).
    vx, vz = -l2 * np.sin(knee), -l1 - l2 * np.cos(knee)
    radius = np.hypot(vx, vz)
    phi_v = np.arctan2(vx, vz)
    phi_t = np.arctan2(x_h, z_h)
    rho_t = np.hypot(x_h, z_h)
    ang = (phi_t - phi_v + np.pi) % (2 * np.pi) - np.pi  # flexion that points the leg at the target
    flex = np.clip(ang, lo[1], hi[1])
    px = radius * np.sin(phi_v + flex)
    pz = radius * np.cos(phi_v + flex)
    dist = np.sqrt((x_h - px) ** 2 + (z_h - pz) ** 2 + y_h**2)
    del rho_t
    return float(dist.min())


def test_unreachable_targets_return_closest_configuration_flagged(robot):
    rng = np.random.default_rng(3)
    ik = WholeLegIK(robot)
    kin = LegKinematics(robot)
    reach = robot.leg_reach
    for reachable in _random_reachable_targets(robot, rng, 25)[1]:
        target = reachable.copy()
        leg = int(rng.integers(4))
        flex_joint = robot.legs[leg].p_hip_in_body + robot.legs[leg].hip_offset
        direction = reachable[leg] - flex_joint
        direction /= np.linalg.norm(direction)
        target[leg] = flex_joint + 2.0 * reach * direction  # twice the leg length away
        res = ik.solve(target, q_current=robot.q_nominal())
        assert _within_limits(robot, res.q)
        assert not res.converged
        assert not res.reached[leg]
        others = [k for k in range(4) if k != leg]
        assert res.reached[others].all()
        kin.update(res.q)
        achieved = kin.foot_positions()[leg]
        err = float(np.linalg.norm(achieved - target[leg]))
        np.testing.assert_allclose(res.error_per_leg[leg], err, rtol=1e-9)
        expected = _distance_to_workspace(robot, leg, target[leg])
        # Stated tolerance: 1e-4 m (the dense search itself is accurate to about 1e-6 m here).
        assert abs(err - expected) <= 1e-4, (err, expected)


def test_far_random_targets_never_violate_limits_or_raise(robot):
    rng = np.random.default_rng(11)
    ik = WholeLegIK(robot)
    for _ in range(200):
        target = rng.uniform(-0.6, 0.6, size=(4, 3))
        res = ik.solve(target)
        assert _within_limits(robot, res.q)
        assert np.isfinite(res.q).all() and np.isfinite(res.error_per_leg).all()
        assert res.status in ("converged", "stationary", "max_iterations")


@pytest.mark.parametrize(
    ("target", "match"),
    [
        (np.full((4, 3), np.nan), "NaN or infinite"),
        (np.array([[0, 0, -0.17]] * 3 + [[np.inf, 0, -0.17]]), r"indices \[\[3, 0\]\]"),
        (np.zeros((3, 3)), r"shape \(3, 3\); expected \(4, 3\)"),
        (np.zeros(12), r"shape \(12,\)"),
        ("feet", "cannot be read as a float array"),
    ],
)
def test_bad_targets_raise_typed_error(robot, target, match):
    ik = WholeLegIK(robot)
    with pytest.raises(IKInputError, match=match):
        ik.solve(target)


def test_bad_start_configuration_raises(robot):
    ik = WholeLegIK(robot)
    target = forward_kinematics(robot, robot.q_nominal())
    with pytest.raises(IKInputError, match="q_current"):
        ik.solve(target, q_current=np.full(12, np.nan))


def _target_past_upper_limits(robot, dq=0.05):
    """A start at the upper joint limits and a target that every joint would reach by moving
    ``dq`` [rad] further up, so every bound of the first QP is active."""
    q0 = robot.q_max.copy()
    kin = LegKinematics(robot)
    kin.update(q0)
    blocks = kin.leg_jacobians()
    target = kin.foot_positions().copy() + (blocks @ np.full((4, 3, 1), dq))[:, :, 0]
    return q0, target


@pytest.mark.parametrize("closed_form", [False, True])
def test_a_failed_qp_is_never_applied(robot, closed_form):
    ik = WholeLegIK(robot, IKConfig(closed_form=closed_form))
    ik.backend = FailingBackend("primal_infeasible")
    if closed_form:
        q0, target = _target_past_upper_limits(robot)  # only a QP with active bounds reaches the backend
    else:
        q0 = robot.q_nominal()
        target = forward_kinematics(robot, q0) + 0.01
    res = ik.solve(target, q_current=q0)
    assert res.status == "qp_failed:primal_infeasible"
    assert res.backend_solves == 1
    assert not res.converged
    np.testing.assert_array_equal(res.q, q0)
    assert np.isfinite(res.q).all()


def test_closed_form_step_is_the_qp_solution_when_no_bound_is_active(robot):
    rng = np.random.default_rng(17)
    kin = LegKinematics(robot)
    cfg = IKConfig()
    backend = OSQPBackend(eps=1e-10)
    n_inactive = 0
    for _ in range(200):
        q = rng.uniform(WALK_LO, WALK_HI)
        kin.update(q)
        errors = rng.normal(scale=0.02, size=12)
        e2 = (errors.reshape(4, 3) ** 2).sum(axis=1)
        x = closed_form_step(
            kin.jacobian_columns(kin.foot_positions_flat()),
            errors.tolist(),
            e2.tolist(),
            q.tolist(),
            robot.q_min.tolist(),
            robot.q_max.tolist(),
            cfg,
        )
        pb = build_qp(kin.leg_jacobians(), errors, q, robot.q_min, robot.q_max, cfg)
        unconstrained = np.linalg.solve(pb.dense_P(), -pb.g)
        inactive = bool(np.all(unconstrained >= pb.lb) and np.all(unconstrained <= pb.ub))
        assert (x is not None) == inactive
        if x is None:
            continue
        n_inactive += 1
        np.testing.assert_allclose(x, unconstrained, rtol=1e-9, atol=1e-12)
        sol = backend.solve(pb)
        assert sol.found
        np.testing.assert_allclose(x, sol.x, atol=1e-6)
    assert 50 <= n_inactive < 200  # both cases were exercised


def test_active_bounds_go_to_the_backend_and_match_qp_only_solves(robot):
    q0, target = _target_past_upper_limits(robot)
    both = [WholeLegIK(robot, IKConfig(closed_form=c)) for c in (True, False)]
    results = [ik.solve(target, q_current=q0) for ik in both]
    assert results[0].backend_solves >= 1
    assert results[1].backend_solves == results[1].iterations
    for res in results:
        assert _within_limits(robot, res.q)
    np.testing.assert_allclose(results[0].q, results[1].q, atol=1e-5)
    np.testing.assert_allclose(results[0].error_per_leg, results[1].error_per_leg, atol=1e-6)


def test_build_qp_is_block_diagonal_convex_and_feasible(robot):
    rng = np.random.default_rng(5)
    kin = LegKinematics(robot)
    cfg = IKConfig()
    for _ in range(20):
        q = robot.random_configuration(rng)
        kin.update(q)
        errors = rng.normal(scale=0.01, size=12)
        pb = build_qp(kin.leg_jacobians(), errors, q, robot.q_min, robot.q_max, cfg)
        P = pb.dense_P()
        np.testing.assert_allclose(P, P.T, atol=1e-15)
        assert np.linalg.eigvalsh(P).min() > 0
        # The same QP written with the full (12, 12) stacked Jacobian.
        J = kin.stacked_jacobian()
        lam = np.repeat(cfg.damping + cfg.error_damping * (errors.reshape(4, 3) ** 2).sum(axis=1), 3)
        np.testing.assert_allclose(P, J.T @ J + np.diag(lam), atol=1e-14)
        np.testing.assert_allclose(pb.g, -J.T @ errors, atol=1e-14)
        csc = OSQPBackend.upper_csc_values(pb.blocks)
        upper_by_column = [P[r, c] for c in range(12) for r in range(3 * (c // 3), c + 1)]
        np.testing.assert_array_equal(csc, upper_by_column)
        assert np.all(pb.lb <= 0) and np.all(pb.ub >= 0)
        assert np.all(pb.ub - pb.lb <= 2 * cfg.step_limit + 1e-15)


def test_osqp_fast_path_equals_public_api(robot):
    rng = np.random.default_rng(9)
    kin = LegKinematics(robot)
    fast, public = OSQPBackend(eps=1e-9), OSQPBackend(eps=1e-9)
    for i in range(10):
        q = robot.random_configuration(rng)
        kin.update(q)
        pb = build_qp(
            kin.leg_jacobians(),
            rng.normal(scale=0.05, size=12),
            q,
            robot.q_min,
            robot.q_max,
            IKConfig(),
        )
        a = fast.solve(pb)
        if i == 0:
            public.solve(pb)
            public._ext = None  # force the wrapper's update/solve from now on
            continue
        b = public.solve(pb)
        assert a.found and b.found
        np.testing.assert_allclose(a.x, b.x, atol=1e-7)


def test_qpsolvers_backend_agrees_with_osqp(robot):
    rng = np.random.default_rng(2)
    _qs, targets = _random_reachable_targets(robot, rng, 50)
    osqp_ik = WholeLegIK(robot)
    daqp_ik = WholeLegIK(robot, IKConfig(solver="daqp"))
    for target in targets:
        a = osqp_ik.solve(target, q_current=robot.q_nominal())
        b = daqp_ik.solve(target, q_current=robot.q_nominal())
        assert a.converged and b.converged
        np.testing.assert_allclose(a.q, b.q, atol=2e-3)


def test_reset_clears_warm_start(robot):
    ik = WholeLegIK(robot)
    target = forward_kinematics(robot, np.tile([0.1, 0.9, -1.5], 4))
    first = ik.solve(target)
    again = ik.solve(target)
    assert again.iterations == 0  # already there
    ik.reset()
    cold = ik.solve(target)
    assert cold.iterations == first.iterations


def test_config_validation():
    with pytest.raises(ConfigError, match="tolerance"):
        IKConfig(tolerance=0.0)
    with pytest.raises(ConfigError, match="max_iterations"):
        IKConfig(max_iterations=0)
    with pytest.raises(UnknownNameError, match="QP solver 'nope'"):
        IKConfig(solver="nope")


@pytest.mark.parametrize("robot_name", ["quadctl", "go1"])
def test_inline_closed_form_step_is_bitwise_the_closed_form_step(robot_name):
    """The Gauss-Newton loop forms the Jacobian columns inside its closed-form step: on random
    configurations (go1's Pinocchio joint order differs from role order) and errors, some beyond
    the bounds, the same step to the last bit, and None exactly where closed_form_step gives None."""
    from quadctl.ik import _closed_form_step_at, _squared_leg_errors
    from quadctl.robot import load_robot

    robot = load_robot(robot_name)
    rng = np.random.default_rng(5)
    kin, cfg = LegKinematics(robot), IKConfig()
    q_min, q_max = robot.q_min.tolist(), robot.q_max.tolist()
    n_none = 0
    for _ in range(300):
        q = rng.uniform(robot.q_min, robot.q_max)
        kin.update(q)
        p = kin.foot_positions_flat()
        errors = rng.normal(0.0, 10.0 ** rng.uniform(-4, -0.5), 12).tolist()
        e2 = _squared_leg_errors(errors)
        assert e2 == [sum(v * v for v in errors[i : i + 3]) for i in (0, 3, 6, 9)]
        ref = closed_form_step(kin.jacobian_columns(p), errors, e2, q.tolist(), q_min, q_max, cfg)
        got = _closed_form_step_at(kin, p, errors, e2, q.tolist(), q_min, q_max, cfg)
        assert (got is None) == (ref is None)
        n_none += ref is None
        if ref is not None:
            # bitwise: a view of the bits, so that -0.0 and 0.0 differ
            np.testing.assert_array_equal(np.array(got).view(np.uint64), np.array(ref).view(np.uint64))
    assert 20 < n_none < 280
