"""One student policy from several teachers, each the best on one terrain kind (DAgger).

No trained policy meets the terrain suite's middle level on every kind, but every kind is met by
one of them. Distillation asks whether one network can hold what each teacher does on its own
kind: the student sees the same observation (height scan included) and must tell the kinds apart
by what it sees; nothing tells it the kind.

The loop (Ross et al. 2011, "A reduction of imitation learning ... to no-regret online learning";
the teacher-student schemes of legged locomotion distil the same way):

1. ``n_envs`` environments of the training curriculum (:class:`BatchedWalkVecEnv`) are stepped for
   ``steps_per_iteration`` policy steps. Each observation is labelled with the deterministic action
   of the teacher of the kind and level its environment walks on: the kind's policy, or a fixed
   gait (:class:`GaitTeacher`) on the levels where it beats that policy on validation trials. In
   the first ``teacher_iterations`` the teachers drive; in every later one the student drives, so
   the data covers the states the student itself reaches.
2. The student (an MLP of the actor's layout, :class:`~quadctl.policy_format.actor.Actor`) is fitted
   to all labels collected so far (mean squared error on the action): ``gradient_steps`` Adam
   steps per iteration on batches drawn uniformly from them, continuing from its last weights.
   Its observation normalisation is the mean and variance of iteration 0's observations, fixed
   from then on.
3. Every iteration's student is written as a policy directory (pickle-free), so the usual tools
   (``training/validate_policies.py``, the suite) can rank and evaluate it.

Rewards are not used: the environment's reward weights do not change an observation or an action,
which is why teachers trained with other rewards (or curriculum weights) can teach in one
environment; everything else that shapes the observation or the action must be the same
(:func:`check_teacher_env`).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch

from quadctl.envs.batched import BatchedWalkVecEnv
from quadctl.envs.config import LAYOUT_DIMS, EnvConfig
from quadctl.envs.curriculum import mean_levels
from quadctl.envs.scaling import env_robot, robot_scaling
from quadctl.errors import ConfigError, reject_unknown_fields
from quadctl.gait import PARAM_NAMES, GaitParams, load_gait
from quadctl.policy_format import POLICY_DIR, Normalization, PolicyData, write_policy_dir
from quadctl.policy_format.actor import Actor, TorchPolicy
from quadctl.policy_format.network import NetworkLayout
from quadctl.policy_format.sb3 import source_versions
from quadctl.suite_report import FOOTHOLD_ROW
from quadctl.training.fanout import rank_key
from quadctl.validation import (
    read_yaml_file,
    require_float,
    require_int,
    require_int_tuple,
    require_mapping,
    require_str,
)

#: EnvConfig fields that may differ between a teacher's environment and the student's: they change
#: rewards and which terrain an episode draws, never an observation or an action.
TEACHER_FREE_FIELDS: tuple[str, ...] = ("reward", "reward_weights", "reward_weights_by_kind", "terrain")


@dataclass(frozen=True)
class DistillConfig:
    """DAgger settings.

    Attributes:
        iterations: DAgger iterations.
        teacher_iterations: the first iterations, driven by the teachers (1 .. iterations).
        steps_per_iteration: policy steps per environment per iteration.
        n_envs: environments stepped together.
        threads: physics threads (None: every CPU).
        net_arch: the student's hidden layer widths (tanh, as the PPO actors).
        gradient_steps: Adam steps per iteration (a fixed number, so an iteration's cost does not
            grow with the data).
        batch_size: samples per gradient step.
        learning_rate: Adam's step size.
        clip_obs: bound of the normalised observation (VecNormalize's default 10).
        seed: seed of the student's initial weights and batches; the environments' first episodes
            draw from seeds ``seed * n_envs .. seed * n_envs + n_envs - 1``.
    """

    iterations: int = 10
    teacher_iterations: int = 1
    steps_per_iteration: int = 250
    n_envs: int = 128
    threads: int | None = None
    net_arch: tuple[int, ...] = (256, 256)
    gradient_steps: int = 300
    batch_size: int = 4096
    learning_rate: float = 1e-3
    clip_obs: float = 10.0
    seed: int = 0

    def __post_init__(self) -> None:
        owner, set_ = "DistillConfig", object.__setattr__
        for name in ("iterations", "steps_per_iteration", "n_envs", "gradient_steps", "batch_size"):
            set_(self, name, require_int(owner, name, getattr(self, name), 1))
        set_(
            self,
            "teacher_iterations",
            require_int(owner, "teacher_iterations", self.teacher_iterations, 1, self.iterations),
        )
        if self.threads is not None:
            set_(self, "threads", require_int(owner, "threads", self.threads, 1, 256))
        set_(self, "net_arch", require_int_tuple(owner, "net_arch", self.net_arch, low=1))
        set_(self, "learning_rate", require_float(owner, "learning_rate", self.learning_rate, 0, 1, low_open=True))
        set_(self, "clip_obs", require_float(owner, "clip_obs", self.clip_obs, 0, low_open=True))
        set_(self, "seed", require_int(owner, "seed", self.seed, 0, 2**31 - 1))

    @classmethod
    def from_dict(cls, data: Any) -> DistillConfig:
        """Build from a (YAML) mapping; unknown keys raise :class:`ConfigError`."""
        if not isinstance(data, dict):
            raise ConfigError("DistillConfig", "(top level)", data, "a mapping of DistillConfig fields")
        reject_unknown_fields("DistillConfig", (f.name for f in fields(cls)), data)
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        """Plain types (the run's ``distill.json``)."""
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v) for f in fields(self)}


