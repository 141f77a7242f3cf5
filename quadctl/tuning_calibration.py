"""The CasADi gait, calibrated in MuJoCo on a small budget: :func:`calibrated_gait`.

The gait NLP (:mod:`quadctl.tuning`) models kinematics, joint limits and quasi-static stance
torques; MuJoCo shows what it leaves out, and the model is given that, the simulator only
arbitrating:

- the servo's real limits: stance torques under its torque-speed line (``servo_envelope``), and in
  swing, where the foot carries no load, joint speeds *above* the no-load speed: the servo
  saturates and the foot lags its curve, which a fast trot tolerates (at the no-load speed the
  NLP's fastest trot on bumps walks 0.84 m/s; the MuJoCo search's best constant gait 1.14 m/s).
  How far is calibrated: ``velocity_factor``, the multiple of the no-load speed the plan may ask;
- the terrain: the swing clearance is the course's obstacle height (bump, block or step height, or
  the rise of a slope over the longest stride) plus a margin of 3 cm (a 1 cm margin scuffs: on
  level-1 bumps its gait walked 0.23 m/s); where that is infeasible, the largest feasible
  clearance (a bisection on the NLP alone, no simulation);
- calibration from simulation: each candidate (the NLP's fastest gait under the candidate's
  settings) walks a few short trials on training terrain, starting 0.2 m before the obstacles, and
  is *safe* if none of them falls and none tilts the trunk beyond ``CalibrationConfig.max_tilt_deg``
  (45 degrees, three quarters of the 60 degrees that end an episode: a trial that nearly fell is
  not counted as safe). First every ``CalibrationConfig.velocity_factors`` plan walks (lowest
  first; a factor whose plan is no faster than the last is skipped): whether a plan falls is not
  monotone in the factor (on level-3 bumps the factor-1 plan fell where the factor-2 plan, with a
  shorter cycle, did not). Then, if the fastest plan was not safe, a bisection on the nominal
  speed cap ``max_speed`` at its factor, with geometric midpoints, from the largest of
  ``min_speed`` and the safe candidates' measured speeds up to that plan's nominal speed: the cap
  goes up after a safe candidate and down after one that is not, until the upper end is within
  10 % of the lower or the budget is spent. The fastest safe candidate (measured speed) wins;
  where none is safe, the one with the fewest falls, then the smallest tilt.

The simulated seconds of the calibration are counted against a budget (2 % of what the MuJoCo
search of :mod:`quadctl.gait_search` spent on the same kind and level).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

from quadctl.envs.config import EnvConfig
from quadctl.errors import ConfigError, InfeasibleGaitError
from quadctl.evaluation import evaluate_row, trial_specs
from quadctl.gait import GaitParams, GaitRanges
from quadctl.robot import Robot
from quadctl.splits import split_seeds
from quadctl.terrain import TerrainSpec
from quadctl.tuning import TuningConfig, tune_gait
from quadctl.validation import require_float, require_int

#: Where the calibration courses' obstacles begin (x [m]); the robot starts at 0 (+-0.2 m).
CALIBRATION_START = 0.2


@dataclass(frozen=True)
class CalibrationConfig:
    """Settings of :func:`calibrated_gait` (trials in simulated seconds; a budget in simulated
    seconds bounds the number of candidates)."""

    budget_s: float = 60.0
    trials: int = 2
    seconds: float = 5.0
    min_speed: float = 0.02
    max_tilt_deg: float = 45.0
    clearance_margin: float = 0.03
    seed_offset: int = 100
    velocity_factors: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5)

    def __post_init__(self) -> None:
        for name in ("budget_s", "seconds"):
            object.__setattr__(self, name, require_float("CalibrationConfig", name, getattr(self, name), 0.0))
        # the cap bisection's geometric midpoints need a positive lower end
        object.__setattr__(
            self, "min_speed", require_float("CalibrationConfig", "min_speed", self.min_speed, 0.0, low_open=True)
        )
        object.__setattr__(
            self, "max_tilt_deg", require_float("CalibrationConfig", "max_tilt_deg", self.max_tilt_deg, 0.0, 90.0)
        )
        object.__setattr__(self, "trials", require_int("CalibrationConfig", "trials", self.trials, 1))
        object.__setattr__(self, "seed_offset", require_int("CalibrationConfig", "seed_offset", self.seed_offset, 0))
        factors = self.velocity_factors
        if isinstance(factors, (str, bytes)) or not isinstance(factors, (tuple, list)) or not factors:
            raise ConfigError(
                "CalibrationConfig", "velocity_factors", factors, "a non-empty increasing sequence in (0, 4]"
            )
        values = tuple(
            require_float("CalibrationConfig", f"velocity_factors[{i}]", v, 0.0, 4.0, low_open=True)
            for i, v in enumerate(factors)
        )
        if any(b <= a for a, b in itertools.pairwise(values)):
            raise ConfigError("CalibrationConfig", "velocity_factors", factors, "increasing values")
        object.__setattr__(self, "velocity_factors", values)


@dataclass
class CalibratedGait:
    """Outcome of :func:`calibrated_gait`.

    Attributes:
        params: the chosen gait.
        speed: its measured speed in the calibration trials [m/s]; falls: their falls;
            max_tilt_deg: their largest trunk tilt [deg]; safe: whether it was safe (else no
            candidate was).
        sim_seconds: simulated seconds the calibration walked [s].
        history: every candidate: velocity factor, clearance, cap, nominal speed, parameters,
            measured speed, falls, largest tilt and whether it was safe.
    """

    params: GaitParams
    speed: float
    falls: int
    max_tilt_deg: float
    safe: bool
    sim_seconds: float
    history: list[dict]


def obstacle_height(spec: TerrainSpec, ranges: GaitRanges) -> float:
    """What a swing foot must clear on this course [m]: bump, block or step height, or what a slope
    rises over the longest stride."""
    if spec.kind == "bumps":
        return spec.bump_height
    if spec.kind == "slopes":
        return spec.difficulty * ranges.step_length.max
    return spec.difficulty * spec.hip_height


def feasible_clearance(robot: Robot, model: TuningConfig, ranges: GaitRanges, wanted: float) -> float:
    """``wanted`` if the NLP is feasible there, else the largest feasible clearance below it (a
    bisection to 1 mm on the NLP alone); :class:`InfeasibleGaitError` if none is."""
    try:
        tune_gait(robot, replace(model, clearance=wanted), ranges)
        return wanted
    except InfeasibleGaitError:
        pass
    lo, hi = ranges.step_height.min, wanted
    tune_gait(robot, replace(model, clearance=lo), ranges)  # raises when nothing is feasible
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        try:
            tune_gait(robot, replace(model, clearance=mid), ranges)
            lo = mid
        except InfeasibleGaitError:
            hi = mid
    return lo


def calibrated_gait(
    robot: Robot, base: EnvConfig, config: CalibrationConfig | None = None, ranges: GaitRanges | None = None
) -> CalibratedGait:
    """The CasADi gait of ``base``'s course (kind and level), calibrated in MuJoCo (see the module
    docstring)."""
    cfg = config if config is not None else CalibrationConfig()
    ranges = ranges if ranges is not None else GaitRanges()
    spec = base.terrain.spec(0)
    wanted = min(obstacle_height(spec, ranges) + cfg.clearance_margin, ranges.step_height.max)
    model = TuningConfig(
        objective="speed", clearance=wanted, velocity_factor=cfg.velocity_factors[0], servo_envelope=True
    )
    seeds = list(split_seeds("train", cfg.trials, cfg.seed_offset))
    # The trials start 0.2 m before the obstacles (the spawn pad shortened to end there): a short
    # trial of a slow gait must walk on the terrain, not on the pad.
    env = base.for_trials(cfg.seconds, seeds=tuple(seeds))
    if base.terrain.generated:
        env = env.replace(terrain_pad=min(base.terrain.pad, CALIBRATION_START - base.terrain.x_min))
    specs = trial_specs(seeds, cfg.trials, 0)
    per_candidate = cfg.trials * cfg.seconds
    if per_candidate > cfg.budget_s:
        raise ConfigError(
            "CalibrationConfig", "budget_s", cfg.budget_s, f">= one candidate's trials, {per_candidate} simulated s"
        )
    history: list[dict] = []
    spent = [0.0]

    def affordable() -> bool:
        return spent[0] + per_candidate <= cfg.budget_s + 1e-9

    def walk(settings: TuningConfig, params: GaitParams | None = None) -> dict:
        # params: the NLP's solution for settings where the caller has it already
        params = params if params is not None else tune_gait(robot, settings, ranges).params
        row, trials = evaluate_row(env.replace(gait=params), None, specs, cfg.seconds, "casadi", spec.kind)
        spent[0] += sum(t.duration for t in trials)
        entry = {
            "velocity_factor": settings.velocity_factor,
            "clearance": settings.clearance,
            "cap": settings.max_speed,
            "nominal_speed": params.nominal_speed(),
            "params": params.to_dict(),
            "speed": row.speed_mean,
            "falls": row.falls,
            "max_tilt_deg": row.max_tilt_deg,
            "safe": row.falls == 0 and row.max_tilt_deg <= cfg.max_tilt_deg,
        }
        history.append(entry)
        return entry

    # 1. every swing joint-speed allowance's plan, lowest factor first
    plans: list[dict] = []
    for factor in cfg.velocity_factors:
        if not affordable():
            break
        settings = replace(model, velocity_factor=factor)
        try:
            settings = replace(settings, clearance=feasible_clearance(robot, settings, ranges, wanted))
        except InfeasibleGaitError:
            continue
        plan = tune_gait(robot, settings, ranges).params
        if plans and plan.nominal_speed() <= plans[-1]["nominal_speed"] + 1e-6:
            continue  # the plan is no faster: the joint speed no longer binds
        plans.append(walk(settings, plan))
    if not history:
        raise InfeasibleGaitError(f"no feasible CasADi gait for {spec.kind} level {spec.level} at any velocity factor")
    # 2. the fastest plan not safe: bisection on the speed cap at its factor, between the fastest
    # safe candidate's speed (or min_speed) and the lowest cap found unsafe
    top = plans[-1]
    if not top["safe"]:
        line = replace(model, velocity_factor=top["velocity_factor"], clearance=top["clearance"])
        lo = max([cfg.min_speed, *(e["speed"] for e in history if e["safe"])])
        hi = top["nominal_speed"]
        while affordable() and hi > 1.1 * lo:
            cap = math.sqrt(lo * hi)
            try:
                entry = walk(replace(line, max_speed=cap))
            except InfeasibleGaitError:
                break
            if entry["safe"]:
                lo = cap
            else:
                hi = cap
    safe = [e for e in history if e["safe"]]
    chosen = (
        max(safe, key=lambda e: e["speed"])
        if safe
        else min(history, key=lambda e: (e["falls"], e["max_tilt_deg"], -e["speed"]))
    )
    return CalibratedGait(
        GaitParams.from_dict(chosen["params"]),
        chosen["speed"],
        chosen["falls"],
        chosen["max_tilt_deg"],
        chosen["safe"],
        spent[0],
        history,
    )
