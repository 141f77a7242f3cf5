"""Check the terrain suite's criteria for learned controllers, on a suite run's JSON.

    python training/suite_criteria.py runs/suite.json --controller "Adaptive RL"
    python training/suite_criteria.py runs/suite.json --controller A --controller B --json runs/criteria.json

Per controller: every kind at the middle level (at least 1.3x the tuned fixed gait's distance,
at most 1 fall in 20), per kind the hardest level where the tuned fixed gait falls in at least
20 % of its trials (at least 1.5x, at most 1 fall in 20), and stairs up and down at every level
whose rise is at least 35 % of the hip height (at least 19 of 20 trials complete the course);
see :mod:`quadctl.suite_criteria`. The rows are those ``training/evaluate_suite.py`` wrote
(``--suite-json``); nothing is re-run. Prints a Markdown table per controller and a line per
criterion (met on every cell or not); ``--json`` writes the cells.
"""

from __future__ import annotations

import json
from pathlib import Path

from quadctl.cli import ArgumentParser, command
from quadctl.errors import UsageError
from quadctl.fileio import write_json_atomic
from quadctl.suite_criteria import check, markdown


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("suite_json", type=Path, help="a training/evaluate_suite.py --suite-json file")
    p.add_argument("--controller", action="append", required=True, help="a controller's rows (repeatable)")
    p.add_argument("--json", type=Path, help="write every cell here")
    args = p.parse_args(argv)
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
    if args.json is not None:
        write_json_atomic(args.json, {"suite": str(args.suite_json), "controllers": out})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