@dataclass(frozen=True)
class DistillFile:
    """A distillation experiment file: ``env`` (the student's EnvConfig), ``teachers`` (kind ->
    policy directory, or ``{from: <validate_policies.py JSON>}`` to pick them by
    :func:`teachers_from_validation`), optionally ``gait_teachers`` (``{from: <evaluate_suite.py
    JSON>, gaits: <directory of <kind>_L<level>.yaml>}``: the fixed gaits that take over a kind's
    level where they beat its teacher, by :func:`gait_teachers_from_suite`), ``distill``
    (:class:`DistillConfig` fields)."""

    env: EnvConfig
    teachers: dict[str, str]
    config: DistillConfig
    #: (kind, level) -> gait file of the fixed gait that teaches that level instead of the kind's policy.
    gait_teachers: dict[tuple[str, int], str] = field(default_factory=dict)

    @classmethod
    def read(cls, path: Path) -> DistillFile:
        """Read and check the file (relative ``from`` paths are taken from the working directory).

        Raises:
            ConfigFileError: not a YAML mapping. ConfigError: unknown keys, a bad field, a
                ``from`` record that does not cover every curriculum kind.
        """
        data = read_yaml_file(path, "a YAML mapping with env, teachers and distill")
        reject_unknown_fields("distill file", ("env", "teachers", "gait_teachers", "distill"), data)
        for key in ("env", "teachers"):
            if key not in data:
                raise ConfigError("distill file", key, None, "a mapping (required)")
        env = EnvConfig.from_dict(data["env"])
        if env.terrain.curriculum is None:
            raise ConfigError(
                "distill file", "env.terrain.curriculum", None, "a curriculum (its kinds pick the teachers)"
            )
        kinds = tuple(env.terrain.curriculum.kinds)
        spec = require_mapping("distill file", "teachers", data["teachers"])
        if set(spec) == {"from"}:
            record = read_json_file(Path(spec["from"]))
            teachers = teachers_from_validation(record, kinds)
        else:
            reject_unknown_fields("distill file: teachers", kinds, spec)
            teachers = {
                k: require_str("distill file", f"teachers.{k}", v, "a policy directory") for k, v in spec.items()
            }
        gait_teachers: dict[tuple[str, int], str] = {}
        if data.get("gait_teachers") is not None:
            gspec = require_mapping("distill file", "gait_teachers", data["gait_teachers"])
            reject_unknown_fields("distill file: gait_teachers", ("from", "gaits"), gspec)
            for key in ("from", "gaits"):
                if key not in gspec:
                    raise ConfigError("distill file", f"gait_teachers.{key}", None, "a path (required)")
            source = require_str("distill file", "gait_teachers.from", gspec["from"], "a path")
            record = read_json_file(Path(source), "gait_teachers.from")
            gaits = Path(require_str("distill file", "gait_teachers.gaits", gspec["gaits"], "a directory"))
            gait_teachers = gait_teachers_from_suite(record, teachers, gaits)
        return cls(env, teachers, DistillConfig.from_dict(data.get("distill", {})), gait_teachers)


