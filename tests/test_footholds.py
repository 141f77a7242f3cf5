"""Foothold heights from the terrain map (quadctl.footholds, EnvConfig.footholds): the planner's
rule, the controller's input, the configuration field, and what it buys a fixed gait on stairs."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REPO_ROOT

from quadctl.controller import AdaptiveController
from quadctl.deploy import DeployRunner
from quadctl.envs import EnvConfig, TerrainConfig, make_env
from quadctl.errors import ActionError, ConfigError
from quadctl.footholds import POINTS_PER_LEG, FootholdPlanner, Footholds
from quadctl.gait import load_gait
from quadctl.robot import load_robot
from quadctl.suite import suite_env

CFG = Footholds(lift=0.25, drop=0.75, radius=0.04, max_offset=0.1)


def _heights(ground, landing):
    """(1, 4 * POINTS_PER_LEG) lookups: each leg's foot at ``ground``, its landing samples at ``landing``."""
    h = np.empty((1, 4, POINTS_PER_LEG))
    h[0, :, 0] = ground
    h[0, :, 1:] = np.asarray(landing, dtype=float)[:, None]
    return h.reshape(1, -1)


def test_stance_feet_stand_on_the_ground_and_swing_feet_climb_to_the_landing():
    planner = FootholdPlanner(CFG, 1)
    duty = np.array([0.5])
    stance = np.zeros((1, 4), dtype=bool)
    # On flat ground nothing moves.
    flat = planner.offsets(_heights([0.0] * 4, [0.0] * 4), stance, np.zeros((1, 4)), duty)
    np.testing.assert_array_equal(flat, 0.0)
    # Leg 0 steps onto a 6 cm step ahead; the other three stay on the floor.
    swing = np.array([[True, False, False, False]])
    lift = []
    for s in (0.0, 0.125, 0.25, 0.5, 0.75, 0.875):
        phase = np.array([[0.5 + 0.5 * s, 0.0, 0.0, 0.0]])
        lift.append(planner.offsets(_heights([0.0] * 4, [0.06, 0.0, 0.0, 0.0]), swing, phase, duty)[0])
    z0 = [z[0] for z in lift]
    assert z0 == pytest.approx([0.0, 0.03, 0.06, 0.06, 0.06, 0.06])  # up by `lift`, then held: the landing is higher
    assert all(z[1:].tolist() == [0.0, 0.0, 0.0] for z in lift)  # the reference is the feet's own ground
    # It lands: now it stands on the step, and every offset is relative to the four feet's mean.
    landed = planner.offsets(_heights([0.06, 0.0, 0.0, 0.0], [0.0] * 4), stance, np.zeros((1, 4)), duty)[0]
    assert landed == pytest.approx([0.045, -0.015, -0.015, -0.015])
    np.testing.assert_array_equal(planner.stance[0], [0.06, 0.0, 0.0, 0.0])
    # Stepping down: the foot holds its lift-off height until `drop`, then goes down to the landing.
    down = []
    for s in (0.5, 0.75, 0.875):
        phase = np.array([[0.5 + 0.5 * s, 0.0, 0.0, 0.0]])
        down.append(planner.offsets(_heights([0.06, 0.0, 0.0, 0.0], [0.0] * 4), swing, phase, duty)[0][0])
    assert down == pytest.approx([0.045, 0.045, 0.015])
    # Offsets are clipped, and a reset forgets the stance heights.
    high = planner.offsets(_heights([0.5, 0.0, 0.0, 0.0], [0.0] * 4), stance, np.zeros((1, 4)), duty)[0]
    assert high[0] == pytest.approx(0.1)
    planner.reset([0])
    np.testing.assert_array_equal(planner.offsets(_heights([0.2] * 4, [0.2] * 4), stance, np.zeros((1, 4)), duty), 0.0)


def test_points_are_the_feet_and_the_square_around_their_landing():
    planner = FootholdPlanner(CFG, 1, scale=2.0)  # another robot: twice the radius
    feet = np.array([[[1.0, 0.1], [1.0, -0.1], [0.6, 0.1], [0.6, -0.1]]])
    swing = np.array([[True, False, False, True]])
    phase = np.array([[0.75, 0.2, 0.2, 0.5]])  # legs 0 and 3 half-way and at the start of their swings
    xs, ys = planner.points(feet, swing, phase, np.array([0.1]), np.array([0.5]), np.array([1.0]), np.array([0.0]))
    xs, ys = xs.reshape(4, POINTS_PER_LEG), ys.reshape(4, POINTS_PER_LEG)
    np.testing.assert_array_equal(xs[:, 0], feet[0, :, 0])
    # Landing: the foot plus (1 - s) * step_length / duty along the heading (a stance foot: a whole swing).
    np.testing.assert_allclose(xs[:, 1], feet[0, :, 0] + [0.1, 0.2, 0.2, 0.2])
    np.testing.assert_allclose(xs[0, 1:], 1.1 + np.array([0.0, 0.08, -0.08, 0.0, 0.0]))
    np.testing.assert_allclose(ys[0, 1:], 0.1 + np.array([0.0, 0.0, 0.0, 0.08, -0.08]))


