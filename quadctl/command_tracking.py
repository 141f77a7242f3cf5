"""Velocity-command tracking trials: how closely a controller follows fixed commands.

One trial (:func:`track_command`) holds a command fixed for its length
(``reset(options={"command": ...})``) and measures, after a settle, the trunk's velocity in the
body frame against (vx, vy) and its yaw rate against the command at every policy step, two ways:
averaged over a trailing window (the primary figure: a trot's trunk sways and yaws within every
cycle, which is not a tracking error) and instantaneous. :func:`summarise_tracking` pools trials
into RMS errors over all their steps, with falls and a per-command breakdown;
:func:`zero_command_trials` holds the zero command (how far the trunk ends from where it was reset);
:func:`tracking_score` is the number checkpoint selection ranks by once falls and standing have
been compared (training/select_checkpoint.py). Simulated time throughout.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

import numpy as np

from quadctl.commands import CommandRanges

#: Tracking targets: windowed RMS errors of (vx, vy) [m/s] and of the yaw rate [rad/s] that a
#: command policy is asked to reach; :func:`tracking_score` measures errors in these units.
TARGET_VELOCITY_ERROR = 0.10
TARGET_YAW_RATE_ERROR = 0.20
#: Standing target: under the zero command the trunk ends less than this [m] (horizontally) from
#: where it was reset, after STAND_SECONDS [s] of simulated time.
TARGET_STAND_DISPLACEMENT = 0.05
STAND_SECONDS = 10.0


def command_grid(ranges: CommandRanges, counts: tuple[int, int, int]) -> list[tuple[float, float, float]]:
    """The grid's commands: ``counts`` evenly spaced values of (vx, vy, yaw rate) over ``ranges``."""
    axes = [np.linspace(lo, hi, n) for (lo, hi), n in zip((ranges.vx, ranges.vy, ranges.yaw_rate), counts, strict=True)]
    return [tuple(float(v) for v in c) for c in itertools.product(*axes)]


def trailing_mean(x: np.ndarray, window: int) -> np.ndarray:
    """Row i: the mean of rows max(i - window + 1, 0)..i of ``x`` (n, k)."""
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), x]), axis=0)
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)[:, None]


def track_command(
    env,
    policy: Callable[[np.ndarray], np.ndarray] | None,
    command: Sequence[float],
    seconds: float,
    settle: float,
    window: float,
    seed: int,
    terrain_seed: int | None,
) -> dict:
    """One trial of ``seconds`` [s] with ``command`` (vx [m/s], vy [m/s], yaw rate [rad/s]) fixed.

    ``policy`` None runs the environment's controller alone (zero action). Squared errors are kept
    from ``settle`` [s] on, windowed over ``window`` [s] (keys ``sq_vel``, ``sq_yaw``) and
    instantaneous (``sq_vel_instant``, ``sq_yaw_instant``), with ``fell``, ``left_terrain`` and the
    trunk's horizontal ``displacement`` [m] from the reset to the trial's end.
    """
    options = {"command": tuple(command), "randomize": True}
    if terrain_seed is not None:
        options["terrain_seed"] = terrain_seed
    obs, _ = env.reset(seed=seed, options=options)
    sim = env.sim
    xy_start = sim.read().body_pos[:2].copy()
    steps = round(seconds / env.dt_policy)
    settle_steps = round(settle / env.dt_policy)
    series, fell, left = [], False, False
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(zero if policy is None else policy(obs))
        if terminated or info.get("diverged"):
            fell = True
            break
        r = sim.read()
        hf = sim.heightfield
        if hf is not None and not hf.contains(float(r.body_pos[0]), float(r.body_pos[1])):
            left = True
        v_body = sim.body_rotation().T @ r.body_linvel
        series.append((v_body[0], v_body[1], r.body_angvel[2]))
        if truncated:
            break
    xy_end = sim.read().body_pos[:2]
    out = {
        "command": [float(c) for c in command],
        "fell": fell,
        "left_terrain": left,
        "displacement": float(np.linalg.norm(xy_end - xy_start)),
    }
    x = np.array(series).reshape(-1, 3)
    windowed = trailing_mean(x, max(round(window / env.dt_policy), 1)) if len(x) else x
    for suffix, v in (("", windowed), ("_instant", x)):
        v = v[settle_steps:]
        out[f"sq_vel{suffix}"] = ((v[:, 0] - command[0]) ** 2 + (v[:, 1] - command[1]) ** 2).tolist()
        out[f"sq_yaw{suffix}"] = ((v[:, 2] - command[2]) ** 2).tolist()
    return out


def zero_command_trials(
    env,
    policy: Callable[[np.ndarray], np.ndarray] | None,
    seconds: float,
    settle: float,
    window: float,
    reset_seeds: Sequence[int],
    terrain_seeds: Sequence[int | None],
) -> list[dict]:
    """Trials of :func:`track_command` under the zero command, trial i from reset seed
    ``reset_seeds[i]`` on terrain ``terrain_seeds[i]``: their ``displacement`` is how far the trunk
    ended from where it was reset, ``fell`` whether it fell."""
    return [
        track_command(env, policy, (0.0, 0.0, 0.0), seconds, settle, window, seed, terrain)
        for seed, terrain in zip(reset_seeds, terrain_seeds, strict=True)
    ]


def _rms(trials: list[dict], key: str) -> float:
    v = np.concatenate([t[key] for t in trials if t[key]] or [np.zeros(0)])
    return float(np.sqrt(v.mean())) if v.size else float("nan")


def summarise_tracking(trials: list[dict]) -> dict:
    """RMS errors over every measured step of ``trials`` (windowed and instantaneous), falls, trials
    that left their terrain, and each trial's own RMS errors."""
    return {
        "rms_velocity_error": _rms(trials, "sq_vel"),
        "rms_yaw_rate_error": _rms(trials, "sq_yaw"),
        "rms_velocity_error_instant": _rms(trials, "sq_vel_instant"),
        "rms_yaw_rate_error_instant": _rms(trials, "sq_yaw_instant"),
        "falls": int(sum(t["fell"] for t in trials)),
        "left_terrain": int(sum(t["left_terrain"] for t in trials)),
        "trials": len(trials),
        "max_displacement": max((t["displacement"] for t in trials), default=float("nan")),
        "per_command": [
            {
                "command": t["command"],
                "rms_velocity_error": float(np.sqrt(np.mean(t["sq_vel"]))) if t["sq_vel"] else float("nan"),
                "rms_yaw_rate_error": float(np.sqrt(np.mean(t["sq_yaw"]))) if t["sq_yaw"] else float("nan"),
                "fell": t["fell"],
                "displacement": t["displacement"],
            }
            for t in trials
        ],
    }


def tracking_score(summary: dict) -> float:
    """The windowed RMS errors in units of their targets, summed: (vx, vy) error / 0.10 m/s plus
    yaw-rate error / 0.20 rad/s (2.0 is both targets just met). Lower is better."""
    return summary["rms_velocity_error"] / TARGET_VELOCITY_ERROR + summary["rms_yaw_rate_error"] / TARGET_YAW_RATE_ERROR
