"""The terrain suite's criteria for a learned controller, checked on the rows of a suite run.

What the suite must show of a learned controller (each on the held-out test rows, every trial
count scaled from "in 20"):

- ``middle``: on every kind at :data:`~quadctl.terrain.MIDDLE_LEVEL`, at least
  :data:`MIDDLE_RATIO` times the tuned fixed gait's mean distance with at most 1 fall in 20;
- ``hardest``: per kind, at the hardest level where the tuned fixed gait falls in at least
  :data:`HARD_FALL_SHARE` of its trials (a kind where it never does has no such cell), at most 1
  fall in 20 and at least :data:`HARDEST_RATIO` times the tuned fixed gait's distance;
- ``stairs``: on stairs up and down at every level whose rise is at least :data:`STAIRS_RISE` of
  the hip height, at least 19 of 20 trials complete the course.

And of the calibrated CasADi gait (:func:`check_casadi`), on every kind and level: at least
:data:`CASADI_SPEED_SHARE` of the tuned fixed gait's mean speed with no fall, its calibration
having walked at most :data:`CASADI_BUDGET_SHARE` of the simulated seconds the search spent on
that row.

The rows are those :func:`quadctl.suite_report.write_report` writes to its JSON (``rows``: one
mapping per controller, kind and level). ``training/suite_criteria.py`` prints the verdicts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

from quadctl.errors import UnknownNameError
from quadctl.suite import CASADI_ROW, SUITE_LEVELS, TUNED_ROW
from quadctl.terrain import KIND_LEVELS, KINDS, MIDDLE_LEVEL

#: Mean distance over the tuned fixed gait's at the middle level, and at the hardest level.
MIDDLE_RATIO, HARDEST_RATIO = 1.3, 1.5
#: Falls, and trials that do not complete a stairs course, allowed per trial: 1 in 20.
ALLOWED_SHARE = 1 / 20
#: The tuned fixed gait's share of falls that makes a level hard.
HARD_FALL_SHARE = 0.2
#: Stairs whose rise over the hip height is at least this must be completed.
STAIRS_RISE = 0.35
STAIRS = ("stairs_up", "stairs_down")
#: The CasADi gait's share of the tuned fixed gait's speed, and its calibration's largest share
#: of the search's simulated seconds.
CASADI_SPEED_SHARE, CASADI_BUDGET_SHARE = 0.85, 0.02


class Cell(NamedTuple):
    """One criterion on one kind and level.

    Attributes:
        criterion: ``"middle"``, ``"hardest"`` or ``"stairs"``.
        kind, level: the suite's row.
        distance: the controller's mean distance [m].
        reference: the tuned fixed gait's mean distance [m].
        falls, trials: the controller's falls in its trials.
        completed: its trials that completed the course.
        met: whether the criterion holds; ``need`` says what it asks for.
    """

    criterion: str
    kind: str
    level: int
    distance: float
    reference: float
    falls: int
    trials: int
    completed: int
    met: bool
    need: str

    @property
    def ratio(self) -> float:
        """Distance over the tuned fixed gait's (NaN when that is not positive)."""
        return self.distance / self.reference if self.reference > 0 else math.nan


class GaitCell(NamedTuple):
    """The CasADi criterion on one kind and level.

    Attributes:
        kind, level: the suite's row.
        speed, reference: the CasADi gait's and the tuned fixed gait's mean speed [m/s].
        falls, trials: the CasADi gait's falls in its trials.
        share: its calibration's simulated seconds over the search's (NaN: no record).
        met: whether the criterion holds; ``need`` says what it asks for.
    """

    kind: str
    level: int
    speed: float
    reference: float
    falls: int
    trials: int
    share: float
    met: bool
    need: str

    @property
    def ratio(self) -> float:
        """Speed over the tuned fixed gait's (NaN when that is not positive)."""
        return self.speed / self.reference if self.reference > 0 else math.nan


def _allowed(trials: int) -> int:
    # 1 in 20, exact for multiples of 20 (floating 0.05 * 20 is 1.0000000000000002 or so).
    return math.floor(ALLOWED_SHARE * trials + 1e-9)


def _completed(row: Mapping[str, Any]) -> int:
    rate = row["completion_rate"]
    return 0 if rate is None or math.isnan(rate) else round(rate * row["trials"])


