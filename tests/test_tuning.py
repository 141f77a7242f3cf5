"""CasADi gait tuning: symbolic kinematics, a feasible converged NLP, infeasible requests, YAML."""

from __future__ import annotations

import math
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
        TuningConfig(velocity_factor=4.5)


def test_casadi_expression_is_symbolic(robot):
    fk = casadi_foot_position(robot, "FL")
    q = ca.SX.sym("q", 3)
    assert ca.depends_on(fk(q), q)


def test_a_swing_allowance_above_the_no_load_speed_plans_a_faster_trot(robot):
    """With the swing's joint speeds allowed past the servo's no-load speed (the calibrated
    factor), the NLP's fastest trot has a shorter cycle; the stance stays under the envelope."""
    slow = tune_gait(robot, TuningConfig(objective="speed", clearance=0.04, velocity_factor=1.0, servo_envelope=True))
    fast = tune_gait(robot, TuningConfig(objective="speed", clearance=0.04, velocity_factor=2.0, servo_envelope=True))
    assert fast.params.cycle_time < slow.params.cycle_time
    assert fast.params.nominal_speed() > slow.params.nominal_speed()


def test_feasible_clearance_is_the_wanted_one_or_the_largest_feasible_below(robot):
    from quadctl.tuning_calibration import feasible_clearance

    model = TuningConfig(objective="speed", velocity_factor=1.0, servo_envelope=True)
    ranges = GaitRanges()
    assert feasible_clearance(robot, model, ranges, 0.04) == 0.04
    got = feasible_clearance(robot, model, ranges, ranges.step_height.max)
    tune_gait(robot, TuningConfig(objective="speed", clearance=got, velocity_factor=1.0, servo_envelope=True))
    if got < ranges.step_height.max:  # then 2 mm above it is infeasible
        with pytest.raises(InfeasibleGaitError):
            tune_gait(robot, TuningConfig(objective="speed", clearance=got + 2e-3, servo_envelope=True))


def test_calibration_keeps_to_its_budget_and_picks_the_fastest_safe_candidate(robot):
    from quadctl.envs.config import EnvConfig
    from quadctl.splits import split_seeds
    from quadctl.suite import suite_terrain
    from quadctl.tuning_calibration import CalibrationConfig, calibrated_gait

    base = EnvConfig(terrain=suite_terrain("bumps", 1, split_seeds("train", 1)))
    cfg = CalibrationConfig(budget_s=4.0, trials=1, seconds=2.0, velocity_factors=(1.0, 2.0))
    result = calibrated_gait(robot, base, cfg)
    assert 0 < result.sim_seconds <= cfg.budget_s + 1e-9
    assert 1 <= len(result.history) <= 2
    for e in result.history:
        assert e["safe"] == (e["falls"] == 0 and e["max_tilt_deg"] <= cfg.max_tilt_deg)
    safe = [e for e in result.history if e["safe"]]
    assert result.safe == bool(safe)
    if safe:
        assert result.speed == max(e["speed"] for e in safe) and result.falls == 0
    else:
        assert (result.falls, result.max_tilt_deg) == min((e["falls"], e["max_tilt_deg"]) for e in result.history)
    assert [e["velocity_factor"] for e in result.history] == sorted(e["velocity_factor"] for e in result.history)


def _scripted_trials(monkeypatch, outcomes):
    """Replace the calibration's MuJoCo trials by ``outcomes`` in call order, each (speed, falls,
    max tilt [deg]) of a one-trial row of 2 s; returns the list of the gaits walked."""
    from types import SimpleNamespace

    import quadctl.tuning_calibration as calibration

    walked = []
    script = iter(outcomes)

    def fake_row(config, policy, specs, seconds, label, terrain_label):
        speed, falls, tilt = next(script)
        walked.append(config.gait)
        return SimpleNamespace(speed_mean=speed, falls=falls, max_tilt_deg=tilt), [SimpleNamespace(duration=2.0)]

    monkeypatch.setattr(calibration, "evaluate_row", fake_row)
    return walked


def _calibrate(robot, **config):
    from quadctl.envs.config import EnvConfig
    from quadctl.splits import split_seeds
    from quadctl.suite import suite_terrain
    from quadctl.tuning_calibration import CalibrationConfig, calibrated_gait

    base = EnvConfig(terrain=suite_terrain("bumps", 3, split_seeds("train", 1)))
    return calibrated_gait(robot, base, CalibrationConfig(trials=1, seconds=2.0, **config))