def test_the_controller_adds_the_lift_to_its_foot_targets():
    robot = load_robot()
    a, b = AdaptiveController(robot), AdaptiveController(robot)
    for c in (a, b):
        c.reset()
    b.set_foot_lift([0.01, -0.02, 0.0, 0.03])
    pa, pb = a.step(0.02).p_feet_target, b.step(0.02).p_feet_target
    np.testing.assert_allclose(pb - pa, [[0, 0, 0.01], [0, 0, -0.02], [0, 0, 0], [0, 0, 0.03]], atol=1e-15)
    b.set_foot_lift(None)
    np.testing.assert_array_equal(a.step(0.02).p_feet_target, b.step(0.02).p_feet_target)
    with pytest.raises(ActionError, match="foot lift"):
        b.set_foot_lift([0.0, 0.0, np.nan, 0.0])
    with pytest.raises(ActionError, match="foot lift"):
        b.set_foot_lift([0.0, 0.0])


def test_the_configuration_field():
    terrain = TerrainConfig(world=None, seeds=(1,))
    cfg = EnvConfig(terrain=terrain, footholds=Footholds())
    assert EnvConfig.from_dict(cfg.to_dict()) == cfg
    assert "footholds" not in EnvConfig(terrain=terrain).to_dict()  # records without it stay as they were
    assert EnvConfig.from_dict({**EnvConfig(terrain=terrain).to_dict(), "footholds": True}) == cfg
    assert EnvConfig.from_kwargs(EnvConfig(terrain=terrain), footholds={"radius": 0.02}).footholds.radius == 0.02
    with pytest.raises(ConfigError, match="world file"):
        EnvConfig(footholds=Footholds())  # the "train" world is not a generated heightfield
    assert EnvConfig(terrain=TerrainConfig(world="flat"), footholds=Footholds()).footholds == Footholds()
    with pytest.raises(ConfigError, match="one of lift, drop, radius, max_offset"):
        EnvConfig.from_dict({"terrain": terrain.to_dict(), "footholds": {"height": 0.1}})
    with pytest.raises(ConfigError, match="drop"):
        Footholds(lift=0.6, drop=0.5)
    with pytest.raises(ConfigError, match="max_offset"):
        Footholds(max_offset=0.0)
    with pytest.raises(ConfigError, match="elevation map"):
        DeployRunner(lambda obs: np.zeros(16, dtype=np.float32), cfg)


def _walk(config: EnvConfig, seed: int) -> tuple[float, bool]:
    env = make_env(config)
    env.reset(seed=1000, options={"terrain_seed": seed})
    x0 = env.sim.data.qpos[0]
    for _ in range(400):  # 8 s
        _, _, fell, _, _ = env.step(np.zeros(config.action_dim, dtype=np.float32))
        if fell:
            return float(env.sim.data.qpos[0] - x0), True
    return float(env.sim.data.qpos[0] - x0), False


def test_footholds_take_the_searched_gait_up_the_stairs():
    """The gait searched with footholds (gaits/search_footholds) climbs level-3 stairs with them and
    stops at the first step without them (the blind searched gait stops there too)."""
    gait = load_gait(REPO_ROOT / "gaits" / "search_footholds" / "stairs_up_L3.yaml")
    seed = 20_000
    base = suite_env(EnvConfig(gait=gait), "stairs_up", 3, (seed,), 9.0)
    blind, _ = _walk(base, seed)
    seeing, fell = _walk(base.replace(footholds=Footholds()), seed)
    assert blind < 1.3  # the first riser is about 1 m ahead of the start
    assert seeing > 2.0 and not fell, (blind, seeing)


def test_the_suite_table_divides_by_both_tuned_gaits():
    import dataclasses

    from quadctl.evaluation import RowSummary
    from quadctl.suite_report import SuiteRow, markdown_table

    def row(controller: str, distance: float) -> SuiteRow:
        values = {f.name: 0.0 for f in dataclasses.fields(RowSummary)}
        values.update(controller=controller, terrain="test", trials=20, falls=0, left_terrain=0)
        values.update(distance_mean=distance, distance_ci_low=distance, distance_ci_high=distance)
        values.update(on_terrain_distance_mean=distance / 2)  # as if every trial left at half way
        return SuiteRow(controller, "stairs_up", 3, RowSummary(**values))

    plain = [row("Tuned fixed gait", 1.0), row("Adaptive RL", 3.0)]
    assert "vs tuned + footholds" not in markdown_table(plain)
    table = markdown_table([*plain, row("Tuned fixed gait + footholds", 4.0)])
    assert "| vs tuned fixed gait | vs tuned + footholds |" in table.splitlines()[0]
    assert "| Left terrain | On terrain | CoT | Froude |" in table.splitlines()[0]
    assert "| Adaptive RL | 3.00 [3.00, 3.00] m | 0% | 0/20 | 0 | 1.50 m | 0.00 | 0.00 | 3.00x | 0.75x |" in table
    feet = "| Tuned fixed gait + footholds | 4.00 [4.00, 4.00] m | 0% | 0/20 | 0 | 2.00 m | 0.00 | 0.00 | 4.00x |  |"
    assert feet in table


def test_on_flat_ground_footholds_change_nothing():
    base = EnvConfig(terrain=TerrainConfig(world="flat"), episode_seconds=2.0)
    plain, seeing = make_env(base), make_env(base.replace(footholds=Footholds()))
    obs_a, _ = plain.reset(seed=3)
    obs_b, _ = seeing.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(50):
        action = rng.uniform(-1, 1, size=base.action_dim).astype(np.float32)
        obs_a, *_ = plain.step(action)
        obs_b, *_ = seeing.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
    assert seeing.controller._foot_lift == [0.0] * 12  # it ran, with nothing to lift