def controllers(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The controllers of ``rows``, in their order."""
    return list(dict.fromkeys(r["controller"] for r in rows))


def check(rows: Sequence[Mapping[str, Any]], controller: str) -> list[Cell]:
    """Every criterion cell of ``controller`` on ``rows`` (see the module docstring), over the
    whole suite (every kind of :data:`~quadctl.terrain.KINDS`, levels
    :data:`~quadctl.suite.SUITE_LEVELS`): middle level first, then the hardest levels, then the
    stairs. A cell whose rows are not in ``rows`` is not met (its ``trials`` 0, its ``need`` says
    which row is missing), and so is a kind's hardest level where the tuned fixed gait's rows do
    not cover the suite's levels (it cannot be told).

    Raises:
        UnknownNameError: ``controller`` (or the tuned fixed gait) has no row.
    """
    names = controllers(rows)
    for name in (controller, TUNED_ROW):
        if name not in names:
            raise UnknownNameError("suite controller", name, names)
    own = {(r["kind"], r["level"]): r for r in rows if r["controller"] == controller}
    tuned = {(r["kind"], r["level"]): r for r in rows if r["controller"] == TUNED_ROW}

    def absent(criterion: str, key: tuple[str, int], what: str) -> Cell:
        return Cell(criterion, *key, math.nan, math.nan, 0, 0, 0, False, f"not in the rows: {what}")

    def cell(criterion: str, key: tuple[str, int], ratio: float | None) -> Cell:
        row, ref = own.get(key), tuned.get(key)
        if row is None:
            return absent(criterion, key, f"{controller!r} on {key[0]} L{key[1]}")
        if ref is None and ratio is not None:
            return absent(criterion, key, f"{TUNED_ROW!r} on {key[0]} L{key[1]}")
        falls, trials, completed = int(row["falls"]), int(row["trials"]), _completed(row)
        allowed = _allowed(trials)
        reference = math.nan if ref is None else ref["distance_mean"]
        if ratio is None:
            met = trials - completed <= allowed
            need = f">= {trials - allowed}/{trials} completed"
        else:
            met = falls <= allowed and row["distance_mean"] >= ratio * reference
            need = f">= {ratio}x, <= {allowed}/{trials} falls"
        return Cell(criterion, *key, row["distance_mean"], reference, falls, trials, completed, met, need)

    cells = [cell("middle", (kind, MIDDLE_LEVEL), MIDDLE_RATIO) for kind in KINDS]
    for kind in KINDS:
        uncovered = [lv for lv in SUITE_LEVELS if (kind, lv) not in tuned]
        if uncovered:
            cells.append(absent("hardest", (kind, uncovered[0]), f"{TUNED_ROW!r} on {kind} L{uncovered}"))
            continue
        hard = [lv for (k, lv), r in tuned.items() if k == kind and r["falls"] >= HARD_FALL_SHARE * r["trials"]]
        if hard:
            cells.append(cell("hardest", (kind, max(hard)), HARDEST_RATIO))
    for kind in STAIRS:
        levels = [lv for lv in SUITE_LEVELS if KIND_LEVELS[kind][lv] >= STAIRS_RISE]
        cells.extend(cell("stairs", (kind, lv), None) for lv in levels)
    return cells


def check_casadi(rows: Sequence[Mapping[str, Any]], shares: Mapping[tuple[str, int], float]) -> list[GaitCell]:
    """The CasADi criterion on every kind and level where both the CasADi gait and the tuned
    fixed gait have a row, in the rows' order. ``shares``: per (kind, level), the calibration's
    simulated seconds over the search's (``share_of_search`` of ``gaits/casadi/``); a missing
    one fails its cell.

    Raises:
        UnknownNameError: the CasADi gait (or the tuned fixed gait) has no row.
    """
    names = controllers(rows)
    for name in (CASADI_ROW, TUNED_ROW):
        if name not in names:
            raise UnknownNameError("suite controller", name, names)
    tuned = {(r["kind"], r["level"]): r for r in rows if r["controller"] == TUNED_ROW}
    need = f">= {CASADI_SPEED_SHARE}x speed, 0 falls, <= {CASADI_BUDGET_SHARE:.0%} of the search"
    cells = []
    for row in rows:
        key = (row["kind"], row["level"])
        if row["controller"] != CASADI_ROW or key not in tuned:
            continue
        speed, reference = row["speed_mean"], tuned[key]["speed_mean"]
        share = float(shares.get(key, math.nan))
        met = row["falls"] == 0 and speed >= CASADI_SPEED_SHARE * reference and share <= CASADI_BUDGET_SHARE
        cells.append(GaitCell(*key, speed, reference, int(row["falls"]), int(row["trials"]), share, met, need))
    return cells


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def casadi_markdown(cells: Sequence[GaitCell]) -> str:
    """The CasADi cells as a Markdown table."""
    header = ("kind", "level", "speed", "vs tuned fixed gait", "falls", "share of the search", "met")
    return _table(
        header,
        [
            (
                c.kind,
                str(c.level),
                f"{c.speed:.3f} m/s",
                f"{c.ratio:.2f}x",
                f"{c.falls}/{c.trials}",
                f"{c.share:.2%}",
                "yes" if c.met else "no",
            )
            for c in cells
        ],
    )


def markdown(cells: Sequence[Cell]) -> str:
    """The cells as a Markdown table."""
    header = ("criterion", "kind", "level", "distance", "vs tuned fixed gait", "falls", "completed", "needs", "met")
    return _table(
        header,
        [
            (
                c.criterion,
                c.kind,
                str(c.level),
                *(
                    (f"{c.distance:.2f} m", f"{c.ratio:.2f}x", f"{c.falls}/{c.trials}", f"{c.completed}/{c.trials}")
                    if c.trials
                    else ("",) * 4
                ),
                c.need,
                "yes" if c.met else "no",
            )
            for c in cells
        ],
    )
