"""Cost of transport against speed for each gait pattern: the baseline controller on flat ground.

    python examples/gait_patterns.py                                  # every pattern, 0.1-1.0 m/s
    python examples/gait_patterns.py --patterns trot walk --variants --speeds 0.1 0.2 0.3 --trials 1

For every pattern of ``quadctl.gait.GAIT_PATTERNS`` at the default gait parameters (its own duty
factor, cycle time 0.4 s), for every ``--variants`` gait (a pattern at another cycle time; by
default a walk at 0.8 s, since at 0.4 s the walk's 0.1 s swings are faster than the servos can
move the legs), and for every commanded forward speed: trials in MuJoCo on the flat world, in the
environment of ``EnvConfig(gait=...)`` with a zero action, which is the baseline controller, run
by ``quadctl.evaluation.run_trial`` after the controller is given the command ``(v, 0, 0)`` (a
command stays in force across the environment's reset). The environment does not pass the
measured body velocity to the controller yet, so the Raibert feedback term is inactive here: the
landing points follow the commanded velocity.

Measured over the simulated time after ``--warmup`` seconds (the command ramps up from rest):

- speed: distance along the start heading over that time [m/s];
- mechanical power: the time average of ``sum_joints max(tau * qdot, 0)`` [W], the positive
  work of the actuators (a servo that brakes does not give energy back), with ``tau`` the MuJoCo
  actuator force and ``qdot`` the joint velocity (the joints' back-EMF damping is not in
  ``tau``). It is summed over every physics step by the simulation's work meter
  (:attr:`quadctl.sim.Simulation.meter_work`, which the trial loop switches on): the forces a step
  applied times the velocity it integrated the positions with, the work of the discrete
  integration; sampling once per control tick instead misses the servo's torque peaks after each
  new target (it reads about 2.4 times less). ``sum |tau * qdot|`` is written too
  (``power_abs_w``);
- cost of transport: power / (m g v), with m the robot's total mass.

Writes ``<out>/gait_patterns.json`` (every trial, per-point means, and the cheapest gait per
commanded speed band, the form of ``quadctl.gait.SPEED_BANDS``) and ``<out>/gait_patterns.png``
(cost of transport against measured speed, one curve per gait; measured against commanded speed).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from quadctl.cli import ArgumentParser, command, nonnegative_float, positive_float, positive_int
from quadctl.envs import EnvConfig, make_env
from quadctl.evaluation import GRAVITY, run_trial, zero_policy
from quadctl.fileio import write_text_atomic
from quadctl.gait import GAIT_PATTERNS, GaitParams

#: A point counts for the speed bands only without a fall and with its measured speed within this
#: fraction of its command.
TRACKING_TOLERANCE = 0.25


class WorkLog:
    """The servos' work counters (:attr:`quadctl.sim.Simulation.work_positive` and ``work_abs``,
    summed over every physics step of a trial) after each policy step, for the mean power over a
    window of the trial."""

    def __init__(self, env) -> None:
        self.env = env
        self.work: list[tuple[float, float]] = []

    def start(self) -> None:
        """Before a trial: the counters where it begins (its reset steps no physics)."""
        sim = self.env.sim
        self.work = [(sim.work_positive, sim.work_abs)]

    def __call__(self, env) -> None:  # run_trial's on_step
        self.work.append((env.sim.work_positive, env.sim.work_abs))

    def mean(self, t: np.ndarray, i: int) -> tuple[float, float]:
        """Mean positive and absolute power [W] from the trial's time ``t[i]`` to its end (``t``:
        the trial's times, one per policy step, :attr:`TrialResult.t`)."""
        (p0, a0), (p1, a1) = self.work[i], self.work[-1]
        return (p1 - p0) / (t[-1] - t[i]), (a1 - a0) / (t[-1] - t[i])


def _tracks(point: dict) -> bool:
    """The measured speed is within ``TRACKING_TOLERANCE`` of the command (relative)."""
    v = point["commanded"]
    return bool(abs(point["speed"] - v) <= TRACKING_TOLERANCE * abs(v))