def read_json_file(path: Path, field_name: str = "teachers.from") -> dict[str, Any]:
    """A JSON record with ``rows`` (:class:`ConfigError` naming ``field_name`` and the file if it is
    missing, not JSON, or not a mapping with a list of rows)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError("distill file", field_name, str(path), f"a readable JSON record ({exc})") from exc
    if not isinstance(data, dict) or not isinstance(data.get("rows"), list):
        raise ConfigError("distill file", field_name, str(path), "a JSON mapping with a list of rows")
    return data


def gait_teachers_from_suite(
    record: Mapping[str, Any], teachers: Mapping[str, str], gaits: Path, row: str = FOOTHOLD_ROW
) -> dict[tuple[str, int], str]:
    """The (kind, level) cells where the fixed gait of ``gaits/<kind>_L<level>.yaml`` (the suite's
    rows ``row``) is first by the checkpoint rule against the kind's teacher policy (the suite's
    rows of the label whose directory is that teacher): fewest falls, then the largest mean
    distance; a tie keeps the policy. ``record`` is an ``evaluate_suite.py`` JSON, run on
    validation terrain for this choice.

    Raises:
        ConfigError: a record not on validation terrain, a teacher without rows in it, a cell
            the gait wins whose gait file is missing.
    """
    if record.get("split") != "validation":
        raise ConfigError(
            "distill",
            "gait_teachers.from",
            record.get("split"),
            "an evaluate_suite.py record run with --split validation",
        )
    label_of: dict[Path, str] = {}
    for label, path in record.get("policies", {}).items():
        if label_of.setdefault(_home(path), label) != label:
            raise ConfigError("distill", "gait_teachers.from", path, "a record that lists each policy once")
    cells: dict[tuple[str, str, int], Mapping[str, Any]] = {}
    for r in record["rows"]:
        key = (r["controller"], r["kind"], int(r["level"]))
        if key in cells:
            raise ConfigError(
                "distill", "gait_teachers.from", key, "a record with one row per controller, kind and level"
            )
        cells[key] = r
    out: dict[tuple[str, int], str] = {}
    for kind, home in teachers.items():
        label = label_of.get(_home(home))
        levels = sorted(lv for c, k, lv in cells if c == label and k == kind)
        if label is None or not levels:
            raise ConfigError("distill", "gait_teachers.from", kind, f"a record with rows of {home} on {kind}")
        for level in levels:
            gait = cells.get((row, kind, level))
            if gait is None or rank_key(gait) >= rank_key(cells[(label, kind, level)]):
                continue
            path = gaits / f"{kind}_L{level}.yaml"
            if not path.is_file():
                raise ConfigError("distill", "gait_teachers.gaits", str(path), "the gait file of the winning row")
            out[(kind, level)] = str(path)
    return out


def _home(path: str | Path) -> Path:
    """A policy's directory, resolved (the suite records a policy by its ``policy/`` directory)."""
    p = Path(path).resolve()
    return p.parent if p.name == POLICY_DIR else p


class GaitTeacher:
    """A fixed gait as a teacher: each step, the action that takes the gait parameters in force to
    the gait's (clipped to +-1, as the environment clips it) and no foot residuals.

    The parameters in force are read back from the observation's normalised entries, so the
    label is a function of the observation alone, as a policy's is. The environment must adapt
    all four parameters by per-step deltas (``param_action="delta"``), with the gait's duty
    factor and pattern, and hold the gait inside its ranges.
    """

    def __init__(self, gait: GaitParams, env: EnvConfig, name: str = "gait") -> None:
        owner = "GaitTeacher"
        if env.adapted_params != PARAM_NAMES or env.param_action != "delta":
            raise ConfigError(
                owner, f"{name}: env", f"adapted {env.adapted_params}, param_action {env.param_action!r}",
                f"every gait parameter {PARAM_NAMES} adapted by per-step deltas ('delta')",
            )  # fmt: skip
        if env.randomization is not None and env.randomization.latency_steps != (0, 0):
            raise ConfigError(
                owner, f"{name}: env.randomization.latency_steps", env.randomization.latency_steps,
                "(0, 0): the label is a function of the observation, which does not show the actions in flight",
            )  # fmt: skip
        scaling = robot_scaling(env, env_robot(env, None, owner))
        ranges = scaling.ranges
        nominal = env.gait if env.gait is not None else ranges.defaults()
        if (gait.duty_factor, gait.pattern) != (nominal.duty_factor, nominal.pattern):
            raise ConfigError(
                owner, f"{name}: duty_factor, pattern", (gait.duty_factor, gait.pattern),
                f"the environment's ({nominal.duty_factor}, {nominal.pattern!r}): the action cannot change them",
            )  # fmt: skip
        self.lo = np.array([getattr(ranges, p).min for p in PARAM_NAMES])
        self.hi = np.array([getattr(ranges, p).max for p in PARAM_NAMES])
        self.target = gait.as_array()[: len(PARAM_NAMES)]
        bounds = zip(PARAM_NAMES, self.target, self.lo, self.hi, strict=True)
        outside = [(p, v, a, b) for p, v, a, b in bounds if not a <= v <= b]
        if outside:
            raise ConfigError(
                owner, f"{name}: {', '.join(p for p, *_ in outside)}",
                outside[0][1] if len(outside) == 1 else [v for _, v, *_ in outside],
                "inside the gait ranges: " + ", ".join(f"{p} in [{a:g}, {b:g}]" for p, _, a, b in outside),
            )  # fmt: skip
        self.scales = np.array([scaling.delta_scales[p] for p in PARAM_NAMES])
        self.column = LAYOUT_DIMS[env.observation] + (3 if env.commands is not None else 0)
        self.action_dim = env.action_dim
        self.name = name

    def params_in_force(self, obs: np.ndarray) -> np.ndarray:
        """(N, 4) gait parameters decoded from the observations' normalised entries."""
        norm = obs[:, self.column : self.column + len(PARAM_NAMES)]
        return self.lo + 0.5 * (norm + 1.0) * (self.hi - self.lo)

    def batch(self, obs: np.ndarray) -> np.ndarray:
        """(N, action_dim) float32 actions for raw observations ``obs``."""
        obs = np.asarray(obs, dtype=float)
        out = np.zeros((obs.shape[0], self.action_dim), dtype=np.float32)
        out[:, : len(PARAM_NAMES)] = np.clip((self.target - self.params_in_force(obs)) / self.scales, -1.0, 1.0)
        return out


