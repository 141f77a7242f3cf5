"""The robot runner (quadctl.deploy) and the ONNX export (training/export.py): the runner builds
the environment's observation from measurements, scales actions and drives the controller as the
environment does, imports neither torch nor SB3, and the ONNX graph matches the torch policy."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO_ROOT, load_script

pytest.importorskip("onnxruntime")
pytest.importorskip("onnx")

from quadctl.commands import CommandError
from quadctl.deploy import DeployRunner, MeasurementError, OnnxPolicy, RobotMeasurement
from quadctl.envs.config import EnvConfig, TerrainConfig
from quadctl.envs.walk import make_env
from quadctl.errors import ConfigError
from quadctl.policy_format import (
    MANIFEST_FILE,
    ONNX_FILE,
    POLICY_DIR,
    PolicyFormatError,
    build_onnx,
    load_torch_policy,
    read_manifest,
    read_verified,
    record_observations,
)
from quadctl.policy_format.manifest import manifest_bytes
from quadctl.training.policies import export_policy

SHIPPED = REPO_ROOT / "policies" / "adaptive_gait"
SHIPPED_POLICY = SHIPPED / POLICY_DIR
needs_shipped = pytest.mark.skipif(not (SHIPPED_POLICY / ONNX_FILE).is_file(), reason="no shipped ONNX policy")


example = load_script("examples/deploy_runner.py")


@needs_shipped
def test_runner_imports_neither_torch_nor_sb3():
    code = f"""
import json, sys
import numpy as np
from quadctl.deploy import DeployRunner, RobotMeasurement
runner = DeployRunner.from_directory({str(SHIPPED_POLICY)!r})
stand = runner.reset()
m = RobotMeasurement(stand, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3), np.ones(4),
                     np.array([0.0, 0.0, 0.17]), np.zeros(3))
out = runner.step(m)
print(json.dumps({{"modules": [n for n in ("torch", "stable_baselines3") if n in sys.modules],
                  "q": out.q_target.tolist(), "action": out.action.tolist()}}))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["modules"] == []
    assert len(result["q"]) == 12 and np.isfinite(result["q"]).all()
    assert len(result["action"]) == 16 and max(abs(a) for a in result["action"]) <= 1.0


@needs_shipped
def test_runner_matches_the_environment_step_by_step():
    """Fed the simulator's sensors, the runner sees the environment's observation (to 1e-9: its
    foot states come from the kinematics, not MuJoCo's sites), and with the same action its
    controller gives the environment's gait parameters bitwise and its joint targets to 1e-9."""
    runner = DeployRunner.from_directory(SHIPPED_POLICY)
    env = make_env(runner.env.for_trials(3.0, seeds=(10_000,)), robot=runner.robot)
    obs, _ = env.reset(seed=3, options={"randomize": True, "terrain_seed": 10_000})
    assert np.array_equal(runner.reset(), env.sim.data.ctrl[:12])
    worst_obs = worst_q = 0.0
    for _ in range(100):
        out = runner.step(example.measure(env.sim, env.sim.read()))
        worst_obs = max(worst_obs, float(np.abs(out.observation - obs).max()))
        assert np.array_equal(out.observation[65:], obs[65:])  # normalised gait parameters
        obs, *_ = env.step(out.action)
        assert runner.controller.params == env.controller.params
        worst_q = max(worst_q, float(np.abs(out.q_target - env.sim.data.ctrl[:12]).max()))
    assert worst_obs < 1e-9 and worst_q < 1e-9
    env.close()


@needs_shipped
@pytest.mark.parametrize("param_action", ["delta", "offset"])
def test_runner_scales_out_of_range_actions_as_the_environment(param_action):
    """Actions beyond [-1, 1] (a policy other than the clipped ONNX graph) are clipped and scaled
    exactly as the environment does, with the parameter entries as deltas or as offsets: same
    gait parameters, bitwise."""
    rng = np.random.default_rng(1)
    shipped = DeployRunner.from_directory(SHIPPED_POLICY)
    runner = DeployRunner(shipped.policy, shipped.env.replace(param_action=param_action), shipped.robot)
    assert runner.controller.param_action == param_action
    runner.policy = lambda o: rng.uniform(-3.0, 3.0, 16).astype(np.float32)
    env = make_env(runner.env.for_trials(1.0, seeds=(10_000,)), robot=runner.robot)
    env.reset(seed=0, options={"randomize": True, "terrain_seed": 10_000})
    runner.reset()
    for _ in range(20):
        out = runner.step(example.measure(env.sim, env.sim.read()))
        assert np.abs(out.action).max() > 1.0
        env.step(out.action)
        assert runner.controller.params == env.controller.params
        np.testing.assert_array_equal(runner.controller.residuals, env.controller.residuals)
    env.close()


