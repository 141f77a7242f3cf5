"""Velocity commands of a command-following environment: how they are drawn, resampled and fixed.

:class:`CommandSampling` (``EnvConfig.commands``) holds the settings; :class:`CommandSchedule` one
environment's command in force. As in MuJoCo Playground's joystick task, each component is drawn
uniformly in its range and is zero with a probability of its own (so pure turns and pure side
steps are all trained); with ``stand_probability`` the whole command is zero (standing still) that
often, on top of the components' own zeros. The command is resampled within an episode after
exponentially distributed intervals of simulated time. ``reset(options={"command": (vx, vy,
yaw_rate)})`` fixes the command for the episode (no resampling); ``info["command"]`` reports the
one in force.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadctl.commands import COMMAND_COMPONENTS, BodyCommand, CommandConfig, CommandRanges
from quadctl.errors import ConfigError
from quadctl.validation import require_float


@dataclass(frozen=True)
class CommandSampling:
    """How commands are drawn (see the module docstring).

    Attributes:
        ranges: the command box (each component uniform in its range).
        zero_probability: per component (vx, vy, yaw rate), the chance it is exactly zero.
        stand_probability: the chance that a draw is the zero command (stand still) as a whole;
            0 draws no extra random number, so configurations without it replay unchanged.
        resample_seconds: mean interval between resamplings within an episode [s] (exponential);
            None: one command per episode.
        hold_params: the controller's :attr:`quadctl.commands.CommandConfig.hold_params`: while
            the zero command is in force the gait keeps its parameters (the policy's parameter
            deltas are ignored; its foot residuals still act). Off by default.
    """

    ranges: CommandRanges = field(default_factory=CommandRanges)
    zero_probability: tuple[float, float, float] = (0.15, 0.5, 0.4)
    resample_seconds: float | None = 5.0
    stand_probability: float = 0.0
    hold_params: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.ranges, CommandRanges):
            raise ConfigError("CommandSampling", "ranges", self.ranges, "a CommandRanges")
        z = self.zero_probability
        if not isinstance(z, (tuple, list)) or len(z) != 3:
            raise ConfigError("CommandSampling", "zero_probability", z, "three probabilities (vx, vy, yaw rate)")
        object.__setattr__(
            self,
            "zero_probability",
            tuple(require_float("CommandSampling", f"zero_probability[{i}]", v, 0.0, 1.0) for i, v in enumerate(z)),
        )
        object.__setattr__(
            self,
            "stand_probability",
            require_float("CommandSampling", "stand_probability", self.stand_probability, 0.0, 1.0),
        )
        if not isinstance(self.hold_params, bool):
            raise ConfigError("CommandSampling", "hold_params", self.hold_params, "true or false")
        if self.resample_seconds is not None:
            object.__setattr__(
                self,
                "resample_seconds",
                require_float("CommandSampling", "resample_seconds", self.resample_seconds, 0.0, low_open=True),
            )

    def to_dict(self) -> dict[str, Any]:
        r = self.ranges
        return {
            "ranges": {"vx": list(r.vx), "vy": list(r.vy), "yaw_rate": list(r.yaw_rate)},
            "zero_probability": list(self.zero_probability),
            "resample_seconds": self.resample_seconds,
            "stand_probability": self.stand_probability,
            # Written only when on, so that the records of configurations without it stay as they were.
            **({"hold_params": True} if self.hold_params else {}),
        }

    def command_config(self) -> CommandConfig:
        """The controllers' command-following settings this configuration asks for."""
        return CommandConfig(hold_params=self.hold_params)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CommandSampling:
        from quadctl.errors import reject_unknown_fields

        if not isinstance(data, dict):
            raise ConfigError("EnvConfig", "commands", data, "a mapping of CommandSampling fields")
        known = ("ranges", "zero_probability", "resample_seconds", "stand_probability", "hold_params")
        reject_unknown_fields("CommandSampling", known, data)
        values = dict(data)
        if "ranges" in values:
            ranges = values["ranges"]
            if not isinstance(ranges, dict):
                raise ConfigError("CommandSampling", "ranges", ranges, "a mapping vx/vy/yaw_rate -> [low, high]")
            reject_unknown_fields("CommandSampling.ranges", COMMAND_COMPONENTS, ranges)
            values["ranges"] = CommandRanges(**{k: tuple(v) for k, v in ranges.items()})
        if "zero_probability" in values:
            values["zero_probability"] = tuple(values["zero_probability"])
        return cls(**values)

    def draw(self, rng: np.random.Generator) -> BodyCommand:
        """A random command: the zero command with ``stand_probability``, otherwise each component
        uniform in its range and zero with its own probability."""
        if self.stand_probability > 0.0 and rng.random() < self.stand_probability:
            return BodyCommand(0.0, 0.0, 0.0)
        lows = (self.ranges.vx[0], self.ranges.vy[0], self.ranges.yaw_rate[0])
        highs = (self.ranges.vx[1], self.ranges.vy[1], self.ranges.yaw_rate[1])
        u = rng.uniform(lows, highs)
        zero = rng.random(3) < np.array(self.zero_probability)
        vx, vy, wz = (0.0 if z else float(v) for v, z in zip(u, zero, strict=True))
        return BodyCommand(vx, vy, wz)


class CommandSchedule:
    """One environment's command in force, and when it is resampled (simulated time)."""

    def __init__(self, sampling: CommandSampling) -> None:
        self.sampling = sampling
        self.command = BodyCommand(0.0, 0.0, 0.0)
        self.fixed = False
        self._next_resample = float("inf")

    def reset(self, rng: np.random.Generator, options: dict[str, Any], time: float) -> BodyCommand:
        """The episode's first command: ``options["command"]`` (checked against the ranges, then fixed
        for the episode) or a random one."""
        if "command" in options:
            value = options["command"]
            if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list, np.ndarray)) or len(value) != 3:
                raise ConfigError(
                    "reset options", "command", value, "(vx [m/s], vy [m/s], yaw_rate [rad/s]): three numbers"
                )
            self.command = self.sampling.ranges.check(*value)
            self.fixed = True
            self._next_resample = float("inf")
        else:
            self.command = self.sampling.draw(rng)
            self.fixed = False
            self._schedule(rng, time)
        return self.command

    def fix(self, vx: Any, vy: Any, yaw_rate: Any) -> BodyCommand:
        """Fix the command (checked against the ranges) until the next reset."""
        self.command = self.sampling.ranges.check(vx, vy, yaw_rate)
        self.fixed = True
        self._next_resample = float("inf")
        return self.command

    def _schedule(self, rng: np.random.Generator, time: float) -> None:
        mean = self.sampling.resample_seconds
        self._next_resample = float("inf") if mean is None else time + float(rng.exponential(mean))

    def update(self, rng: np.random.Generator, time: float) -> bool:
        """Resample when due; True when the command changed."""
        if self.fixed or time < self._next_resample:
            return False
        self.command = self.sampling.draw(rng)
        self._schedule(rng, time)
        return True