def test_a_factor_that_falls_does_not_end_the_sweep(robot, monkeypatch):
    # The factor-1 plan falls, the factor-2 plan (faster) does not: both walk, the second wins,
    # and no cap is bisected (the fastest plan is safe).
    walked = _scripted_trials(monkeypatch, [(0.6, 1, 70.0), (1.0, 0, 20.0)])
    result = _calibrate(robot, budget_s=20.0, velocity_factors=(1.0, 2.0))
    assert [e["velocity_factor"] for e in result.history] == [1.0, 2.0]
    assert [e["cap"] for e in result.history] == [None, None]
    assert result.speed == 1.0 and result.falls == 0 and result.params == walked[1]


def test_a_trial_that_nearly_fell_is_not_safe(robot, monkeypatch):
    # No fall, but 50 degrees of tilt: not safe, so the cap is bisected below that plan.
    _scripted_trials(monkeypatch, [(1.0, 0, 50.0), (0.3, 0, 10.0)])
    result = _calibrate(robot, budget_s=4.0, velocity_factors=(2.0,))
    first, second = result.history
    assert not first["safe"] and second["safe"]
    assert result.speed == 0.3 and result.params.to_dict() == second["params"]


def test_the_cap_bisection_is_geometric_between_the_safe_speed_and_the_unsafe_cap(robot, monkeypatch):
    # Unsafe plan, then safe, unsafe: caps sqrt(min_speed * top), then sqrt(cap1 * top), then
    # sqrt(cap1 * cap2).
    _scripted_trials(monkeypatch, [(1.0, 1, 70.0), (0.2, 0, 10.0), (0.5, 1, 65.0), (0.3, 0, 12.0)])
    result = _calibrate(robot, budget_s=8.0, velocity_factors=(2.0,), min_speed=0.02)
    top, *bisected = result.history
    caps = [e["cap"] for e in bisected]
    assert caps[0] == pytest.approx(math.sqrt(0.02 * top["nominal_speed"]))
    assert caps[1] == pytest.approx(math.sqrt(caps[0] * top["nominal_speed"]))
    assert caps[2] == pytest.approx(math.sqrt(caps[0] * caps[1]))
    assert result.speed == 0.3 and result.sim_seconds == 8.0


def test_the_cap_bisection_starts_from_the_fastest_safe_speed(robot, monkeypatch):
    # The factor-1 plan is safe at 0.4 m/s, the faster factor-2 plan is not: the first cap is
    # sqrt(0.4 * that plan's nominal speed), at factor 2; the safe 0.4 m/s plan stays the answer
    # when the bisected one is not safe either.
    _scripted_trials(monkeypatch, [(0.4, 0, 15.0), (1.0, 1, 70.0), (0.9, 1, 65.0)])
    result = _calibrate(robot, budget_s=6.0, velocity_factors=(1.0, 2.0), min_speed=0.02)
    first, top, bisected = result.history
    assert bisected["velocity_factor"] == 2.0
    assert bisected["cap"] == pytest.approx(math.sqrt(0.4 * top["nominal_speed"]))
    assert result.safe and result.speed == 0.4 and result.params.to_dict() == first["params"]


def test_with_no_safe_candidate_the_fewest_falls_then_the_least_tilt_wins(robot, monkeypatch):
    _scripted_trials(monkeypatch, [(0.5, 1, 70.0), (0.2, 1, 62.0), (0.1, 1, 66.0)])
    result = _calibrate(robot, budget_s=6.0, velocity_factors=(2.0,))
    assert len(result.history) == 3 and result.speed == 0.2
    assert not result.safe and result.falls == 1 and result.max_tilt_deg == 62.0


@pytest.mark.parametrize("factors", [(), (2.0, 1.0), (1.0, 5.0), "1.0"])
def test_calibration_config_refuses_bad_velocity_factors(factors):
    from quadctl.tuning_calibration import CalibrationConfig

    with pytest.raises(ConfigError, match="velocity_factors"):
        CalibrationConfig(velocity_factors=factors)


@pytest.mark.parametrize("tilt", [-1.0, 91.0, float("nan")])
def test_calibration_config_refuses_a_tilt_bound_outside_0_90(tilt):
    from quadctl.tuning_calibration import CalibrationConfig

    with pytest.raises(ConfigError, match="max_tilt_deg"):
        CalibrationConfig(max_tilt_deg=tilt)


@pytest.mark.parametrize("speed", [0.0, -0.1])
def test_calibration_config_refuses_a_floor_speed_that_is_not_positive(speed):
    from quadctl.tuning_calibration import CalibrationConfig

    with pytest.raises(ConfigError, match="min_speed"):
        CalibrationConfig(min_speed=speed)
