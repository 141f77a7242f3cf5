"""Typed errors of the policy format. Each names the file at fault and says what is allowed.

All derive from :class:`~quadctl.errors.CheckpointError`, so code that already catches a bad
checkpoint or run directory catches these too.
"""

from __future__ import annotations

from quadctl.errors import CheckpointError, QuadctlError


class PolicyFormatError(CheckpointError):
    """A file of a safe-format policy directory is missing, unreadable or inconsistent.

    Attributes:
        path: the file (or directory) at fault.
        problem: what is wrong with it, and what is allowed.
    """

    def __init__(self, path: object, problem: str) -> None:
        self.path = path
        self.problem = problem
        QuadctlError.__init__(self, f"policy file {path}: {problem}")


class ManifestError(PolicyFormatError):
    """A policy directory does not match its ``manifest.json``: a listed file is missing or altered,
    a file is not listed, or the manifest itself is missing, empty or malformed."""


class UntrustedPickleError(CheckpointError):
    """Loading this file would unpickle it, which runs whatever code the file holds, and the caller
    did not say it trusts the file (``trust=True``, ``--trust-pickle``)."""

    def __init__(self, path: object, problem: str) -> None:
        self.path = path
        self.problem = problem
        QuadctlError.__init__(self, f"{path}: {problem}")


class ObservationShapeError(QuadctlError, ValueError):
    """An observation given to a policy does not have the length the policy was trained on, or
    not the number of axes the call takes (one observation, or a batch of them)."""


class ObservationValueError(QuadctlError, ValueError):
    """An observation given to a policy holds NaN or infinite entries (its action would be NaN)."""
