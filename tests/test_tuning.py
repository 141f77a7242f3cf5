"""CasADi gait tuning: symbolic kinematics, a feasible converged NLP, infeasible requests, YAML."""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
import pytest

from quadctl.errors import ConfigError, InfeasibleGaitError
from quadctl.gait import GaitParams, GaitRanges, ParamRange, load_gait, resolve_gait, save_gait
from quadctl.kinematics import LegKinematics
from quadctl.robot import LEG_NAMES
from quadctl.tuning import TuningConfig, casadi_foot_position, casadi_leg_jacobian, check_solution, tune_gait


def test_casadi_kinematics_equal_pinocchio(robot):
    rng = np.random.default_rng(0)
    kin = LegKinematics(robot)
    fks = [casadi_foot_position(robot, leg) for leg in LEG_NAMES]
    jacs = [casadi_leg_jacobian(robot, leg) for leg in LEG_NAMES]
    for _ in range(100):
        q = robot.random_configuration(rng)
        kin.update(q)
        p = kin.foot_positions()
        J = kin.leg_jacobians()
        for k in range(4):
            qk = q[3 * k : 3 * k + 3]
            np.testing.assert_allclose(np.array(fks[k](qk)).ravel(), p[k], atol=1e-9)
            np.testing.assert_allclose(np.array(jacs[k](qk)), J[k], atol=1e-9)


def test_small_nlp_converges_fast_and_its_solution_is_feasible(robot):
    config = TuningConfig(n_stance=4, n_swing=6)
    t = time.perf_counter()
    result = tune_gait(robot, config)
    assert time.perf_counter() - t < 10.0
    assert result.status == "Solve_Succeeded"
    assert result.max_violation <= 1e-6
    assert result.params.nominal_speed() == pytest.approx(config.required_speed, rel=1e-6)


def test_default_nlp_is_feasible_and_faster_than_the_defaults(robot):
    result = tune_gait(robot, TuningConfig(objective="speed"))
    assert result.max_violation <= 1e-6
    assert result.params.nominal_speed() > 1.2 * GaitParams().nominal_speed()
    assert any("joint speed" in a for a in result.active)  # the servos' speed is what binds
    # An independent check of a perturbed, infeasible gait does find the violation.
    bad = result
    bad.params = result.params.with_values(step_height=0.01)
    assert check_solution(robot, bad, 0.05, GaitRanges()) >= 0.04 - 1e-9


def test_clearance_beyond_the_legs_reach_raises(robot):
    wide = GaitRanges(step_height=ParamRange(0.015, 0.5, 0.05))
    with pytest.raises(InfeasibleGaitError, match="no feasible gait"):
        tune_gait(robot, TuningConfig(clearance=0.3, n_stance=4, n_swing=6), ranges=wide)


def test_clearance_beyond_the_ranges_raises_before_solving(robot):
    with pytest.raises(InfeasibleGaitError, match="exceeds the largest step height"):
        tune_gait(robot, TuningConfig(clearance=0.2))


def test_gait_yaml_round_trips(tmp_path):
    params = GaitParams(step_height=0.047, step_length=0.0912, cycle_time=0.431, body_height=0.188)
    path = save_gait(tmp_path / "g.yaml", "test", params, {"objective": "cot"})
    assert load_gait(path) == params
    assert resolve_gait(str(path)) == params
    assert not (tmp_path / "g.yaml.partial").exists()
    (tmp_path / "bad.yaml").write_text("name: x\n")
    with pytest.raises(ConfigError, match="gait"):
        load_gait(tmp_path / "bad.yaml")


def test_tuning_config_validation():
    with pytest.raises(ConfigError, match="velocity_factor"):
        TuningConfig(velocity_factor=1.5)


def test_casadi_expression_is_symbolic(robot):
    fk = casadi_foot_position(robot, "FL")
    q = ca.SX.sym("q", 3)
    assert ca.depends_on(fk(q), q)