def test_runner_builds_the_local_layout_too(robot):
    config = EnvConfig(action="residual", observation="local", terrain=TerrainConfig(world=None, seeds=(10_000,)))
    runner = DeployRunner(lambda o: np.zeros(12, dtype=np.float32), config, robot=robot)
    env = make_env(config.for_trials(2.0, seeds=(10_000,)), robot=robot)
    obs, _ = env.reset(seed=1, options={"randomize": True})
    runner.reset()
    rng = np.random.default_rng(0)
    for _ in range(30):
        got = runner.observation(example.measure(env.sim, env.sim.read()))
        assert got.shape == obs.shape == (63,)
        np.testing.assert_allclose(got, obs, rtol=0, atol=1e-9)
        obs, *_ = env.step(rng.uniform(-1, 1, 12).astype(np.float32))
    env.close()


def test_runner_builds_the_proprio_layout_with_a_command_as_the_command_environment(robot):
    """The robot-measurable layout (no position) with a command: the runner's observation is the
    command environment's, and its controller follows the same command to the same targets."""
    from quadctl.envs.command_walk import CommandWalkEnv, command_terrain

    config = CommandWalkEnv.default_config.replace(terrain=command_terrain(1, (10_000,)))
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (30, 16)).astype(np.float32)
    runner = DeployRunner(lambda o: actions[runner_steps[0]], config, robot=robot)
    env = make_env(config.for_trials(2.0, seeds=(10_000,)), robot=robot)
    obs, _ = env.reset(seed=1, options={"randomize": True, "command": (0.4, -0.1, 0.3)})
    runner.reset()
    runner.set_command(0.4, -0.1, 0.3)
    runner_steps = [0]
    for k in range(30):
        runner_steps[0] = k
        m = example.measure(env.sim, env.sim.read())._replace(
            base_position_estimate=None, base_height_above_terrain_estimate=None
        )
        out = runner.step(m)
        assert out.observation.shape == obs.shape == (44,)
        np.testing.assert_allclose(out.observation, obs, rtol=0, atol=1e-9)
        obs, *_ = env.step(out.action)
        assert runner.controller.params == env.controller.params
        assert runner.controller.command == env.controller.command
    with pytest.raises(CommandError, match="vx"):
        runner.set_command(9.0, 0.0, 0.0)
    env.close()


def test_runner_refuses_a_command_for_a_policy_without_commands(robot):
    runner = DeployRunner(lambda o: np.zeros(12, dtype=np.float32), EnvConfig(action="residual"), robot=robot)
    with pytest.raises(ConfigError, match="commands"):
        runner.set_command(0.1, 0.0, 0.0)


@needs_shipped
def test_runner_names_missing_or_bad_measurements():
    runner = DeployRunner.from_directory(SHIPPED_POLICY)
    stand = runner.reset()
    good = RobotMeasurement(stand, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3), np.ones(4), np.zeros(3), None)
    with pytest.raises(MeasurementError, match="base_velocity_estimate is None"):
        runner.step(good)
    with pytest.raises(MeasurementError, match=r"joint_velocities has shape \(3,\)"):
        runner.step(good._replace(joint_velocities=np.zeros(3), base_velocity_estimate=np.zeros(3)))
    with pytest.raises(MeasurementError, match="imu_orientation holds NaN"):
        runner.step(good._replace(imu_orientation=np.array([np.nan, 0, 0, 0]), base_velocity_estimate=np.zeros(3)))
    with pytest.raises(MeasurementError, match="zero quaternion"):
        runner.step(good._replace(imu_orientation=np.zeros(4), base_velocity_estimate=np.zeros(3)))
    with pytest.raises(MeasurementError, match="base_position_estimate holds NaN"):
        runner.step(good._replace(base_position_estimate=np.full(3, np.nan), base_velocity_estimate=np.zeros(3)))