def load_gait_teacher(path: str | Path, env: EnvConfig) -> GaitTeacher:
    """:class:`GaitTeacher` of the gait file ``path`` (see :func:`quadctl.gait.load_gait`)."""
    return GaitTeacher(load_gait(path), env, str(path))


def check_teacher_env(kind: str, teacher: EnvConfig, student: EnvConfig) -> None:
    """Refuse a teacher whose environment observes or acts differently from the student's.

    Raises:
        ConfigError: naming the kind and every differing field (only
            :data:`TEACHER_FREE_FIELDS` may differ).
    """
    a, b = teacher.to_dict(), student.to_dict()
    differ = sorted(k for k in set(a) | set(b) if k not in TEACHER_FREE_FIELDS and a.get(k) != b.get(k))
    if differ:
        raise ConfigError(
            "distill",
            f"teacher of {kind!r}",
            ", ".join(f"{k}={a.get(k)!r}" for k in differ),
            f"the student's environment in every field but {', '.join(TEACHER_FREE_FIELDS)} "
            f"(student: {', '.join(f'{k}={b.get(k)!r}' for k in differ)})",
        )


def teachers_from_validation(record: Mapping[str, Any], kinds: tuple[str, ...]) -> dict[str, str]:
    """Per kind, the policy of a ``validate_policies.py`` record that is first by its rule on that
    kind's trials alone: fewest falls, then the largest mean distance (ties: the record's order).

    Raises:
        ConfigError: a kind that no row of the record has trials of.
    """
    out: dict[str, str] = {}
    for kind in kinds:
        best: tuple | None = None
        for row in record["rows"]:
            for label, r in row.get("per_terrain", {}).items():
                if label.split()[1] != kind:
                    continue
                key = rank_key(r)
                if best is None or key < best[0]:
                    best = (key, row["policy"])
        if best is None:
            raise ConfigError("distill", "teachers", kind, "a validation record with trials of every curriculum kind")
        out[kind] = best[1]
    return out


def _student_data(
    actor: Actor, layout: NetworkLayout, norm: Normalization, env: EnvConfig, source: dict[str, Any]
) -> PolicyData:
    weights = {}
    for name, value in actor.state_dict().items():
        key = f"mlp_extractor.{name}" if name.startswith("policy_net.") else name
        weights[key] = value.detach().numpy().astype(np.float32).copy()
    return PolicyData(layout, norm, env, weights, source)


#: A teacher: anything with ``action_dim`` and ``batch(obs) -> actions`` (a policy or a fixed gait).
Teacher = TorchPolicy | GaitTeacher


