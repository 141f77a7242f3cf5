"""Drive the simulated robot through quadctl.deploy's runner alone, reading the simulator as a
robot's sensors are read, and compare with training/evaluate.py's distance for the same trial.

    python examples/deploy_runner.py                                  # adaptive policy, trial 0
    python examples/deploy_runner.py --policy policies/residual_walk/policy --trial 1
    python examples/deploy_runner.py --no-compare                     # the runner only (no torch)
    python examples/deploy_runner.py --seconds 5 --bag runs/deploy_bags  # ROS 2 bags (pip install quadctl[ros2])

The trial is evaluate.py's trial ``--trial`` of the rough row: test terrain seed 20000 + i, reset
seed 1000 + i (perturbed start), 17 s simulated, terrain level 4, without the policy's training
randomisation (both sides). The simulator only places the
robot and settles it (the environment's reset); from then on every joint target comes from
``DeployRunner.step``, fed with a :class:`~quadctl.deploy.RobotMeasurement` read like a robot's
sensors: joint encoders, the IMU (orientation quaternion, gyro), foot contact switches, and the
base position and linear velocity, which a robot estimates and which are taken here from the
simulator (``base_position_estimate``, ``base_velocity_estimate``). Foot positions and velocities,
on the layouts that read them (reference, local), the runner computes itself from the kinematics.

A policy trained with commands follows the trial's commands: the environment's command schedule
(the command its reset draws from the reset seed, and the resamples it draws while the trial
runs, at the same simulated times) is handed to ``DeployRunner.set_command`` where the
environment's step takes it, after the policy has seen the observation and before its action is
applied, so both trials follow the same commands on the same ticks.

Distance is measured as evaluate.py measures it (along the start heading, simulated time), and a
fall as it detects one (:func:`has_fallen`). ``--compare`` (default) then runs evaluate.py's own
trial (the torch policy in the environment) and prints both distances and their difference. They
do not agree to the bit: the runner's ONNX actions differ from torch's by up to ~1e-6, its foot
states (from the kinematics; reference and local layouts) differ from MuJoCo's foot sensors by up
to ~1e-13, and a 17 s walk amplifies such differences (measured: -0.27 % and +0.13 % for the
adaptive policy's trials 0 and 1, -0.26 % for the residual policy's trial 0, -0.001 % for the
command policy's trial 0; see tests/test_deploy.py for the step-by-step agreement).

``--bag DIR`` records the runner's trial as a ROS 2 bag (MCAP; quadctl.ros2.TrialBags), stamped with
simulated time: ``DIR/runner_<trial>`` holds /clock, /joint_states, /joint_targets (the runner's
joint targets), /imu, /odom, /tf and /foot_contacts at every controller tick (50 Hz), after each
tick's physics, and, for a policy trained with commands, /cmd_vel and /cmd_vel_in_force (the
runner's command in force). With ``--compare``, ``DIR/evaluate_<trial>`` holds evaluate.py's trial
recorded the same way (at every policy step), for a side-by-side look in Foxglove.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, positive_float
from quadctl.deploy import DeployRunner, RobotMeasurement
from quadctl.envs.walk import TILT_LIMIT, make_env
from quadctl.evaluation import FALL_HEIGHT
from quadctl.sim import SensorReading, Simulation, quat_to_rpy
from quadctl.splits import SPLITS

if TYPE_CHECKING:
    from quadctl.ros2.bag import TrialBags

REPO = Path(__file__).resolve().parent.parent
#: evaluate.py's first reset seed and rough terrain level.
RESET_SEED_START = 1000
LEVEL = 4


def measure(sim: Simulation, r: SensorReading) -> RobotMeasurement:
    """What a robot would read at this instant (estimates taken from the simulator)."""
    ground = sim.terrain_height(float(r.body_pos[0]), float(r.body_pos[1]))
    return RobotMeasurement(
        joint_positions=r.q.copy(),
        joint_velocities=r.dq.copy(),
        imu_orientation=r.body_quat.copy(),
        imu_angular_velocity=r.body_angvel.copy(),
        foot_contacts=r.foot_contact > 0.5,
        base_position_estimate=r.body_pos.copy(),
        base_velocity_estimate=r.body_linvel.copy(),
        base_height_above_terrain_estimate=float(r.body_pos[2] - ground),
    )


def has_fallen(sim: Simulation, r: SensorReading) -> bool:
    """evaluate.py's fall: roll or pitch beyond ``TILT_LIMIT`` [rad], or the trunk less than
    ``FALL_HEIGHT`` scaled to the robot's hip height (``robot.scale.height``) above the terrain
    under it [m]."""
    roll, pitch, _ = quat_to_rpy(r.body_quat)
    fall_height = FALL_HEIGHT * sim.robot.scale.height
    low = r.body_pos[2] - sim.terrain_height(r.body_pos[0], r.body_pos[1]) < fall_height
    return max(abs(roll), abs(pitch)) > TILT_LIMIT or bool(low)


def run_with_runner(
    policy_dir: Path,
    terrain_seed: int,
    reset_seed: int,
    seconds: float,
    bags: TrialBags | None = None,
    bag_name: str = "runner",
) -> dict:
    """One trial driven by the runner; distance along the start heading [m], fall, simulated time
    at the end [s]. With ``bags``, every tick is recorded into the bag ``bag_name``. A command
    policy follows the environment's command schedule of the trial (see the module docstring)."""
    runner = DeployRunner.from_directory(policy_dir)
    # No domain randomisation: its observation noise, latency and pushes act inside the
    # environment's step, which the runner does not use (it reads the robot and sets its servos).
    env_config = runner.env.replace(terrain_level=LEVEL, randomization=None).for_trials(seconds, seeds=(terrain_seed,))
    env = make_env(env_config, robot=runner.robot)
    env.reset(seed=reset_seed, options={"randomize": True, "terrain_seed": terrain_seed})
    sim = env.sim
    stand = runner.reset()
    if not np.array_equal(stand, sim.data.ctrl[: len(stand)]):
        print("note: the runner's standing targets differ from the environment's")
    schedule = env.commands
    if schedule is not None:
        runner.set_command(*schedule.command)  # the reset's draw
        policy = runner.policy

        def policy_then_command(obs: np.ndarray) -> np.ndarray:
            # The environment's step resamples after the observation, before the action.
            action = policy(obs)
            if schedule.update(env.np_random, sim.time):
                runner.set_command(*schedule.command)
            return action

        runner.policy = policy_then_command
    start = sim.read()
    yaw0 = float(quat_to_rpy(start.body_quat)[2])
    heading = np.array([math.cos(yaw0), math.sin(yaw0)])
    p0 = start.body_pos[:2].copy()
    steps = round(seconds / env.dt_policy) * runner.control_ticks
    fell = False
    r = start
    for _ in range(steps):
        out = runner.step(measure(sim, r))
        sim.set_joint_targets(out.q_target)
        sim.step()
        r = sim.read()
        if bags is not None:
            bags.recorder(bag_name).record(sim, r, out.q_target, runner.command)
        if has_fallen(sim, r):
            fell = True
            break
    env.close()
    distance = float((sim.read().body_pos[:2] - p0) @ heading)
    return {"distance": distance, "fell": fell, "time": sim.time}


