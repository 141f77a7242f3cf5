"""Typed errors raised by quadctl.

Every error derives from :class:`QuadctlError`, so callers can catch the whole family at once,
and each specific class carries the values needed to investigate the failure.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping


class QuadctlError(Exception):
    """Base class of every error raised by quadctl."""


class ConfigError(QuadctlError, ValueError):
    """A configuration field is outside its allowed range or of the wrong kind."""

    def __init__(self, owner: str, field: str, value: object, allowed: str) -> None:
        self.owner = owner
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{owner}.{field} = {value!r} is invalid; allowed: {allowed}")


def reject_unknown_fields(owner: str, known: Iterable[str], data: Mapping[str, object]) -> None:
    """Raise :class:`ConfigError` for the first key of ``data`` that is not a field of ``owner``."""
    names = set(known)
    for key in data:
        if key not in names:
            raise ConfigError(owner, key, data[key], f"one of {sorted(names)}")


class UnknownNameError(QuadctlError, KeyError):
    """A name (leg, joint, preset, reward set, ...) is not one of the valid names."""

    def __init__(self, kind: str, name: str, valid: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.valid = tuple(valid)
        super().__init__(f"unknown {kind} {name!r}; valid: {', '.join(self.valid)}")

    def __str__(self) -> str:  # KeyError would otherwise quote the whole message
        return str(self.args[0])


class ModelMismatchError(QuadctlError):
    """The URDF (Pinocchio) and MJCF (MuJoCo) descriptions of the robot disagree."""

    def __init__(self, what: str, detail: str) -> None:
        self.what = what
        self.detail = detail
        super().__init__(f"URDF and MJCF disagree on {what}: {detail}")


class ModelStructureError(QuadctlError):
    """A model file lacks something quadctl needs (a joint, a foot frame, a sensor, ...)."""


class IKInputError(QuadctlError, ValueError):
    """An inverse-kinematics input has the wrong shape or holds NaN or infinite values."""

    def __init__(self, name: str, problem: str) -> None:
        self.name = name
        self.problem = problem
        super().__init__(f"IK input {name!r}: {problem}")


class SolverError(QuadctlError):
    """A QP backend is unavailable or failed in a way that cannot be reported as a status."""


class ActionError(QuadctlError, ValueError):
    """An environment or controller action has the wrong shape or is not finite."""


class SimulationDivergedError(QuadctlError):
    """The physics diverged (MuJoCo BADQACC/BADQVEL/BADQPOS or a non-finite state)."""

    def __init__(self, reason: str, time: float) -> None:
        self.reason = reason
        self.time = time
        super().__init__(f"simulation diverged at t = {time:.4f} s: {reason}")


class CheckpointError(QuadctlError):
    """A checkpoint or run directory is missing, incomplete or corrupt."""

    def __init__(self, path: object, problem: str) -> None:
        self.path = path
        self.problem = problem
        super().__init__(f"checkpoint {path}: {problem}")


class InfeasibleGaitError(QuadctlError):
    """The gait-tuning problem has no feasible solution for the requested constraints."""