@dataclass
class Labels:
    """One iteration's data: raw observations, the teachers' actions, each sample's kind index."""

    obs: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    kinds: list[np.ndarray] = field(default_factory=list)

    def add(self, obs: np.ndarray, actions: np.ndarray, kinds: np.ndarray) -> None:
        self.obs.append(obs.copy())
        self.actions.append(actions.astype(np.float32))
        self.kinds.append(kinds.copy())

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.concatenate(self.obs), np.concatenate(self.actions), np.concatenate(self.kinds)


def label(teachers: Sequence[Teacher], teacher_ids: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """(N, action_dim) the action of each row's teacher (``teachers[teacher_ids[i]]``) on ``obs[i]``."""
    out = np.empty((obs.shape[0], teachers[0].action_dim), dtype=np.float32)
    for t, teacher in enumerate(teachers):
        rows = np.flatnonzero(teacher_ids == t)
        if rows.size:
            out[rows] = teacher.batch(obs[rows])
    return out


def teacher_table(
    teachers: Mapping[str, Teacher],
    gait_teachers: Mapping[tuple[str, int], Teacher],
    kinds: tuple[str, ...],
    max_level: int,
) -> tuple[list[Teacher], np.ndarray]:
    """The distinct teachers and a (kinds, max_level + 1) table of indices into them: the kind's
    teacher at every level, a gait teacher where ``gait_teachers`` has one.

    Raises:
        ConfigError: a gait teacher for a kind outside the curriculum or a level above its top.
    """
    unique: list[Teacher] = []
    table = np.empty((len(kinds), max_level + 1), dtype=np.int64)

    def index(t: Teacher) -> int:
        for i, u in enumerate(unique):
            if u is t:
                return i
        unique.append(t)
        return len(unique) - 1

    for k, kind in enumerate(kinds):
        table[k, :] = index(teachers[kind])
    for (kind, level), t in gait_teachers.items():
        if kind not in kinds or not 0 <= level <= max_level:
            raise ConfigError(
                "distill", "gait_teachers", f"{kind} L{level}", f"a kind of {list(kinds)} at a level 0-{max_level}"
            )
        table[kinds.index(kind), level] = index(t)
    return unique, table


def member_teachers(env: BatchedWalkVecEnv, kinds: tuple[str, ...], table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N,) each environment's kind index (into ``kinds``) and teacher index (into the teachers of
    :func:`teacher_table`), from the kind and level of the episode it walks now."""
    specs = [t.spec for t in env.terrains]
    kind_ids = np.array([kinds.index(s.kind) for s in specs])
    return kind_ids, table[kind_ids, np.array([s.level for s in specs])]


def fit(
    actor: Actor,
    optimizer: torch.optim.Optimizer,
    x: torch.Tensor,
    y: torch.Tensor,
    steps: int,
    batch_size: int,
    generator: torch.Generator,
) -> float:
    """``steps`` mean-squared-error Adam steps on batches of (normalised observation, action)
    drawn uniformly with replacement; returns the mean loss of the last tenth of them."""
    actor.train()
    losses = []
    for _ in range(steps):
        idx = torch.randint(x.shape[0], (batch_size,), generator=generator)
        loss = torch.mean((actor(x[idx]) - y[idx]) ** 2)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(float(loss.detach()))
    actor.eval()
    return float(np.mean(losses[-max(1, steps // 10) :]))


def distill(
    env_config: EnvConfig,
    teachers: Mapping[str, TorchPolicy],
    config: DistillConfig,
    out_dir: Path,
    source: Mapping[str, Any] | None = None,
    log: Callable[[dict[str, Any]], None] | None = None,
    gait_teachers: Mapping[tuple[str, int], GaitTeacher] | None = None,
) -> list[dict[str, Any]]:
    """Run DAgger; write ``out_dir/iterations/iter_<k>/policy/`` for every iteration.

    Args:
        env_config: the student's environment: a terrain curriculum whose kinds all have a teacher.
        teachers: kind -> teacher (their environments checked by :func:`check_teacher_env`).
        gait_teachers: (kind, level) -> a fixed gait that teaches that level instead (none by default).
        config: the settings.
        out_dir: where the iterations go.
        source: provenance stored in every student's ``source.json`` (teachers, command).
        log: called with every iteration's row.

    Returns:
        One row per iteration: samples, who drove, the student's error against the teachers on
        the new data before fitting it (per kind), the fit's loss, episodes ended and falls in the
        rollout, the curriculum's mean level per kind, simulated and wall-clock seconds.

    Raises:
        ConfigError: no curriculum, a curriculum kind without a teacher, a teacher whose
            environment differs.
    """
    curriculum = env_config.terrain.curriculum
    if curriculum is None:
        raise ConfigError("distill", "env.terrain.curriculum", None, "a curriculum (its kinds pick the teachers)")
    kinds = tuple(curriculum.kinds)
    missing = [k for k in kinds if k not in teachers]
    if missing:
        raise ConfigError("distill", "teachers", sorted(teachers), f"a teacher for every curriculum kind {list(kinds)}")
    for kind in kinds:
        check_teacher_env(kind, teachers[kind].data.env, env_config)
    unique, table = teacher_table(teachers, gait_teachers or {}, kinds, curriculum.max_level)
    torch.manual_seed(config.seed)
    generator = torch.Generator().manual_seed(config.seed)
    action_dim = env_config.action_dim
    layout = NetworkLayout(
        env_config.observation_dim, action_dim, config.net_arch, "tanh", (-1.0,) * action_dim, (1.0,) * action_dim
    )
    actor = Actor(layout)
    actor.eval()
    optimizer = torch.optim.Adam(actor.parameters(), lr=config.learning_rate)
    env = BatchedWalkVecEnv(env_config, config.n_envs, config.threads)
    # Member i's first episode from seed * n_envs + i: seeds do not share members' episodes (SB3's
    # seed + i would give seed 1 the episodes of seed 0's members 1 .. N-1).
    env.seed(config.seed * config.n_envs)
    obs = env.reset()
    # All labels so far, the observations normalised once (the normalisation is fixed after iteration 0).
    x_parts: list[np.ndarray] = []
    y_parts: list[np.ndarray] = []
    norm: Normalization | None = None
    student: TorchPolicy | None = None
    rows: list[dict[str, Any]] = []
    sim_seconds = 0.0
    try:
        for it in range(config.iterations):
            t0 = time.perf_counter()
            new = Labels()
            ended = falls = 0
            driver = "teachers" if it < config.teacher_iterations or student is None else "student"
            for _ in range(config.steps_per_iteration):
                kind_ids, teacher_ids = member_teachers(env, kinds, table)
                teacher_actions = label(unique, teacher_ids, obs)
                new.add(obs, teacher_actions, kind_ids)
                actions = teacher_actions if driver == "teachers" else student.batch(obs)
                obs, _, dones, infos = env.step(actions)
                for i in np.flatnonzero(dones).tolist():
                    ended += 1
                    falls += int(not infos[i]["TimeLimit.truncated"] and not infos[i].get("diverged", False))
            sim_seconds += config.steps_per_iteration * config.n_envs * env.dt_policy
            x_new, y_new, k_new = new.arrays()
            if norm is None:
                norm = Normalization(x_new.mean(axis=0), x_new.var(axis=0), config.clip_obs, 1e-8)
            error = {}
            if student is not None:
                diff = np.mean((student.batch(x_new) - y_new) ** 2, axis=1)
                error = {kind: float(diff[k_new == k].mean()) for k, kind in enumerate(kinds) if (k_new == k).any()}
            x_parts.append(norm_obs(norm, x_new))
            y_parts.append(y_new)
            x, y = torch.as_tensor(np.concatenate(x_parts)), torch.as_tensor(np.concatenate(y_parts))
            loss = fit(actor, optimizer, x, y, config.gradient_steps, config.batch_size, generator)
            data = _student_data(
                actor, layout, norm, env_config, {**(source or {}), "iteration": it, "versions": source_versions()}
            )
            write_policy_dir(out_dir / "iterations" / iteration_name(it) / "policy", data)
            student = TorchPolicy(data)
            row = {
                "iteration": it,
                "driver": driver,
                "samples": int(x.shape[0]),
                "student_error_before_fit": error,
                "fit_loss": loss,
                "episodes_ended": ended,
                "falls": falls,
                "mean_level": mean_levels([t.curriculum for t in env.terrains], kinds),
                "sim_seconds": sim_seconds,
                "wall_seconds": time.perf_counter() - t0,
            }
            rows.append(row)
            if log is not None:
                log(row)
    finally:
        env.close()
    return rows


def norm_obs(norm: Normalization, obs: np.ndarray) -> np.ndarray:
    """(n, d) float32 normalised observations, as :class:`TorchPolicy` feeds its actor."""
    return np.clip((obs - norm.mean) / norm.std(), -norm.clip, norm.clip).astype(np.float32)


def iteration_name(it: int) -> str:
    """``iter_<k>`` (zero-padded to 3 digits, so names sort as numbers)."""
    return f"iter_{int(it):03d}"
