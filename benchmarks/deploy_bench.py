"""Speed of the robot runner (quadctl.deploy): one 50 Hz step, policy and controller included.

    python benchmarks/deploy_bench.py [--policy policies/adaptive_gait/policy] [--repeats 7] [--steps 400]

Measurements are first recorded from a simulated walk driven by the runner itself (rough
validation terrain, reading the simulator as a robot's sensors), so the timed steps see a real
gait; then each of ``--repeats`` runs replays them through a freshly reset runner, timing every
``DeployRunner.step``. A figure is the median over runs of each run's median step. In the same
process, as references (the machine is shared and noisy): the policy alone (onnxruntime, one
observation) and the controller alone (``AdaptiveController.apply_action`` and ``step``: gait +
QP IK, replaying the same scaled actions and IMU angles). The rest of a step is building the state
and observation from the measurements (kinematics) and scaling the action.

Figures:
    deploy_us_per_step             one runner step: measurement -> observation -> ONNX policy ->
                                   controller -> 12 joint targets (target <= 200 us)
    deploy_policy_us_per_step      of which the ONNX policy
    deploy_controller_us_per_step  the controller alone on the same ticks (reference)
    deploy_vs_controller_ratio     deploy_us_per_step / deploy_controller_us_per_step
    deploy_torch_imported          whether torch was imported by then (must be false)

Writes ``--json`` (default ``benchmarks/results/deploy.json``).
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, output_path, positive_int
from quadctl.deploy import DeployRunner, RobotMeasurement
from quadctl.envs.walk import make_env
from quadctl.fileio import write_json_atomic
from quadctl.sim import SensorReading, Simulation, quat_to_rpy

REPO = Path(__file__).resolve().parent.parent
TARGET_US = 200.0


def measure(sim: Simulation, r: SensorReading) -> RobotMeasurement:
    """A robot's reading of the simulator (estimates taken from it), as examples/deploy_runner.py."""
    ground = sim.terrain_height(float(r.body_pos[0]), float(r.body_pos[1]))
    return RobotMeasurement(
        r.q.copy(), r.dq.copy(), r.body_quat.copy(), r.body_angvel.copy(), r.foot_contact > 0.5,
        r.body_pos.copy(), r.body_linvel.copy(), float(r.body_pos[2] - ground),
    )  # fmt: skip


def record(runner: DeployRunner, steps: int) -> list[RobotMeasurement]:
    """Measurements of a walk driven by ``runner`` (validation terrain 10000, reset seed 0)."""
    env = make_env(runner.env.for_trials(steps * runner.env.control_dt + 1.0, seeds=(10_000,)), robot=runner.robot)
    env.reset(seed=0, options={"randomize": True, "terrain_seed": 10_000})
    runner.reset()
    sim = env.sim
    out = []
    for _ in range(steps):
        m = measure(sim, sim.read())
        out.append(m)
        sim.set_joint_targets(runner.step(m).q_target)
        sim.step()
    env.close()
    return out


def median_us(fn, items) -> float:
    """Median wall time of ``fn(item)`` over ``items`` [us]."""
    times = []
    clock = time.perf_counter
    for item in items:
        t0 = clock()
        fn(item)
        times.append(clock() - t0)
    return 1e6 * statistics.median(times)


def deploy_figures(policy: Path, repeats: int, steps: int) -> dict:
    """The runner's figures for ``policy`` (medians of ``repeats`` runs of ``steps`` recorded
    steps): ``deploy_us_per_step``, ``deploy_policy_us_per_step``, ``deploy_controller_us_per_step``,
    ``deploy_vs_controller_ratio`` and the per-run ``runs``."""
    runner = DeployRunner.from_directory(policy)
    measurements = record(runner, steps)
    # What the runner fed its policy and its controller at each tick, for the references.
    observations, controls = [], []
    runner.reset()
    for m in measurements:
        out = runner.step(m)
        observations.append(out.observation)
        controls.append((runner.scale_action(out.action), quat_to_rpy(np.asarray(m.imu_orientation))))
    controller = runner.controller

    def control_tick(item) -> None:
        (deltas, residuals), rpy = item
        controller.apply_action(deltas, residuals)
        controller.step(runner.dt_control, rpy)

    runs = []
    for _ in range(repeats):
        runner.reset()
        step_us = median_us(runner.step, measurements)
        policy_us = median_us(runner.policy, observations)
        runner.reset()
        controller_us = median_us(control_tick, controls)
        runs.append({"step_us": step_us, "policy_us": policy_us, "controller_us": controller_us})
    step = statistics.median(r["step_us"] for r in runs)
    control = statistics.median(r["controller_us"] for r in runs)
    return {
        "deploy_us_per_step": step,
        "deploy_policy_us_per_step": statistics.median(r["policy_us"] for r in runs),
        "deploy_controller_us_per_step": control,
        "deploy_vs_controller_ratio": step / control,
        "runs": runs,
    }


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--policy",
        type=Path,
        default=REPO / "policies" / "adaptive_gait" / "policy",
        help="the pickle-free policy directory with its policy.onnx (training/export.py)",
    )
    p.add_argument("--repeats", type=positive_int, default=7, help="timed runs (medians of medians)")
    p.add_argument("--steps", type=positive_int, default=400, help="recorded 50 Hz steps per run")
    p.add_argument(
        "--json",
        type=output_path,
        default=REPO / "benchmarks" / "results" / "deploy.json",
        help="where to write the figures",
    )
    args = p.parse_args(argv)

    figures = deploy_figures(args.policy, args.repeats, args.steps)
    runs = figures.pop("runs")
    result = {
        **figures,
        "deploy_torch_imported": "torch" in sys.modules,
        "target_us": TARGET_US,
        "policy": str(args.policy.resolve().relative_to(REPO))
        if args.policy.resolve().is_relative_to(REPO)
        else str(args.policy),
        "steps": args.steps,
        "repeats": args.repeats,
        # The machine is shared: its load when measured says how far the figures are from an idle run.
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_average_1min": os.getloadavg()[0],
        },
        "runs": runs,
    }
    write_json_atomic(args.json, result)
    print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=2))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