def speed_bands(points: list[dict], v_max: float) -> list[tuple[float, str, float]]:
    """The cheapest gait (pattern, cycle time) per commanded speed (among points without a fall whose measured speed
    is within ``TRACKING_TOLERANCE`` of their command), merged into bands ``(upper commanded speed, pattern)``;
    band edges lie halfway between measured speeds, the last band ends at ``v_max``."""
    winners: list[tuple[float, str]] = []
    for v in sorted({p["commanded"] for p in points}):
        ok = [p for p in points if p["commanded"] == v and p["falls"] == 0 and _tracks(p)]
        if ok:
            best = min(ok, key=lambda p: p["cot"])
            winners.append((v, (best["pattern"], best["cycle_time"])))
    bands: list[tuple[float, tuple[str, float]]] = []
    for i, (v, gait) in enumerate(winners):
        upper = v_max if i == len(winners) - 1 else 0.5 * (v + winners[i + 1][0])
        if bands and bands[-1][1] == gait:
            bands[-1] = (upper, gait)
        else:
            bands.append((upper, gait))
    return [(round(u, 3), name, cycle) for u, (name, cycle) in bands]


def plot(points: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, name in enumerate(dict.fromkeys(p["gait"] for p in points)):
        rows = [p for p in points if p["gait"] == name and p["falls"] == 0]
        if rows:
            ax.plot([p["speed"] for p in rows], [p["cot"] for p in rows], "o-", color=f"C{i}", label=name)
            ax2.plot([p["commanded"] for p in rows], [p["speed"] for p in rows], "o-", color=f"C{i}", label=name)
        fell = [p for p in points if p["gait"] == name and p["falls"] > 0]
        if fell:
            ax2.plot([p["commanded"] for p in fell], [0.0] * len(fell), "x", color=f"C{i}")
    ax.set_xlabel("measured speed [m/s] (simulated time)")
    ax.set_ylabel("cost of transport  P / (m g v)")
    ax.set_title("baseline controller, flat ground")
    top = max([p["cot"] for p in points if p["falls"] == 0 and np.isfinite(p["cot"])] + [1.0])
    ax.set_ylim(0.0, min(top * 1.05, 10.0))
    ax.grid(alpha=0.3)
    ax.legend()
    lim = max(p["commanded"] for p in points) * 1.1
    ax2.plot([0, lim], [0, lim], color="0.6", lw=1, ls="--")
    ax2.set_xlabel("commanded speed [m/s]")
    ax2.set_ylabel("measured speed [m/s]")
    ax2.set_title("tracking (x: a trial fell)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def gait_variants(patterns: list[str], extra: list[str]) -> dict[str, GaitParams]:
    """Label -> gait: each pattern at the default parameters, then each ``PATTERN=SECONDS`` of
    ``extra`` at that cycle time. :class:`ValueError` for a malformed item."""
    gaits = {}
    for name in patterns:
        gait = GaitParams(pattern=name)
        gaits[f"{name} T={gait.cycle_time:g}s"] = gait
    for item in extra:
        name, _, value = item.partition("=")
        if name not in GAIT_PATTERNS:
            raise ValueError(f"unknown pattern {name!r} in {item!r}; valid: {', '.join(GAIT_PATTERNS)}")
        try:
            seconds = float(value)
        except ValueError:
            raise ValueError(f"cycle time {value!r} in {item!r} is not a number of seconds") from None
        gait = GaitParams(pattern=name, cycle_time=seconds)
        gaits[f"{name} T={gait.cycle_time:g}s"] = gait
    return gaits


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "--patterns",
        nargs="+",
        default=list(GAIT_PATTERNS),
        choices=list(GAIT_PATTERNS),
        help="gait patterns at the default parameters (default: all)",
    )
    p.add_argument(
        "--variants",
        nargs="*",
        default=["walk=0.8"],
        metavar="PATTERN=SECONDS",
        help="further gaits: a pattern at another cycle time [s] (default: walk=0.8, a slower walk)",
    )
    p.add_argument(
        "--speeds",
        nargs="+",
        type=positive_float,
        default=[round(0.1 * i, 1) for i in range(1, 11)],
        help="commanded forward speeds [m/s] (within the controller's command range)",
    )
    p.add_argument("--trials", type=positive_int, default=3, help="trials per point (reset seeds 0, 1, ...)")
    p.add_argument("--seconds", type=positive_float, default=10.0, help="simulated seconds per trial")
    p.add_argument(
        "--warmup", type=nonnegative_float, default=2.0, help="simulated seconds left out of the measurement"
    )
    p.add_argument("--out", type=Path, default=Path("runs/gait_patterns"), help="directory of the JSON and the plot")
    args = p.parse_args(argv)
    if not 0.0 <= args.warmup < args.seconds:
        p.error("--warmup must lie in [0, --seconds)")
    try:
        gaits = gait_variants(args.patterns, args.variants)
    except ValueError as exc:  # a ConfigError (a cycle time out of range) is a ValueError too
        p.error(f"--variants: {exc}")

    started = time.perf_counter()
    trials: list[dict] = []
    points: list[dict] = []
    v_max = 0.0
    for label, gait in gaits.items():
        env = make_env(EnvConfig(gait=gait).for_trials(args.seconds, world="flat"))
        mass = env.robot.total_mass
        v_max = max(v_max, env.controller.command_ranges.vx[1])
        log = WorkLog(env)
        try:
            for v in args.speeds:
                env.controller.set_command(v, 0.0, 0.0)
                rows = []
                for seed in range(args.trials):
                    log.start()
                    r = run_trial(env, zero_policy(env), seconds=args.seconds, seed=seed, on_step=log)
                    t, x = np.array(r.t), np.array(r.x)
                    i = int(np.searchsorted(t, args.warmup - 1e-9))
                    measured = not r.fell and i < len(t) - 1
                    speed = float((x[-1] - x[i]) / (t[-1] - t[i])) if measured else float("nan")
                    power, power_abs = log.mean(t, i) if measured else (float("nan"),) * 2
                    moving = measured and speed > 0
                    row = {
                        "gait": label,
                        "pattern": gait.pattern,
                        "cycle_time": gait.cycle_time,
                        "commanded": v,
                        "seed": seed,
                        "speed": speed,
                        "power_w": power,
                        "power_abs_w": power_abs,
                        "cot": power / (mass * GRAVITY * speed) if moving else float("nan"),
                        "cot_abs": power_abs / (mass * GRAVITY * speed) if moving else float("nan"),
                        "fell": r.fell,
                        "max_tilt_deg": r.max_tilt_deg,
                        "lateral_drift": r.lateral_drift,
                        "ik_failures": r.ik_failures,
                        "max_joint_speed": r.max_joint_speed,
                    }
                    rows.append(row)
                    trials.append(row)
                ok = [r for r in rows if not r["fell"]]

                def mean(key: str, ok: list[dict] = ok) -> float:
                    return float(np.mean([r[key] for r in ok])) if ok else float("nan")

                point = {
                    "gait": label,
                    "pattern": gait.pattern,
                    "cycle_time": gait.cycle_time,
                    "commanded": v,
                    "falls": len(rows) - len(ok),
                    "speed": mean("speed"),
                    "power_w": mean("power_w"),
                    "cot": mean("cot"),
                    "cot_abs": mean("cot_abs"),
                    "max_tilt_deg": float(max(r["max_tilt_deg"] for r in rows)),
                    "max_joint_speed": float(max(r["max_joint_speed"] for r in rows)),
                }
                points.append(point)
                print(
                    f"{label:14s} v_cmd {v:4.2f} m/s  speed {point['speed']:6.3f} m/s  "
                    f"power {point['power_w']:6.2f} W  "
                    f"CoT {point['cot']:6.3f}  falls {point['falls']}/{len(rows)}  "
                    f"max tilt {point['max_tilt_deg']:5.1f} deg",
                    flush=True,
                )
        finally:
            env.close()
    bands = speed_bands(points, v_max)
    print("cheapest gait per commanded speed band (upper edge [m/s], pattern, cycle time [s]):", bands)
    args.out.mkdir(parents=True, exist_ok=True)
    result = {
        "config": {
            "gaits": {label: gait.to_dict() for label, gait in gaits.items()},
            "speeds": args.speeds,
            "trials": args.trials,
            "seconds": args.seconds,
            "warmup": args.warmup,
            "world": "flat",
            "power": "mean over simulated time of sum_joints max(tau * qdot, 0) [W]; power_abs_w: sum |tau * qdot|",
            "cot": "power / (m g v), m = robot total mass, v = measured speed after the warmup",
            "feedback": "none (the environment does not pass the body velocity): landing points open loop",
            "tracking_tolerance": TRACKING_TOLERANCE,
        },
        "points": points,
        "speed_bands": bands,
        "trials": trials,
        "wall_s": time.perf_counter() - started,
    }
    write_text_atomic(args.out / "gait_patterns.json", json.dumps(result, indent=1) + "\n")
    plot(points, args.out / "gait_patterns.png")
    print(f"wrote {args.out / 'gait_patterns.json'} and {args.out / 'gait_patterns.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
