"""Check the terrain suite's criteria for learned controllers, on a suite run's JSON.

    python training/suite_criteria.py runs/suite.json --controller "Adaptive RL"
    python training/suite_criteria.py runs/suite.json --controller A --controller B --json runs/criteria.json
    python training/suite_criteria.py runs/suite.json --casadi

Per controller: every kind at the middle level (at least 1.3x the tuned fixed gait's distance,
at most 1 fall in 20), per kind the hardest level where the tuned fixed gait falls in at least
20 % of its trials (at least 1.5x, at most 1 fall in 20), and stairs up and down at every level
whose rise is at least 35 % of the hip height (at least 19 of 20 trials complete the course);
see :mod:`quadctl.suite_criteria`. The rows are those ``training/evaluate_suite.py`` wrote
(``--suite-json``); nothing is re-run. Prints a Markdown table per controller and a line per
criterion (met on every cell or not); a cell of the suite whose rows the file does not hold is
not met, and a file of another split than the test split is named as such; ``--json`` writes the
cells.

``--casadi``: the CasADi gait's criterion on every kind and level (at least 0.85x the tuned fixed
gait's mean speed, no fall, its calibration within 2 % of the search's simulated seconds, read
from the ``share_of_search`` of each ``--casadi-gaits`` file, default ``gaits/casadi/``; a kind
and level without a file is not met); ``--json`` writes its cells under ``casadi``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import yaml

from quadctl.cli import ArgumentParser, command, output_path
from quadctl.errors import UsageError
from quadctl.fileio import write_json_atomic
from quadctl.suite import CASADI_ROW
from quadctl.suite_criteria import casadi_markdown, check, check_casadi, markdown
from quadctl.terrain import KIND_LEVELS

REPO = Path(__file__).resolve().parent.parent


def calibration_shares(directory: Path) -> dict[tuple[str, int], float]:
    """Per (kind, level), ``source.share_of_search`` of the CasADi gait files
    ``directory/<kind>_L<level>.yaml`` (as ``examples/tune_gait.py --suite`` writes them); a kind
    and level without a file has no entry (its cell is not met)."""
    shares = {}
    for kind, levels in KIND_LEVELS.items():
        for level in levels:
            path = directory / f"{kind}_L{level}.yaml"
            if not path.is_file():
                continue
            try:
                shares[(kind, level)] = float(yaml.safe_load(path.read_text())["source"]["share_of_search"])
            except (ValueError, KeyError, TypeError, yaml.YAMLError) as exc:
                raise UsageError(f"{path}: not a CasADi gait file with source.share_of_search ({exc!r})") from None
    if not shares:
        raise UsageError(
            f"{directory}: no CasADi gait files <kind>_L<level>.yaml (write them with examples/tune_gait.py --suite)"
        )
    return shares


#: The fields of a row each check reads (training/evaluate_suite.py writes them all).
ROW_FIELDS = ("controller", "kind", "level", "trials", "falls")
CONTROLLER_FIELDS, CASADI_FIELDS = ("distance_mean", "completion_rate"), ("speed_mean",)


def _require(path: Path, rows: list[dict], fields: tuple[str, ...]) -> None:
    for row in rows:
        for field in fields:
            if field not in row:
                raise UsageError(f"{path}: a row has no {field!r} (rows as training/evaluate_suite.py writes them)")


def _count(label: str, cells: list) -> str:
    met = sum(c.met for c in cells)
    return f"{label}: {met} of {len(cells)} cells met" + (" (all)" if met == len(cells) else "")


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("suite_json", type=Path, help="a training/evaluate_suite.py --suite-json file")
    p.add_argument("--controller", action="append", default=[], help="a controller's rows (repeatable)")
    p.add_argument("--casadi", action="store_true", help="the CasADi gait's criterion on every kind and level")
    p.add_argument(
        "--casadi-gaits", type=Path, default=REPO / "gaits" / "casadi", help="CasADi gait files (their shares)"
    )
    p.add_argument("--json", type=output_path, help="write every cell here")
    args = p.parse_args(argv)
    if not args.controller and not args.casadi:
        raise UsageError("nothing to check: give --controller LABEL (repeatable), --casadi, or both")
    try:
        data = json.loads(args.suite_json.read_text())
        rows = data["rows"]
    except FileNotFoundError:
        raise UsageError(f"{args.suite_json}: no such file (write it with training/evaluate_suite.py)") from None
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise UsageError(f"{args.suite_json}: not a suite JSON with 'rows' ({exc!r})") from None
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise UsageError(f"{args.suite_json}: 'rows' is not a list of mappings (one per controller, kind and level)")
    _require(
        args.suite_json,
        rows,
        ROW_FIELDS + (CONTROLLER_FIELDS if args.controller else ()) + (CASADI_FIELDS if args.casadi else ()),
    )
    split = data.get("split") if isinstance(data, dict) else None
    if split != "test":  # the targets are on the held-out test rows
        print(f"note: these rows are of the {split or 'unrecorded'} split, not the suite's held-out test trials\n")
    out = {}
    for name in args.controller:
        cells = check(rows, name)
        out[name] = [{**c._asdict(), "ratio": c.ratio} for c in cells]
        print(f"## {name}\n\n{markdown(cells)}")
        for criterion in dict.fromkeys(c.criterion for c in cells):
            print(_count(criterion, [c for c in cells if c.criterion == criterion]))
        print()
    if args.casadi:
        cells = check_casadi(rows, calibration_shares(args.casadi_gaits))
        # a share without a file is NaN in the cell, null in the JSON
        casadi = [{**c._asdict(), "share": None if math.isnan(c.share) else c.share, "ratio": c.ratio} for c in cells]
        print(f"## {CASADI_ROW}\n\n{casadi_markdown(cells)}\n{_count('casadi', cells)}")
    if args.json is not None:
        record = {"suite": str(args.suite_json), "controllers": out}
        if args.casadi:
            record["casadi"] = casadi
        write_json_atomic(args.json, record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
