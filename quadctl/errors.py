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
        super().__init__(f"{owner}.{field} = {_shown(value)!r} is invalid; allowed: {allowed}")


def _shown(value: object) -> object:
    """``value`` as a message shows it: NumPy scalars and arrays as the Python numbers and lists
    they hold (``0.9``, not ``np.float64(0.9)``), inside lists and tuples too."""
    if isinstance(value, (list, tuple)):
        return type(value)(_shown(v) for v in value)
    tolist = getattr(value, "tolist", None)  # numpy.generic and numpy.ndarray, without importing NumPy
    if callable(tolist) and type(value).__module__ == "numpy":
        return tolist()
    return value


def reject_unknown_fields(owner: str, known: Iterable[str], data: Mapping[str, object]) -> None:
    """Raise :class:`ConfigError` for the first key of ``data`` that is not a field of ``owner``."""
    names = set(known)
    for key in data:
        if key not in names:
            raise ConfigError(owner, key, data[key], f"one of {sorted(names)}")


class ConfigFileError(ConfigError):
    """A configuration file (YAML or JSON) cannot be read as what it should hold: missing, a
    directory, not UTF-8 text, a syntax error, or a top level of the wrong kind.

    Attributes:
        path: the file.
        problem: what is wrong with it (with the line and column of a syntax error).
        allowed: what the file should be.
    """

    def __init__(self, path: object, problem: str, allowed: str) -> None:
        self.path = path
        self.problem = problem
        self.owner = str(path)
        self.field = "(file)"
        self.value = None
        self.allowed = allowed
        QuadctlError.__init__(self, f"{path}: {problem}; allowed: {allowed}")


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
    """The physics diverged (MuJoCo BADQACC/BADQVEL/BADQPOS, a non-finite control: BADCTRL, or a
    non-finite state)."""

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


class RunCompleteError(QuadctlError):
    """A training run asked to resume has already finished; it is extended only when asked to be.

    Attributes:
        run_dir: the run directory.
        env_steps: environment steps it finished with.
        total_timesteps: the budget it finished.
    """

    def __init__(self, run_dir: object, env_steps: int, total_timesteps: int) -> None:
        self.run_dir = run_dir
        self.env_steps = env_steps
        self.total_timesteps = total_timesteps
        super().__init__(
            f"run {run_dir} is complete ({env_steps} environment steps of a {total_timesteps}-step budget; "
            "final_model.zip written); resuming it would retrain and overwrite it. Allowed: extend its budget "
            "(train_ppo.py --resume RUN --extend STEPS, or train(..., extend=True) with a larger total_timesteps)"
        )


class UsageError(QuadctlError, ValueError):
    """A command-line tool was given arguments it cannot use (the message says which and what is
    allowed); the tools print it as one line and exit with status 2."""


class InfeasibleGaitError(QuadctlError):
    """The gait-tuning problem has no feasible solution for the requested constraints."""


class MissingExtraError(QuadctlError, ImportError):
    """An optional package is not installed.

    Attributes:
        package: the missing package's import name.
        extra: the quadctl extra that installs it (``pip install quadctl[<extra>]``).
        needed_for: what needs it.
    """

    def __init__(self, package: str, extra: str, needed_for: str) -> None:
        self.package = package
        self.extra = extra
        self.needed_for = needed_for
        super().__init__(
            f"{needed_for} needs the {package!r} package, which is not installed: pip install quadctl[{extra}]"
        )
