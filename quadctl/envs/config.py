"""The environment contract: :class:`EnvConfig`, one value that defines a walking environment.

Training, checkpoint selection, evaluation, the examples and exported policies build their
environments only from an :class:`EnvConfig`, and every run and shipped policy stores the one it
used (``config.yaml``, key ``env``), so a policy is always rebuilt in the environment it was
trained for. It is a frozen dataclass, validated on construction, that rejects unknown fields
and round-trips through plain dictionaries (YAML, JSON)::

    cfg = EnvConfig(action="residual", terrain=TerrainConfig(world=None, seeds=(1, 2, 3)))
    assert EnvConfig.from_dict(cfg.to_dict()) == cfg

``gymnasium.make`` and the environment classes also take its fields as keyword arguments, the
terrain's prefixed with ``terrain_`` (see :meth:`EnvConfig.from_kwargs`)::

    gymnasium.make("quadctl/AdaptiveGait-v0", terrain_world=None, terrain_seeds=[1, 2], reward="robust")
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from quadctl import paths
from quadctl.controller import DEFAULT_RESIDUAL_SCALE, PARAM_ACTIONS
from quadctl.envs.command_sampling import CommandSampling
from quadctl.envs.curriculum import Curriculum
from quadctl.envs.height_scan import HeightScan
from quadctl.envs.randomization import Randomization
from quadctl.envs.rewards import RewardWeights, reward_weights
from quadctl.errors import ConfigError, reject_unknown_fields
from quadctl.footholds import Footholds
from quadctl.gait import PARAM_NAMES, GaitParams, resolve_gait
from quadctl.robots.builtin import BUILTIN_SPECS
from quadctl.terrain import DEFAULT_LEVEL, KINDS, LEVEL_RANGE, MIDDLE_LEVEL, TerrainSpec
from quadctl.validation import (
    is_integer,
    require_bool,
    require_choice,
    require_float,
    require_int,
    require_int_tuple,
)

#: Action modes: the gait parameters whose deltas lead the action (then 12 foot residuals).
ACTION_MODES: dict[str, tuple[str, ...]] = {"adaptive": PARAM_NAMES, "residual": ()}
#: Observation layouts (see :mod:`quadctl.envs.walk`).
OBSERVATIONS: tuple[str, ...] = ("reference", "local", "proprio")
#: Length of each layout before the command and the adapted parameters.
LAYOUT_DIMS: dict[str, int] = {"reference": 65, "local": 63, "proprio": 37}
#: Largest controller period [s]: the controller runs at the policy rate up to 50 Hz.
MAX_CONTROL_DT = 0.02

_DEFAULT_SPEC = TerrainSpec()


@dataclass(frozen=True)
class TerrainConfig:
    """Where the robot walks: a world file, or generated terrain drawn from a pool of seeds.

    Attributes:
        world: ``"flat"`` or ``"train"`` (quadctl's world files, :data:`quadctl.paths.WORLD_FILES`),
            a path to a world XML that includes ``robot.xml``, or None for generated terrain.
        kind: the generated terrain's kind (:data:`quadctl.terrain.KINDS`).
        level: its difficulty level, 0-5 (see :mod:`quadctl.terrain.spec`).
        seeds: terrain seeds, one drawn per reset (generated terrain only; at least one).
        x_min, x_max: extent of generated terrain along the walking direction [m].
        half_width: half extent of generated terrain across it [m].
        resolution: grid spacing of generated terrain [m].
        pad: length of the flat spawn pad from ``x_min`` [m].
        finish: the course's finish line (x [m]), or None.
        curriculum: a :class:`~quadctl.envs.curriculum.Curriculum` choosing kind and level per
            episode (training), or None for ``kind`` at ``level`` always.
    """

    world: str | None = "train"
    kind: str = "bumps"
    level: int = DEFAULT_LEVEL
    seeds: tuple[int, ...] = ()
    x_min: float = _DEFAULT_SPEC.x_min
    x_max: float = _DEFAULT_SPEC.x_max
    half_width: float = _DEFAULT_SPEC.half_width
    resolution: float = _DEFAULT_SPEC.resolution
    pad: float = 0.0
    finish: float | None = None
    curriculum: Curriculum | None = None

    def __post_init__(self) -> None:
        owner = "TerrainConfig"
        if self.world is not None and not isinstance(self.world, str):
            raise ConfigError(owner, "world", self.world, f"None, {sorted(paths.WORLD_FILES)} or a path string")
        require_choice("terrain kind", self.kind, KINDS)
        if is_integer(self.level) and int(self.level) in LEVEL_RANGE:
            object.__setattr__(self, "level", int(self.level))
        else:
            raise ConfigError(owner, "level", self.level, f"one of {list(LEVEL_RANGE)}")
        seeds = self.seeds
        if is_integer(seeds):
            seeds = [seeds]
        elif isinstance(seeds, (range, np.ndarray)):
            seeds = list(seeds)
        object.__setattr__(self, "seeds", require_int_tuple(owner, "seeds", seeds, low=0))
        if self.world is None and not self.seeds:
            raise ConfigError(owner, "seeds", self.seeds, "at least one seed for generated terrain (world None)")
        if self.world is not None and self.seeds:
            raise ConfigError(owner, "seeds", self.seeds, f"empty when a world file is used (world = {self.world!r})")
        for name in ("x_min", "x_max", "half_width", "resolution", "pad"):
            object.__setattr__(self, name, require_float(owner, name, getattr(self, name), unit="m"))
        if self.finish is not None:
            object.__setattr__(self, "finish", require_float(owner, "finish", self.finish, unit="m"))
        if self.curriculum is not None:
            if not isinstance(self.curriculum, Curriculum):
                raise ConfigError(owner, "curriculum", self.curriculum, "None or a Curriculum")
            if self.world is not None:
                raise ConfigError(owner, "curriculum", self.curriculum, "None on a world file (it swaps terrains)")
            if self.finish is None:
                raise ConfigError(owner, "finish", None, "a finish line (x [m]): the curriculum measures against it")
        # TerrainSpec validates the extent (length against the edge fade, positive width, the finish).
        self.spec(self.seeds[0] if self.seeds else 0)

    @property
    def generated(self) -> bool:
        """True for generated terrain, False for a world file."""
        return self.world is None

    def spec(
        self, seed: int, kind: str | None = None, level: int | None = None, hip_height: float = GaitParams.body_height
    ) -> TerrainSpec:
        """The generated terrain of one seed (of another kind or level than the configured one),
        its difficulty relative to ``hip_height`` [m] (the robot's nominal hip height)."""
        return TerrainSpec(
            seed=seed,
            hip_height=hip_height,
            level=self.level if level is None else level,
            kind=self.kind if kind is None else kind,
            x_min=self.x_min,
            x_max=self.x_max,
            half_width=self.half_width,
            resolution=self.resolution,
            pad=self.pad,
            finish=self.finish,
        )

    @property
    def elevation(self) -> float:
        """The heightfield's elevation scale [m] for quadctl's robot (:meth:`elevation_for`)."""
        return self.elevation_for(GaitParams.body_height)

    def elevation_for(self, hip_height: float) -> float:
        """The heightfield's elevation scale [m] for a robot of ``hip_height``: the largest
        ``max_height`` of every terrain this configuration can give (every kind and level of the
        curriculum)."""
        if self.curriculum is None:
            return self.spec(0, hip_height=hip_height).max_height
        return max(
            self.spec(0, kind, level, hip_height).max_height
            for kind in self.curriculum.kinds
            for level in range(self.curriculum.max_level + 1)
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"world": self.world, "kind": self.kind, "level": self.level}
        s = self.seeds
        contiguous = len(s) > 2 and s == tuple(range(s[0], s[0] + len(s)))
        d["seeds"] = {"start": s[0], "count": len(s)} if contiguous else list(s)
        d.update(
            x_min=self.x_min,
            x_max=self.x_max,
            half_width=self.half_width,
            resolution=self.resolution,
            pad=self.pad,
            finish=self.finish,
        )
        d["curriculum"] = None if self.curriculum is None else self.curriculum.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TerrainConfig:
        """Build from a mapping; ``seeds`` may be a list or ``{start: S, count: N}``."""
        if not isinstance(data, dict):
            raise ConfigError("EnvConfig", "terrain", data, "a mapping of TerrainConfig fields")
        reject_unknown_fields("TerrainConfig", (f.name for f in fields(cls)), data)
        values = dict(data)
        seeds = values.get("seeds")
        if isinstance(seeds, dict):
            reject_unknown_fields("TerrainConfig.seeds", ("start", "count"), seeds)
            start = require_int("TerrainConfig", "seeds.start", seeds.get("start"), low=0)
            count = require_int("TerrainConfig", "seeds.count", seeds.get("count"), low=1)
            values["seeds"] = tuple(range(start, start + count))
        elif seeds is not None:
            values["seeds"] = require_int_tuple("TerrainConfig", "seeds", seeds, low=0)
        cur = values.get("curriculum")
        if cur is not None:
            if not isinstance(cur, dict):
                raise ConfigError("TerrainConfig", "curriculum", cur, "a mapping of Curriculum fields")
            reject_unknown_fields("Curriculum", (f.name for f in fields(Curriculum)), cur)
            values["curriculum"] = Curriculum(**cur)
        return cls(**values)


def _kind_overrides(value: Any) -> tuple[tuple[str, tuple[tuple[str, float], ...]], ...]:
    """``reward_weights_by_kind`` as sorted (kind, sorted (name, weight) pairs) pairs, from a mapping
    of terrain kinds to mappings of reward weight names to numbers (or those pairs)."""
    owner, name = "EnvConfig", "reward_weights_by_kind"
    allowed = f"a mapping of terrain kinds ({', '.join(KINDS)}) to mappings of reward weight names to numbers"
    pairs = tuple(value.items()) if isinstance(value, dict) else value
    if not isinstance(pairs, tuple) or not all(isinstance(p, tuple) and len(p) == 2 for p in pairs):
        raise ConfigError(owner, name, value, allowed)
    out = []
    for kind, terms in pairs:
        if kind not in KINDS:
            raise ConfigError(owner, f"{name}[{kind!r}]", terms, allowed)
        items = tuple(terms.items()) if isinstance(terms, dict) else terms
        if not isinstance(items, tuple) or not items or not all(isinstance(t, tuple) and len(t) == 2 for t in items):
            raise ConfigError(
                owner, f"{name}[{kind!r}]", terms, "a non-empty mapping of reward weight names to numbers"
            )
        out.append((str(kind), tuple(sorted((str(k), v) for k, v in items))))
    if len({kind for kind, _ in out}) != len(out):
        raise ConfigError(owner, name, value, "each terrain kind once")
    return tuple(sorted(out))


def robot_hip_height(name: str) -> float:
    """The nominal hip height of built-in robot ``name`` [m] (quadctl's without loading it)."""
    if name == "quadctl":
        return GaitParams.body_height
    return _loaded_robot(name).nominal_hip_height


@lru_cache(maxsize=8)
def _loaded_robot(name: str):
    from quadctl.robot import load_robot

    return load_robot(name)


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines a walking environment (:class:`quadctl.envs.QuadrupedWalkEnv`).

    ===================== ============================ ================================================
    field                 default                      meaning
    ===================== ============================ ================================================
    ``robot``             ``"quadctl"``                a built-in robot (``quadctl.robots.BUILTIN_SPECS``:
                                                       ``"quadctl"``, ``"go1"``, ``"solo12"``); terrain
                                                       levels, gait ranges and defaults, action scales,
                                                       start offsets and speed terms of the reward
                                                       scale with it (:func:`robot_scaling`)
    ``action``            ``"adaptive"``               ``"adaptive"`` (4 gait-parameter deltas + 12
                                                       foot residuals) or ``"residual"`` (12 residuals)
    ``param_action``      ``"delta"``                  how the adaptive action's 4 parameter entries
                                                       act (``PARAM_ACTIONS``): ``"delta"``, per-step
                                                       increments that accumulate (scaled by
                                                       ``PARAM_DELTA_SCALES``), or ``"offset"``, the
                                                       parameters' offset from ``gait`` each step
                                                       (+-1 is half the parameter's range)
    ``observation``       ``"reference"``              layout: ``"reference"``, ``"local"`` or ``"proprio"``
    ``terrain``           world file ``"train"``       :class:`TerrainConfig`
    ``gait``              None (robot defaults)        nominal :class:`~quadctl.gait.GaitParams`
    ``residual_scale``    0.01                         foot residual per unit action [m] (for quadctl's
                                                       robot; times the leg-reach ratio for another)
    ``residual_scale_z``  None (``residual_scale``)    the vertical residual's scale [m], when it
                                                       differs (for quadctl's robot; times the
                                                       hip-height ratio for another): room to lift
                                                       a foot onto a step
    ``reward``            ``"reference"``              named reward set (``REWARD_SETS``)
    ``reward_weights``    ()                           per-term overrides, (name, weight) pairs
    ``reward_weights_     ()                           per terrain kind, overrides on top of those
    by_kind``                                          for the episodes on generated terrain of that
                                                       kind, (kind, ((name, weight), ...)) pairs: a
                                                       fall on stairs may cost more than on slopes
    ``policy_dt``         0.02                         policy period [s]
    ``control_dt``        min(policy_dt, 0.02)         controller (gait + IK) period [s]
    ``physics_dt``        None (the world's, 0.002)    physics time step [s]
    ``episode_seconds``   30.0                         episode length in simulated seconds
    ``episode_steps``     None                         episode length in policy steps (overrides seconds)
    ``settle_steps``      250                          physics steps standing still after reset
    ``randomize``         False                        perturb start x, y (+-0.2 m) and yaw (+-0.2 rad)
    ``commands``          None                         velocity commands (:class:`CommandSampling`):
                                                       the gait follows them, the observation holds
                                                       them (``proprio`` layout), the reward tracks them
    ``randomization``     None                         domain randomisation and perturbations
                                                       (:class:`Randomization`)
    ``height_scan``       None                         terrain heights around the trunk at the end
                                                       of the observation (:class:`HeightScan`;
                                                       generated terrain or the flat world)
    ``footholds``         None                         foot targets raised and lowered to the terrain
                                                       map under and ahead of each foot
                                                       (:class:`quadctl.footholds.Footholds`;
                                                       generated terrain or the flat world)
    ===================== ============================ ================================================

    ``control_dt`` left as None is resolved on construction, so a stored configuration always
    holds the number used.
    """

    robot: str = "quadctl"
    action: str = "adaptive"
    param_action: str = "delta"
    observation: str = "reference"
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    gait: GaitParams | None = None
    residual_scale: float = DEFAULT_RESIDUAL_SCALE
    residual_scale_z: float | None = None
    reward: str = "reference"
    reward_weights: tuple[tuple[str, float], ...] = ()
    reward_weights_by_kind: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()
    policy_dt: float = 0.02
    control_dt: float | None = None
    physics_dt: float | None = None
    episode_seconds: float = 30.0
    episode_steps: int | None = None
    settle_steps: int = 250
    randomize: bool = False
    commands: CommandSampling | None = None
    randomization: Randomization | None = None
    height_scan: HeightScan | None = None
    footholds: Footholds | None = None

    def __post_init__(self) -> None:
        owner = "EnvConfig"
        set_ = object.__setattr__
        require_choice("robot", self.robot, BUILTIN_SPECS)
        require_choice("action mode", self.action, ACTION_MODES)
        require_choice("param_action", self.param_action, PARAM_ACTIONS)
        if self.param_action != "delta" and not ACTION_MODES[self.action]:
            raise ConfigError(owner, "param_action", self.param_action, f"'delta' with action {self.action!r}")
        require_choice("observation", self.observation, OBSERVATIONS)
        if not isinstance(self.terrain, TerrainConfig):
            raise ConfigError(owner, "terrain", self.terrain, "a TerrainConfig")
        if self.gait is not None and not isinstance(self.gait, GaitParams):
            raise ConfigError(owner, "gait", self.gait, "None or GaitParams (from_dict also reads mappings and files)")
        set_(self, "residual_scale", require_float(owner, "residual_scale", self.residual_scale, 0.0, unit="m"))
        if self.residual_scale_z is not None:
            z = require_float(owner, "residual_scale_z", self.residual_scale_z, 0.0, unit="m")
            set_(self, "residual_scale_z", z)
        overrides = self.reward_weights
        if isinstance(overrides, dict):
            overrides = tuple(overrides.items())
        if not isinstance(overrides, tuple):
            raise ConfigError(owner, "reward_weights", overrides, "a mapping of reward weight names to numbers")
        set_(self, "reward_weights", tuple(sorted((str(k), v) for k, v in overrides)))
        self.weights  # noqa: B018 - validates the set name and every override
        set_(self, "reward_weights_by_kind", _kind_overrides(self.reward_weights_by_kind))
        for kind, _ in self.reward_weights_by_kind:
            self.weights_for_kind(kind)  # validates every override of every kind
        set_(self, "policy_dt", require_float(owner, "policy_dt", self.policy_dt, 0.0, 1.0, low_open=True, unit="s"))
        control_dt = min(self.policy_dt, MAX_CONTROL_DT) if self.control_dt is None else self.control_dt
        set_(self, "control_dt", require_float(owner, "control_dt", control_dt, 0.0, 1.0, low_open=True, unit="s"))
        ticks = self.policy_dt / self.control_dt
        if not (abs(ticks - round(ticks)) < 1e-9 and round(ticks) >= 1):
            raise ConfigError(owner, "policy_dt", self.policy_dt, f"a multiple of control_dt = {self.control_dt} s")
        if self.physics_dt is not None:
            set_(self, "physics_dt", require_float(owner, "physics_dt", self.physics_dt, 0.0, 0.01, low_open=True))
        set_(
            self,
            "episode_seconds",
            require_float(owner, "episode_seconds", self.episode_seconds, 0.0, 86_400.0, low_open=True, unit="s"),
        )
        if self.episode_steps is not None:
            set_(self, "episode_steps", require_int(owner, "episode_steps", self.episode_steps, 1))
        set_(self, "settle_steps", require_int(owner, "settle_steps", self.settle_steps, 0, 100_000))
        set_(self, "randomize", require_bool(owner, "randomize", self.randomize))
        if self.commands is not None:
            if not isinstance(self.commands, CommandSampling):
                raise ConfigError(owner, "commands", self.commands, "None or a CommandSampling")
            if self.observation != "proprio":
                raise ConfigError(owner, "observation", self.observation, "'proprio' with commands (it holds them)")
        if self.randomization is not None:
            if not isinstance(self.randomization, Randomization):
                raise ConfigError(owner, "randomization", self.randomization, "None or a Randomization")
            if self.randomization.obs_noise > 0 and self.observation != "proprio":
                raise ConfigError(
                    owner, "randomization.obs_noise", self.randomization.obs_noise, "0 unless observation is 'proprio'"
                )
        # The height scan and the footholds read a terrain map: generated terrain or flat ground.
        for name, kind in (("height_scan", HeightScan), ("footholds", Footholds)):
            value = getattr(self, name)
            if value is None:
                continue
            if not isinstance(value, kind):
                raise ConfigError(owner, name, value, f"None or a {kind.__name__}")
            if not self.terrain.generated and self.terrain.world != "flat":
                raise ConfigError(
                    owner,
                    name,
                    value.to_dict(),
                    "None on a world file other than 'flat' (the map is the generated terrain or flat ground)",
                )

    # ------------------------------------------------------------------ derived values
    @property
    def adapted_params(self) -> tuple[str, ...]:
        """The gait parameters the action adapts (in ``PARAM_NAMES`` order)."""
        return ACTION_MODES[self.action]

    @property
    def action_dim(self) -> int:
        """Length of the action: the adapted parameters' deltas, then 12 foot residuals."""
        return len(self.adapted_params) + 12

    @property
    def observation_dim(self) -> int:
        """Length of the observation: the layout, the command, the adapted parameters (normalised),
        then the height scan."""
        scan = 0 if self.height_scan is None else self.height_scan.size
        return LAYOUT_DIMS[self.observation] + (3 if self.commands is not None else 0) + len(self.adapted_params) + scan

    @property
    def weights(self) -> RewardWeights:
        """The reward weights: the named set with the overrides applied."""
        return reward_weights(self.reward, dict(self.reward_weights))

    def weights_for_kind(self, kind: str | None) -> RewardWeights:
        """The reward weights of an episode on generated terrain of ``kind`` (None: a world file):
        :attr:`weights` with that kind's ``reward_weights_by_kind`` overrides applied on top."""
        extra = dict(self.reward_weights_by_kind).get(kind)
        if not extra:
            return self.weights
        return reward_weights(self.reward, dict(self.reward_weights) | dict(extra))

    @property
    def hip_height(self) -> float:
        """The robot's nominal hip height [m], the Froude number's length: the same for every
        gait, so that Froude numbers compare across rows (a gait that walks lower has the same
        legs)."""
        return robot_hip_height(self.robot)

    # ------------------------------------------------------------------ variants
    def replace(self, **changes: Any) -> EnvConfig:
        """A copy with fields replaced (``terrain_<name>`` replaces a terrain field)."""
        terrain = {k[len("terrain_") :]: changes.pop(k) for k in list(changes) if k.startswith("terrain_")}
        if terrain:
            changes["terrain"] = replace(changes.get("terrain", self.terrain), **terrain)
        return replace(self, **changes)

    def for_trials(
        self,
        seconds: float,
        world: str | None = None,
        seeds: tuple[int, ...] = (),
        kind: str | None = None,
        level: int | None = None,
    ) -> EnvConfig:
        """The same environment on other terrain, with episodes long enough for trials of ``seconds``
        simulated seconds (one second to spare): a world file, or generated terrain from ``seeds``
        (of ``kind`` at ``level`` when given). Trials walk one kind at one level: a curriculum is
        dropped."""
        changes: dict[str, Any] = {"terrain_curriculum": None}
        if kind is not None:
            changes["terrain_kind"] = kind
        if level is not None:
            changes["terrain_level"] = level
        return self.replace(
            terrain_world=world,
            terrain_seeds=tuple(dict.fromkeys(seeds)),
            episode_seconds=seconds + 1.0,
            **changes,
        )

    def validation_envs(self, seconds: float, seeds: tuple[int, ...]) -> list[tuple[str, EnvConfig]]:
        """Where a policy trained in this environment is validated, as (label, environment): its own
        terrain on ``seeds``; under a curriculum, each of its kinds at the middle level."""
        cur = self.terrain.curriculum
        if cur is None:
            return [("validation", self.for_trials(seconds, seeds=seeds))]
        return [
            (f"validation {kind} L{MIDDLE_LEVEL}", self.for_trials(seconds, seeds=seeds, kind=kind, level=MIDDLE_LEVEL))
            for kind in cur.kinds
        ]

    # ------------------------------------------------------------------ (de)serialisation
    def to_dict(self) -> dict[str, Any]:
        """Plain types only (YAML and JSON), read back by :meth:`from_dict` (``param_action`` only
        when it is not the default ``"delta"``, ``residual_scale_z``, ``height_scan`` and ``footholds``
        only when set)."""
        d: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "param_action" and value == "delta":
                continue  # the default, written only when it is not: records made before it stay bitwise
            if f.name == "residual_scale_z" and value is None:
                continue  # as above
            if f.name == "reward_weights_by_kind":
                if value:  # written only when set, as above
                    d[f.name] = {kind: dict(terms) for kind, terms in value}
                continue
            if f.name in ("height_scan", "footholds"):
                if value is not None:  # written only when set, as above
                    d[f.name] = value.to_dict()
                continue
            if f.name == "terrain":
                value = value.to_dict()
            elif f.name == "gait":
                value = None if value is None else value.to_dict()
            elif f.name == "reward_weights":
                value = dict(value)
            elif f.name in ("commands", "randomization"):
                value = None if value is None else value.to_dict()
            d[f.name] = value
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EnvConfig:
        """Build from a mapping; unknown keys raise :class:`ConfigError`. ``gait`` may be a mapping
        of :class:`GaitParams` fields or the path of a gait file; ``terrain`` a mapping."""
        if not isinstance(data, dict):
            raise ConfigError("EnvConfig", "(top level)", data, "a mapping of EnvConfig fields")
        reject_unknown_fields("EnvConfig", (f.name for f in fields(cls)), data)
        values = dict(data)
        if "terrain" in values:
            values["terrain"] = TerrainConfig.from_dict(values["terrain"])
        if "gait" in values:
            values["gait"] = resolve_gait(values["gait"])
        if values.get("commands") is not None:
            values["commands"] = CommandSampling.from_dict(values["commands"])
        if values.get("randomization") is not None:
            values["randomization"] = Randomization.from_dict(values["randomization"])
        if values.get("height_scan") is not None:
            values["height_scan"] = HeightScan.from_dict(values["height_scan"])
        if values.get("footholds") is not None:
            values["footholds"] = Footholds.from_dict(values["footholds"])
        if "reward_weights" in values:
            rw = values["reward_weights"] or {}
            if not isinstance(rw, dict):
                raise ConfigError("EnvConfig", "reward_weights", rw, "a mapping of reward weight names to numbers")
            values["reward_weights"] = tuple(rw.items())
        return cls(**values)

    @classmethod
    def keyword_names(cls) -> tuple[str, ...]:
        """The keyword arguments :meth:`from_kwargs` takes."""
        top = tuple(f.name for f in fields(cls) if f.name != "terrain")
        return top + tuple(f"terrain_{f.name}" for f in fields(TerrainConfig))

    @classmethod
    def from_kwargs(cls, base: EnvConfig | None = None, **kwargs: Any) -> EnvConfig:
        """``base`` (default: ``EnvConfig()``) with fields given as keyword arguments: every field
        by its name, the terrain's as ``terrain_<name>``; ``gait`` may be a mapping or a gait file,
        ``height_scan`` and ``footholds`` a mapping or ``True``.

        A generated-terrain keyword (``terrain_seeds``) without ``terrain_world`` means generated
        terrain (``terrain_world=None``); ``terrain_world`` alone clears the seeds.
        """
        base = base if base is not None else cls()
        reject_unknown_fields("EnvConfig keyword", cls.keyword_names(), kwargs)
        kw = dict(kwargs)
        if "gait" in kw:
            kw["gait"] = resolve_gait(kw["gait"])
        if "reward_weights" in kw and isinstance(kw["reward_weights"], dict):
            kw["reward_weights"] = tuple(kw["reward_weights"].items())
        if kw.get("height_scan") is not None and not isinstance(kw["height_scan"], HeightScan):
            kw["height_scan"] = HeightScan.from_dict(kw["height_scan"])
        if kw.get("footholds") is not None and not isinstance(kw["footholds"], Footholds):
            kw["footholds"] = Footholds.from_dict(kw["footholds"])
        if "terrain_seeds" in kw and kw["terrain_seeds"] is not None and "terrain_world" not in kw:
            kw["terrain_world"] = None
        if "terrain_world" in kw and kw["terrain_world"] is not None and "terrain_seeds" not in kw:
            kw["terrain_seeds"] = ()
        if kw.get("terrain_seeds") is None:
            kw.pop("terrain_seeds", None)
        if isinstance(kw.get("terrain_world"), Path):
            kw["terrain_world"] = str(kw["terrain_world"])
        return base.replace(**kw)
