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
criterion (met on every cell or not); ``--json`` writes the cells.

``--casadi``: the CasADi gait's criterion on every kind and level (at least 0.85x the tuned fixed
gait's mean speed, no fall, its calibration within 2 % of the search's simulated seconds, read
from the ``share_of_search`` of each ``--casadi-gaits`` file, default ``gaits/casadi/``).
"""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from quadctl.cli import ArgumentParser, command
from quadctl.errors import UsageError
from quadctl.fileio import write_json_atomic
from quadctl.suite_criteria import casadi_markdown, check, check_casadi, markdown

REPO = Path(__file__).resolve().parent.parent


def calibration_shares(directory: Path) -> dict[tuple[str, int], float]:
    """Per (kind, level), ``source.share_of_search`` of the CasADi gait files in ``directory``
    (``<kind>_L<level>.yaml``, as ``examples/tune_gait.py --suite`` writes them)."""
    shares = {}
    for path in sorted(directory.glob("*_L*.yaml")):
        kind, _, level = path.stem.rpartition("_L")
        try:
            shares[(kind, int(level))] = float(yaml.safe_load(path.read_text())["source"]["share_of_search"])
        except (ValueError, KeyError, TypeError, yaml.YAMLError) as exc:
            raise UsageError(f"{path}: not a CasADi gait file with source.share_of_search ({exc!r})") from None
    return shares


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("suite_json", type=Path, help="a training/evaluate_suite.py --suite-json file")
    p.add_argument("--controller", action="append", default=[], help="a controller's rows (repeatable)")
    p.add_argument("--casadi", action="store_true", help="the CasADi gait's criterion on every kind and level")
    p.add_argument(
        "--casadi-gaits", type=Path, default=REPO / "gaits" / "casadi", help="CasADi gait files (their shares)"
    )
    p.add_argument("--json", type=Path, help="write every cell here")
    args = p.parse_args(argv)
    if not args.controller and not args.casadi:
        raise UsageError("nothing to check: give --controller LABEL (repeatable), --casadi, or both")
    try:
        rows = json.loads(args.suite_json.read_text())["rows"]
    except FileNotFoundError:
        raise UsageError(f"{args.suite_json}: no such file (write it with training/evaluate_suite.py)") from None
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise UsageError(f"{args.suite_json}: not a suite JSON with 'rows' ({exc!r})") from None
    out = {}
    for name in args.controller:
        cells = check(rows, name)
        out[name] = [{**c._asdict(), "ratio": c.ratio} for c in cells]
        print(f"## {name}\n\n{markdown(cells)}")
        for criterion in dict.fromkeys(c.criterion for c in cells):
            of = [c for c in cells if c.criterion == criterion]
            met = sum(c.met for c in of)
            print(f"{criterion}: {met} of {len(of)} cells met" + (" (all)" if met == len(of) else ""))
        print()
    if args.casadi:
        cells = check_casadi(rows, calibration_shares(args.casadi_gaits))
        out["CasADi gait"] = [{**c._asdict(), "ratio": c.ratio} for c in cells]
        met = sum(c.met for c in cells)
        print(f"## CasADi gait\n\n{casadi_markdown(cells)}\ncasadi: {met} of {len(cells)} cells met")
    if args.json is not None:
        write_json_atomic(args.json, {"suite": str(args.suite_json), "controllers": out})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
