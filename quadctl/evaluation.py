"""Trials and their metrics: the one trial loop (:func:`run_trial`) that the examples, training,
checkpoint selection, evaluation and tests all use, and rows of trials (:func:`evaluate_row`).

Every controller is run through the walking environment of an
:class:`~quadctl.envs.config.EnvConfig`, so baseline and learned rows see identical spawning,
settling, rates and fall detection; the baseline is the environment with a zero action, which
equals the baseline controller exactly.

Metrics use simulated time. Distance is measured along the robot's initial heading, lateral
drift across it. A trial on generated terrain records whether it left the terrain (walked off its
heightfield onto the floor beyond; such a trial's distance is partly not on the terrain it is
reported for) and whether it completed the course (crossed the finish line, when there is one).
Cost of transport: mechanical energy, the time integral of sum |torque * joint speed| sampled at
the policy steps, over m g times the distance.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.envs.walk import QuadrupedWalkEnv, make_env
from quadctl.robot import Robot
from quadctl.sim import quat_to_rpy

#: Standard gravity [m/s^2], for the Froude number.
GRAVITY = 9.81
#: A trunk lower than this above the terrain under it counts as a fall [m].
FALL_HEIGHT = 0.05

Policy = Callable[[np.ndarray], np.ndarray]


@dataclass
class TrialResult:
    """One trial.

    Attributes:
        distance: displacement along the initial heading [m].
        speed: distance over simulated duration [m/s].
        lateral_drift: |displacement across the initial heading| [m].
        max_tilt_deg: largest |roll| or |pitch| [deg].
        fell: the trunk tipped over 60 deg, dropped to the ground, or the physics diverged.
        duration: simulated time walked [s].
        terrain_seed: terrain of the trial (None for a world file).
        t, x: (n,) simulated time [s] and distance along the heading [m], for plots.
        ik_failures: IK ticks that held the last targets.
        max_joint_speed: largest |joint velocity| seen at the policy steps [rad/s] (the servo
            model of ``robot.xml`` cannot drive a joint past its 12 rad/s no-load speed).
        left_terrain: the trunk left the generated terrain's extent (False on a world file).
        left_terrain_time: when it first did [s], else None.
        left_terrain_distance: the distance along the initial heading at that moment [m], else
            None: what the trial walked on its terrain.
        completed: crossed the course's finish line on the course (not after leaving the terrain)
            in a trial without a fall (None without a finish line).
        energy: mechanical energy of the servos over the trial [J]: ``sum_j |tau_j * qdot_j|``
            over every physics step times its duration (:attr:`quadctl.sim.Simulation.work_abs`).
        cost_of_transport: energy / (m g distance), NaN when the distance is not positive.
    """

    distance: float
    speed: float
    lateral_drift: float
    max_tilt_deg: float
    fell: bool
    duration: float
    terrain_seed: int | None
    ik_failures: int
    max_joint_speed: float = 0.0
    left_terrain: bool = False
    left_terrain_time: float | None = None
    left_terrain_distance: float | None = None
    completed: bool | None = None
    energy: float = 0.0
    cost_of_transport: float = float("nan")
    t: list[float] = field(default_factory=list, repr=False)
    x: list[float] = field(default_factory=list, repr=False)

    @property
    def on_terrain_distance(self) -> float:
        """The distance walked before the trunk first left the terrain (all of it if it never did) [m]."""
        return self.distance if self.left_terrain_distance is None else self.left_terrain_distance

    def summary(self) -> dict:
        d = asdict(self)
        d.pop("t")
        d.pop("x")
        return d


class TrialSpec(NamedTuple):
    """Which trial to run: a terrain (None on a world file) and the reset seed of the start."""

    terrain_seed: int | None
    reset_seed: int


def trial_specs(terrain_seeds: Sequence[int] | None, trials: int, reset_seed_start: int) -> list[TrialSpec]:
    """``trials`` trials with reset seeds ``reset_seed_start + i``, cycling through
    ``terrain_seeds`` (None: every trial on the environment's world file)."""
    return [
        TrialSpec(None if terrain_seeds is None else int(terrain_seeds[i % len(terrain_seeds)]), reset_seed_start + i)
        for i in range(trials)
    ]


def zero_policy(env: QuadrupedWalkEnv) -> Policy:
    """The policy whose action leaves the baseline untouched."""
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    return lambda obs: zero


def run_trial(
    env: QuadrupedWalkEnv,
    policy: Policy,
    seconds: float = 17.0,
    seed: int | None = None,
    terrain_seed: int | None = None,
    randomize: bool = True,
    on_step: Callable[[QuadrupedWalkEnv], None] | None = None,
) -> TrialResult:
    """Run one trial of ``seconds`` simulated seconds (or until a fall).

    Args:
        env: the environment (its episode limit must be at least ``seconds``).
        policy: maps an observation to an action.
        seconds: trial length in simulated time [s].
        seed: reset seed (start perturbation).
        terrain_seed: terrain to use, when the environment draws from a terrain pool.
        randomize: perturb start position and heading.
        on_step: called after every step (for video frames, say).
    """
    options: dict = {"randomize": randomize}
    if terrain_seed is not None:
        options["terrain_seed"] = int(terrain_seed)
    obs, info = env.reset(seed=seed, options=options)
    sim = env.sim
    start = sim.read()
    yaw0 = float(quat_to_rpy(start.body_quat)[2])
    heading = np.array([np.cos(yaw0), np.sin(yaw0)])
    normal = np.array([-heading[1], heading[0]])
    p0 = start.body_pos[:2].copy()
    t0 = sim.time
    ts, xs = [0.0], [0.0]
    max_tilt = 0.0
    max_dq = 0.0
    fell = False
    hf = sim.heightfield
    finish = None if hf is None else hf.spec.finish
    left_time: float | None = None
    left_distance: float | None = None
    crossed = False
    steps = round(seconds / env.dt_policy)
    fall_height = FALL_HEIGHT * env.robot.scale.height
    # The servos' work over every physics step of the trial (Simulation.work_abs); the
    # physics steps bit for bit as without the meter.
    metered, sim.meter_work = sim.meter_work, True
    work_start = sim.work_abs
    try:
        for _ in range(steps):
            obs, _, terminated, truncated, info = env.step(policy(obs))
            r = sim.read()
            x_now, y_now = float(r.body_pos[0]), float(r.body_pos[1])
            along = float((r.body_pos[:2] - p0) @ heading)
            if hf is not None and left_time is None:
                if not hf.contains(x_now, y_now):
                    left_time = sim.time - t0
                    left_distance = along
                elif finish is not None and x_now >= finish:
                    # The finish counts when the trunk crosses it on the course: a trial that left
                    # the terrain first (and walks on beside it) has not completed the course.
                    crossed = True
            rpy = quat_to_rpy(r.body_quat)
            max_tilt = max(max_tilt, float(np.degrees(np.abs(rpy[:2]).max())))
            max_dq = max(max_dq, float(np.abs(r.dq).max()))
            ts.append(sim.time - t0)
            xs.append(along)
            if on_step is not None:
                on_step(env)
            low = r.body_pos[2] - sim.terrain_height(r.body_pos[0], r.body_pos[1]) < fall_height
            if terminated or info.get("diverged") or low:
                fell = True
                break
            if truncated:
                break
    finally:
        sim.meter_work = metered
    energy = sim.work_abs - work_start
    d = sim.read().body_pos[:2] - p0
    duration = sim.time - t0
    distance = float(d @ heading)
    weight = env.robot.total_mass * GRAVITY
    return TrialResult(
        distance=distance,
        speed=distance / duration if duration > 0 else 0.0,
        lateral_drift=float(abs(d @ normal)),
        max_tilt_deg=max_tilt,
        fell=fell,
        duration=duration,
        terrain_seed=env.current_terrain_seed,
        ik_failures=int(info.get("ik_failures", 0)),
        max_joint_speed=max_dq,
        left_terrain=left_time is not None,
        left_terrain_time=left_time,
        left_terrain_distance=left_distance,
        completed=None if finish is None else (crossed and not fell),
        energy=energy,
        cost_of_transport=energy / (weight * distance) if distance > 0 else float("nan"),
        t=ts,
        x=xs,
    )


def run_trials(
    env: QuadrupedWalkEnv,
    policy: Policy,
    specs: Sequence[TrialSpec],
    seconds: float,
    on_step: Callable[[QuadrupedWalkEnv, int], None] | None = None,
) -> list[TrialResult]:
    """:func:`run_trial` for each spec (perturbed starts); ``on_step(env, trial_index)``."""
    results = []
    for i, spec in enumerate(specs):
        hook = None if on_step is None else (lambda e, _i=i: on_step(e, _i))
        results.append(
            run_trial(env, policy, seconds=seconds, seed=spec.reset_seed, terrain_seed=spec.terrain_seed, on_step=hook)
        )
    return results


def evaluate_row(
    config: EnvConfig,
    policy: Policy | None,
    specs: Sequence[TrialSpec],
    seconds: float,
    label: str,
    terrain_label: str,
    on_step: Callable[[QuadrupedWalkEnv, int], None] | None = None,
    render_mode: str | None = None,
    robot: Robot | None = None,
) -> tuple[RowSummary, list[TrialResult]]:
    """Trials of ``policy`` (None: the baseline, a zero action) in the environment of ``config``,
    summarised. ``config`` is used as given: make its terrain and episode length fit the trials
    first (:meth:`EnvConfig.for_trials`)."""
    env = make_env(config, render_mode=render_mode, robot=robot)
    try:
        trials = run_trials(env, zero_policy(env) if policy is None else policy, specs, seconds, on_step)
    finally:
        env.close()
    return RowSummary.from_trials(label, terrain_label, trials, config.hip_height), trials


def selection_key(row: RowSummary | dict) -> tuple[int, float]:
    """The rule that picks among candidates (checkpoints, fixed gaits): fewest falls, then the
    largest mean distance; sort ascending by this key and take the first."""
    r = asdict(row) if isinstance(row, RowSummary) else row
    return int(r["falls"]), -float(r["distance_mean"])


def bootstrap_ci(
    values: Sequence[float], level: float = 0.95, resamples: int = 10_000, seed: int = 0
) -> tuple[float, float]:
    """Percentile-bootstrap confidence interval of the mean of ``values`` (seeded, so a table
    regenerates to the same digits): the ``(1 - level) / 2`` and ``(1 + level) / 2`` quantiles of
    the means of ``resamples`` resamples with replacement."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
    alpha = (1.0 - level) / 2.0
    return float(np.quantile(means, alpha)), float(np.quantile(means, 1.0 - alpha))


@dataclass
class RowSummary:
    """Statistics of one controller-terrain row over its trials.

    ``distance_ci_low``/``distance_ci_high``: the 95 % confidence interval of the mean distance, a
    percentile bootstrap over the trials (:func:`bootstrap_ci`). ``completion_rate``: the share of
    trials that completed the course (NaN without a finish line). ``left_terrain``: trials that
    walked off their terrain, ``on_terrain_distance_mean`` the mean distance counted only up to
    where a trial first left it (:attr:`TrialResult.on_terrain_distance`). ``cost_of_transport``:
    the mean over trials that moved forward.
    """

    controller: str
    terrain: str
    trials: int
    distance_mean: float
    distance_std: float
    distance_min: float
    speed_mean: float
    falls: int
    lateral_drift_mean: float
    drift_ratio: float
    froude: float
    max_tilt_deg: float
    max_joint_speed: float
    distance_ci_low: float = float("nan")
    distance_ci_high: float = float("nan")
    completion_rate: float = float("nan")
    left_terrain: int = 0
    cost_of_transport: float = float("nan")
    on_terrain_distance_mean: float = float("nan")

    @classmethod
    def from_trials(cls, controller: str, terrain: str, trials: list[TrialResult], hip_height: float) -> RowSummary:
        dist = np.array([t.distance for t in trials])
        speed = np.array([t.speed for t in trials])
        drift = np.array([t.lateral_drift for t in trials])
        v = float(speed.mean())
        lo, hi = bootstrap_ci(dist)
        completed = [bool(t.completed) for t in trials if t.completed is not None]
        cot = [t.cost_of_transport for t in trials if np.isfinite(t.cost_of_transport)]
        return cls(
            controller=controller,
            terrain=terrain,
            trials=len(trials),
            distance_mean=float(dist.mean()),
            distance_std=float(dist.std()),
            distance_min=float(dist.min()),
            speed_mean=v,
            falls=int(sum(t.fell for t in trials)),
            lateral_drift_mean=float(drift.mean()),
            drift_ratio=float(drift.sum() / max(abs(dist).sum(), 1e-9)),
            froude=v * abs(v) / (GRAVITY * hip_height),
            max_tilt_deg=float(max(t.max_tilt_deg for t in trials)),
            max_joint_speed=float(max(t.max_joint_speed for t in trials)),
            distance_ci_low=lo,
            distance_ci_high=hi,
            completion_rate=float(np.mean(completed)) if completed else float("nan"),
            left_terrain=int(sum(t.left_terrain for t in trials)),
            cost_of_transport=float(np.mean(cot)) if cot else float("nan"),
            on_terrain_distance_mean=float(np.mean([t.on_terrain_distance for t in trials])),
        )


def plot_traces(traces: dict[str, list[TrialResult]], path: str | Path, title: str | None = None) -> None:
    """PNG of distance along the start heading against simulated time, one colour per key."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, (key, trials) in enumerate(traces.items()):
        for j, t in enumerate(trials):
            ax.plot(t.t, t.x, color=f"C{i}", alpha=0.4, lw=1, label=key if j == 0 else None)
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel("distance along start heading [m]")
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_video(frames: list[np.ndarray], path: str | Path, fps: int = 25) -> None:
    """MP4 (or GIF, by suffix) of rendered frames."""
    import imageio.v2 as imageio

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(path, frames, fps=fps)