@needs_shipped
def test_onnx_policy_matches_torch_on_recorded_observations():
    """The shipped ``policy.onnx`` and a graph built now from the weights, against the torch policy."""
    torch_policy = load_torch_policy(SHIPPED_POLICY)
    obs = record_observations(torch_policy.data.env, torch_policy, 300)
    reference = np.array([torch_policy(o) for o in obs])
    extreme = np.random.default_rng(0).choice([-1e6, 1e6], size=(200, obs.shape[1]))
    extreme_reference = np.array([torch_policy(o) for o in extreme])
    for model in (read_verified(SHIPPED_POLICY)[ONNX_FILE], build_onnx(torch_policy.data)):
        onnx_policy = OnnxPolicy(model)
        single = np.array([onnx_policy(o) for o in obs])
        assert np.abs(single - reference).max() <= 1e-5
        assert np.abs(onnx_policy.batch(obs) - reference).max() <= 1e-5
        # Normalisation clipping and action bounds are inside the graph: extreme raw observations
        # give the torch policy's actions, clipped at both bounds.
        a = onnx_policy.batch(extreme)
        assert np.abs(a - extreme_reference).max() <= 1e-5
        assert a.max() == 1.0 and a.min() == -1.0


@needs_shipped
def test_one_observation_calls_return_their_own_arrays_and_refuse_a_wrong_size():
    """Single calls run through buffers bound to the session: each returns a new array (a later
    call does not change an earlier result), and a wrong size raises rather than broadcasting."""
    policy = OnnxPolicy(read_verified(SHIPPED_POLICY)[ONNX_FILE])
    obs = np.random.default_rng(2).normal(size=(2, policy.observation_dim))
    first = policy(obs[0])
    kept = first.copy()
    second = policy(obs[1])
    np.testing.assert_array_equal(first, kept)
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(np.array([first, second]), policy.batch(obs))
    for bad in (np.zeros(policy.observation_dim - 1), 0.5, np.zeros((2, policy.observation_dim))):
        with pytest.raises(ValueError, match="cannot reshape"):
            policy(bad)