def run_with_evaluate(
    policy_dir: Path,
    terrain_seed: int,
    reset_seed: int,
    seconds: float,
    on_step: Callable[[object], None] | None = None,
) -> dict:
    """evaluate.py's trial: the torch policy (bitwise SB3's) in the environment; ``on_step(env)``
    after every step."""
    from quadctl.evaluation import run_trial
    from quadctl.training import load_policy

    trained = load_policy(policy_dir)
    config = trained.env.replace(terrain_level=LEVEL, randomization=None)  # as the runner's trial
    env = make_env(config.for_trials(seconds, seeds=(terrain_seed,)))
    t = run_trial(env, trained.policy, seconds=seconds, seed=reset_seed, terrain_seed=terrain_seed, on_step=on_step)
    env.close()
    return {"distance": t.distance, "fell": t.fell, "time": env.sim.time}


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--policy",
        type=Path,
        default=REPO / "policies" / "adaptive_gait" / "policy",
        help="the pickle-free policy directory (with policy.onnx: training/export.py)",
    )
    p.add_argument("--trial", type=nonnegative_int, default=0, help="evaluate.py's trial index (terrain 20000 + i)")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds")
    p.add_argument("--no-compare", dest="compare", action="store_false", help="skip evaluate.py's trial")
    p.add_argument("--json", type=output_path, help="write the result here")
    p.add_argument(
        "--bag",
        type=Path,
        metavar="DIR",
        help="write ROS 2 bags (MCAP, simulated time) of the runner's trial into DIR/runner_<trial> and, with "
        "--compare, of evaluate.py's into DIR/evaluate_<trial> (needs pip install quadctl[ros2])",
    )
    args = p.parse_args(argv)

    terrain_seed = SPLITS["test"].start + args.trial
    reset_seed = RESET_SEED_START + args.trial
    bags, runner_bag, evaluate_bag = None, f"runner_{args.trial:03d}", f"evaluate_{args.trial:03d}"
    if args.bag is not None:  # the ros2 extra, imported only when asked for
        from quadctl.ros2 import trial_bags

        bags = trial_bags(args.bag, [runner_bag, evaluate_bag] if args.compare else [runner_bag], needed_for="--bag")
    result = {"terrain_seed": terrain_seed, "reset_seed": reset_seed, "seconds": args.seconds}
    try:
        result["runner"] = run_with_runner(args.policy, terrain_seed, reset_seed, args.seconds, bags, runner_bag)
        print(f"runner:      distance {result['runner']['distance']:.6f} m, fell {result['runner']['fell']}")
        if args.compare:
            on_step = None if bags is None else (lambda env: bags.on_step(env, evaluate_bag))
            result["evaluate"] = run_with_evaluate(args.policy, terrain_seed, reset_seed, args.seconds, on_step)
    finally:
        if bags is not None:
            bags.close()  # what was recorded up to an error stays readable
    if args.compare:
        diff = result["runner"]["distance"] - result["evaluate"]["distance"]
        result["difference_m"] = diff
        result["relative_difference"] = diff / result["evaluate"]["distance"]
        print(f"evaluate.py: distance {result['evaluate']['distance']:.6f} m, fell {result['evaluate']['fell']}")
        print(f"difference:  {diff:+.6f} m ({100 * result['relative_difference']:+.3f} %)")
    if bags is not None:
        result["bags"] = [str(path) for path in bags.written]
        for path in bags.written:
            print(f"wrote bag {path}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