@needs_shipped
def test_export_cli_writes_a_listed_onnx_file_that_the_runner_loads(tmp_path):
    export = load_script("training/export.py")
    d = export_policy(SHIPPED, tmp_path / "policy", trust=True)
    assert ONNX_FILE not in read_manifest(d)
    with pytest.raises(PolicyFormatError, match=r"policy\.onnx: not in the policy directory.*training/export\.py"):
        DeployRunner.from_directory(d)
    out = tmp_path / "parity.json"
    assert export.main([str(d), "--observations", "200", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    assert figures["observations"] == 200 and figures["max_abs_diff_single"] <= 1e-5
    assert ONNX_FILE in read_manifest(d)
    assert DeployRunner.from_directory(d).env == load_torch_policy(d).data.env
    # A tolerance the graph cannot meet writes nothing.
    d2 = export_policy(SHIPPED, tmp_path / "policy2", trust=True)
    assert export.main([str(d2), "--observations", "50", "--tolerance", "0"]) == 1
    assert ONNX_FILE not in read_manifest(d2)


def test_export_cli_help_documents_the_graph(capsys):
    export = load_script("training/export.py")
    with pytest.raises(SystemExit):
        export.main(["--help"])
    text = capsys.readouterr().out
    assert "float64" in text and "--trust-pickle" in text and "policy.onnx" in text


@needs_shipped
def test_a_payload_in_place_of_the_onnx_file_is_refused(tmp_path):
    import pickle

    marker = tmp_path / "MARKER"

    class Payload:
        def __reduce__(self):
            return (exec, (f"open({str(marker)!r}, 'w').write('pwned')",))

    d = tmp_path / "policy"
    shutil.copytree(SHIPPED_POLICY, d)
    (d / ONNX_FILE).write_bytes(pickle.dumps(Payload()))
    files = {p.name: p.read_bytes() for p in d.iterdir() if p.name != MANIFEST_FILE}
    (d / MANIFEST_FILE).write_bytes(manifest_bytes(files))
    with pytest.raises(PolicyFormatError, match=rf"policy file {d / ONNX_FILE}: not an ONNX model"):
        DeployRunner.from_directory(d)
    assert not marker.exists()


@pytest.mark.parametrize(
    ("blocked", "statement", "message"),
    [
        (
            "onnxruntime",
            "import quadctl.deploy",
            "quadctl.deploy needs the 'onnxruntime' package, which is not installed: pip install quadctl[deploy]",
        ),
        (
            "onnx",
            "from quadctl.policy_format import read_policy_dir\n"
            "from quadctl.policy_format.onnx_graph import build_onnx\n"
            f"build_onnx(read_policy_dir({str(REPO_ROOT / 'policies' / 'adaptive_gait' / 'policy')!r}))",
            "ONNX export needs the 'onnx' package, which is not installed: pip install quadctl[export]",
        ),
    ],
)
def test_a_missing_extra_is_a_typed_error_naming_the_install(blocked, statement, message):
    code = (
        "import sys\n"
        f"sys.modules[{blocked!r}] = None\n"
        "from quadctl.errors import MissingExtraError\n"
        "try:\n" + "".join(f"    {line}\n" for line in statement.splitlines()) + "except MissingExtraError as exc:\n"
        "    print(exc)\n"
        "    sys.exit(3)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 3, done.stderr
    assert done.stdout.strip() == message


def test_the_state_estimate_skips_the_foot_kinematics_only_where_no_observation_reads_them(robot):
    from quadctl.deploy.state import StateEstimate

    config = EnvConfig(terrain=TerrainConfig(world="flat"))
    env = make_env(config.for_trials(1.0, seeds=(10_000,)), robot=robot)
    env.reset(seed=0)
    m = example.measure(env.sim, env.sim.read())
    env.close()
    proprio, _ = StateEstimate(robot, "proprio").reading(m)
    reference, _ = StateEstimate(robot, "reference").reading(m)
    assert np.isnan(proprio.foot_pos).all() and np.isnan(proprio.foot_vel).all()
    # Everything else is the same estimate (the proprio layout places the base at the origin).
    np.testing.assert_array_equal(proprio.packed[3:37], reference.packed[3:37])
    np.testing.assert_array_equal(proprio.packed[61:], reference.packed[61:])
    assert np.isfinite(reference.packed).all()


def test_the_state_estimate_normalises_the_quaternion_as_the_simulator_does(robot):
    """The deploy runner's quaternion is Simulation.read's to the bit (its squares summed left to
    right, as finish_packed sums them), for quaternions of any norm the IMU may send."""
    from quadctl.deploy.state import StateEstimate
    from quadctl.sim import finish_packed

    config = EnvConfig(terrain=TerrainConfig(world="flat"))
    env = make_env(config.for_trials(1.0, seeds=(10_000,)), robot=robot)
    env.reset(seed=0)
    m = example.measure(env.sim, env.sim.read())
    env.close()
    rng = np.random.default_rng(3)
    quats = rng.normal(size=(500, 4)) * rng.uniform(0.2, 5.0, size=(500, 1))
    rows = np.zeros((len(quats), 65))
    rows[:, 3:7] = quats
    finish_packed(rows)
    estimate = StateEstimate(robot, "reference")
    got = np.array([estimate.reading(m._replace(imu_orientation=q))[0].body_quat for q in quats])
    np.testing.assert_array_equal(got, rows[:, 3:7])


@pytest.mark.skipif(
    not (REPO_ROOT / "policies" / "deployable" / POLICY_DIR / ONNX_FILE).is_file(),
    reason="no shipped deployable policy",
)
def test_bench_deploy_section_reports_the_runner_step_of_the_deployable_policy(tmp_path):
    """``benchmarks/bench.py --sections deploy`` writes deploy_us_per_step (the issue's key) for the
    shipped deployable policy, beside its policy and controller parts (no target asserted: speed is
    the benchmark's to report, not a unit test's)."""
    bench = load_script("benchmarks/bench.py")
    out = tmp_path / "bench.json"
    assert bench.main(["--sections", "deploy", "--repeats", "1", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["sections"] == ["deploy"] and result["deploy_policy"].endswith("deployable/policy")
    parts = result["deploy_policy_us_per_step"], result["deploy_controller_us_per_step"]
    # both parts measured (a timer that never ran reads 0), each a part of the whole step
    assert 0 < min(parts) and max(parts) < result["deploy_us_per_step"] and len(result["deploy_runs"]) == 1


def test_a_custom_controller_period_keeps_the_policy_at_its_training_rate(robot):
    """dt_control = 10 ms under a 20 ms policy period: the policy acts every second tick (5 times
    in 10 ticks, 50 Hz), the controller every tick; a period that does not divide 20 ms is refused."""
    config = EnvConfig(action="residual")
    calls = []

    def policy(obs):
        calls.append(obs)
        return np.zeros(12, dtype=np.float32)

    runner = DeployRunner(policy, config, robot=robot, dt_control=0.01)
    assert runner.control_ticks == 2
    stand = runner.reset()
    m = RobotMeasurement(
        stand, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3), np.ones(4), np.zeros(3), np.zeros(3)
    )
    acted = [runner.step(m).action is not None for _ in range(10)]
    assert acted == [True, False] * 5 and len(calls) == 5
    for bad in (0.015, 0.04):
        with pytest.raises(ConfigError, match=rf"dt_control = {bad} .*policy_dt = 0.02 s"):
            DeployRunner(policy, config, robot=robot, dt_control=bad)


def test_the_controller_levels_and_holds_heading_from_the_normalised_quaternion(robot):
    """The IMU's quaternion need not be normalised: scaled by 0.5 or 2 (exact in floating point),
    the same pose gives bitwise the same joint targets on policy and controller-only ticks, and
    the pose (roll 0.1 rad, yaw 0.5 rad) moves them away from those of the level pose."""
    config = EnvConfig(action="residual")
    runner = DeployRunner(lambda o: np.zeros(12, dtype=np.float32), config, robot=robot, dt_control=0.01)
    (cr, sr), (cy, sy) = (np.cos(0.05), np.sin(0.05)), (np.cos(0.25), np.sin(0.25))
    q = np.array([cy * cr, cy * sr, sy * sr, sy * cr])  # yaw 0.5 rad times roll 0.1 rad
    targets = {}
    for scale in (0.0, 1.0, 0.5, 2.0):  # 0.0: the level pose
        stand = runner.reset()
        quat = np.array([1.0, 0.0, 0.0, 0.0]) if scale == 0.0 else q * scale
        m = RobotMeasurement(stand, np.zeros(12), quat, np.zeros(3), np.ones(4), np.zeros(3), np.zeros(3))
        targets[scale] = np.array([runner.step(m).q_target for _ in range(6)])
    np.testing.assert_array_equal(targets[0.5], targets[1.0])
    np.testing.assert_array_equal(targets[2.0], targets[1.0])
    assert np.abs(targets[1.0] - targets[0.0]).max() > 1e-3


@pytest.mark.parametrize("layout", ["reference", "local", "proprio"])
def test_non_finite_foot_contacts_are_refused_naming_the_field(robot, layout):
    """A NaN or infinite contact flag is a MeasurementError, not a foot read as off the ground."""
    from quadctl.deploy.state import StateEstimate

    estimate = StateEstimate(robot, layout)
    good = RobotMeasurement(
        robot.q_nominal(),
        np.zeros(12),
        np.array([1.0, 0, 0, 0]),
        np.zeros(3),
        np.ones(4),
        np.zeros(3),
        np.zeros(3),
        0.2,
    )
    reading, _ = estimate.reading(good)
    np.testing.assert_array_equal(reading.foot_contact, [1.0, 1.0, 1.0, 1.0])
    for bad in (np.nan, np.inf):
        contacts = np.array([1.0, bad, 0.0, 1.0])
        with pytest.raises(MeasurementError, match="foot_contacts holds NaN or infinite values"):
            estimate.reading(good._replace(foot_contacts=contacts))


@pytest.mark.skipif(
    not (REPO_ROOT / "policies" / "command_walk" / POLICY_DIR / ONNX_FILE).is_file(), reason="no shipped command policy"
)
def test_deploy_runner_example_follows_the_trials_commands(tmp_path):
    """examples/deploy_runner.py on the command policy: the runner follows the evaluation trial's
    commands (trial 3 draws a first command at its reset and resamples 1.04 s later), so the two
    distances agree as for the other policies, to well under 1 %."""
    out = tmp_path / "result.json"
    policy = REPO_ROOT / "policies" / "command_walk" / POLICY_DIR
    assert example.main(["--policy", str(policy), "--trial", "3", "--seconds", "2", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert not result["runner"]["fell"] and not result["evaluate"]["fell"]
    assert result["runner"]["time"] == result["evaluate"]["time"]
    assert abs(result["evaluate"]["distance"]) > 0.3  # it walks
    assert abs(result["relative_difference"]) < 1e-3


def test_deploy_runner_example_detects_a_fall_at_the_robots_scaled_fall_height(robot):
    """The example's fall is evaluate.py's: the trunk below FALL_HEIGHT times the robot's height
    scale above the terrain (0.05 m for quadctl's robot, 0.0747 m for the Go1, 1.49 times taller)."""
    from quadctl.evaluation import FALL_HEIGHT
    from quadctl.robot import load_robot
    from quadctl.robots import RobotDataMissingError
    from quadctl.ros2.bridge import make_simulation
    from quadctl.worlds import world_for_robot

    try:
        go1 = load_robot("go1")
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")
    for r, fall_height in ((robot, 0.05), (go1, 0.07465)):
        assert FALL_HEIGHT * r.scale.height == pytest.approx(fall_height, abs=1e-4)
        sim = make_simulation(world_for_robot("flat", r), r)
        sim.reset(r.q_nominal())
        reading = sim.read()
        for z, fallen in ((fall_height - 0.002, True), (fall_height + 0.002, False)):
            low = reading._replace(body_pos=np.array([0.0, 0.0, z]))
            assert example.has_fallen(sim, low) is fallen, (r.name, z)
