"""The suite's criteria, on synthetic rows whose verdicts are known, and the script on a file."""

from __future__ import annotations

import json

import pytest

from quadctl.errors import UnknownNameError
from quadctl.suite import CASADI_ROW
from quadctl.suite_criteria import TUNED_ROW, check, check_casadi, markdown
from quadctl.terrain import KINDS
from tests.conftest import load_script

LEARNED = "Learned"


def row(controller, kind, level, distance, falls=0, completed=0, trials=20):
    return {
        "controller": controller,
        "kind": kind,
        "level": level,
        "trials": trials,
        "distance_mean": distance,
        "falls": falls,
        "completion_rate": completed / trials,
    }


def suite(learned=None, tuned_falls=None):
    """Every kind at levels 1-5: the tuned gait walks 10 m with ``tuned_falls[(kind, level)]`` falls
    (0 elsewhere); the learned controller 15 m (1.5x) with no fall and every trial completed,
    except where ``learned[(kind, level)]`` gives (distance, falls, completed)."""
    learned, tuned_falls = learned or {}, tuned_falls or {}
    rows = []
    for kind in KINDS:
        for level in range(1, 6):
            rows.append(row(TUNED_ROW, kind, level, 10.0, tuned_falls.get((kind, level), 0)))
            d, f, c = learned.get((kind, level), (15.0, 0, 20))
            rows.append(row(LEARNED, kind, level, d, f, c))
    return rows


def verdicts(cells):
    return {(c.criterion, c.kind, c.level): c.met for c in cells}


def test_every_criterion_met_and_the_cells_it_checks():
    cells = check(suite(tuned_falls={("bumps", 3): 4, ("bumps", 2): 5, ("stairs_down", 5): 6}), LEARNED)
    v = verdicts(cells)
    assert all(v.values())
    assert [k for k in v if k[0] == "middle"] == [("middle", kind, 3) for kind in KINDS]
    # the hardest level where the tuned gait falls in >= 20 %: bumps 3 (not 2), stairs down 5
    assert [k for k in v if k[0] == "hardest"] == [("hardest", "bumps", 3), ("hardest", "stairs_down", 5)]
    # stairs whose rise is >= 35 % of the hip height: levels 3-5, up and down
    stairs = [("stairs", s, lv) for s in ("stairs_up", "stairs_down") for lv in (3, 4, 5)]
    assert [k for k in v if k[0] == "stairs"] == stairs
    assert cells[0].ratio == pytest.approx(1.5)


def test_a_level_is_hard_from_20_percent_of_the_tuned_gait_falls():
    cells = check(suite(tuned_falls={("slopes", 4): 3, ("slopes", 2): 4}), LEARNED)
    assert [(c.kind, c.level) for c in cells if c.criterion == "hardest"] == [("slopes", 2)]


@pytest.mark.parametrize(
    "cell, learned, met",
    [
        (("middle", "blocks", 3), (13.0, 1, 20), True),  # 1.3x, 1 fall
        (("middle", "blocks", 3), (12.99, 0, 20), False),  # under 1.3x
        (("middle", "blocks", 3), (20.0, 2, 20), False),  # 2 falls
        (("hardest", "bumps", 3), (15.0, 1, 20), True),  # 1.5x, 1 fall
        (("hardest", "bumps", 3), (14.99, 0, 20), False),  # under 1.5x (1.3x is not enough here)
        (("hardest", "bumps", 3), (30.0, 2, 20), False),
        (("stairs", "stairs_up", 4), (15.0, 0, 19), True),  # 19 of 20 completed
        (("stairs", "stairs_up", 4), (15.0, 0, 18), False),
    ],
)
def test_each_threshold(cell, learned, met):
    _, kind, level = cell
    cells = check(suite({(kind, level): learned}, tuned_falls={("bumps", 3): 4}), LEARNED)
    assert verdicts(cells)[cell] is met


def test_other_trial_counts_scale_the_allowance():
    rows = [row(TUNED_ROW, "bumps", 3, 10.0, 0, 0, 40), row(LEARNED, "bumps", 3, 15.0, 2, 40, 40)]
    assert check(rows, LEARNED)[0].met  # 2 falls in 40
    rows[1]["falls"] = 3
    assert not check(rows, LEARNED)[0].met


def test_an_unknown_controller_names_the_ones_there():
    with pytest.raises(UnknownNameError, match=r"unknown suite controller 'Nope'; valid: Tuned fixed gait, Learned$"):
        check(suite(), "Nope")
    with pytest.raises(UnknownNameError, match="Tuned fixed gait"):
        check([r for r in suite() if r["controller"] != TUNED_ROW], LEARNED)


def test_the_script_prints_and_writes_the_cells(tmp_path, capsys):
    path = tmp_path / "suite.json"
    path.write_text(json.dumps({"rows": suite({("slopes", 3): (11.0, 0, 20)}, tuned_falls={("bumps", 3): 4})}))
    script = load_script("training/suite_criteria.py")
    out = tmp_path / "criteria.json"
    assert script.main.__wrapped__([str(path), "--controller", LEARNED, "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "middle: 4 of 5 cells met\n" in text and "hardest: 1 of 1 cells met (all)" in text
    assert "| middle | slopes | 3 | 11.00 m | 1.10x | 0/20 | 20/20 | >= 1.3x, <= 1/20 falls | no |" in text
    cells = json.loads(out.read_text())["controllers"][LEARNED]
    assert [c["met"] for c in cells if c["criterion"] == "middle"] == [True, True, True, True, False]
    assert markdown(check(json.loads(path.read_text())["rows"], LEARNED)) in text
    assert script.main([str(tmp_path / "missing.json"), "--controller", LEARNED]) == 2
    capsys.readouterr()
    assert script.main([str(path), "--controller", "Nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown suite controller 'Nope'; valid: Tuned fixed gait, Learned" in err and "a row has no" not in err


def test_cells_whose_rows_are_missing_are_not_met_and_say_which():
    full = suite(tuned_falls={("bumps", 3): 4})
    # The learned controller on bumps 3 alone (met), and the tuned gait on bumps only: the other
    # kinds' middle cells, the stairs cells and the hardest levels of the kinds the tuned gait's
    # rows do not cover are not met, and say which row is missing.
    rows = [r for r in full if r["kind"] == "bumps" and (r["controller"] == TUNED_ROW or r["level"] == 3)]
    cells = check(rows, LEARNED)
    v = verdicts(cells)
    assert v[("middle", "bumps", 3)] and v[("hardest", "bumps", 3)]
    assert [k for k, met in v.items() if not met and k[0] == "middle"] == [("middle", k, 3) for k in KINDS[1:]]
    assert [k for k in v if k[0] == "stairs"] == [
        ("stairs", s, lv) for s in ("stairs_up", "stairs_down") for lv in (3, 4, 5)
    ]
    assert not any(met for k, met in v.items() if k[0] == "stairs")
    blocks = next(c for c in cells if (c.criterion, c.kind) == ("hardest", "blocks"))
    assert not blocks.met and blocks.trials == 0 and "'Tuned fixed gait' on blocks L[1, 2, 3, 4, 5]" in blocks.need
    stairs = next(c for c in cells if (c.criterion, c.kind, c.level) == ("stairs", "stairs_up", 3))
    assert stairs.need == "not in the rows: 'Learned' on stairs_up L3"
    # Stairs need no tuned row: the learned controller's completions decide.
    rows = [r for r in full if r["controller"] == LEARNED or r["kind"] != "stairs_up"]
    assert all(c.met for c in check(rows, LEARNED) if c.criterion == "stairs")


def test_the_script_counts_missing_cells_and_names_the_split(tmp_path, capsys):
    rows = [r for r in suite() if r["kind"] == "bumps"]
    path = tmp_path / "suite.json"
    path.write_text(json.dumps({"rows": rows, "split": "validation"}))
    assert load_script("training/suite_criteria.py").main.__wrapped__([str(path), "--controller", LEARNED]) == 0
    text = capsys.readouterr().out
    assert text.startswith("note: these rows are of the validation split, not the suite's held-out test trials")
    assert "middle: 1 of 5 cells met\n" in text and "stairs: 0 of 6 cells met\n" in text and "(all)" not in text


def gait_rows(casadi=None, trials=20):
    """Every kind at levels 1-5: the tuned gait at 1.0 m/s, the CasADi gait at 0.9 m/s with no
    fall, except where ``casadi[(kind, level)]`` gives (speed, falls)."""
    casadi = casadi or {}
    rows = []
    for kind in KINDS:
        for level in range(1, 6):
            common = {"kind": kind, "level": level, "trials": trials}
            rows.append({"controller": TUNED_ROW, **common, "speed_mean": 1.0, "falls": 0})
            speed, falls = casadi.get((kind, level), (0.9, 0))
            rows.append({"controller": CASADI_ROW, **common, "speed_mean": speed, "falls": falls})
    return rows


def shares(value=0.01, **at):
    return {(kind, level): at.get(f"{kind}_{level}", value) for kind in KINDS for level in range(1, 6)}


def test_the_casadi_criterion_on_every_kind_and_level():
    cells = check_casadi(gait_rows(), shares())
    assert [(c.kind, c.level) for c in cells] == [(k, lv) for k in KINDS for lv in range(1, 6)]
    assert all(c.met for c in cells) and cells[0].ratio == pytest.approx(0.9)


@pytest.mark.parametrize(
    "casadi, share, met",
    [
        ((0.85, 0), 0.02, True),  # 0.85x, no fall, 2 % of the search
        ((0.8499, 0), 0.01, False),  # under 0.85x
        ((2.0, 1), 0.01, False),  # one fall
        ((0.9, 0), 0.0201, False),  # over 2 % of the search
        ((0.9, 0), None, False),  # no record of the calibration's share
    ],
)
def test_each_casadi_threshold(casadi, share, met):
    at = shares()
    if share is None:
        del at[("stairs_up", 2)]
    else:
        at[("stairs_up", 2)] = share
    cells = {(c.kind, c.level): c for c in check_casadi(gait_rows({("stairs_up", 2): casadi}), at)}
    assert cells[("stairs_up", 2)].met is met
    assert sum(c.met for c in cells.values()) == len(cells) - (not met)


def test_the_casadi_criterion_needs_both_rows():
    for name in (CASADI_ROW, TUNED_ROW):
        with pytest.raises(UnknownNameError, match=name):
            check_casadi([r for r in gait_rows() if r["controller"] != name], shares())


def write_gaits(directory, at):
    directory.mkdir()
    for (kind, level), share in at.items():
        (directory / f"{kind}_L{level}.yaml").write_text(f"name: g\nsource:\n  share_of_search: {share}\n")


def test_the_script_checks_the_casadi_gait_with_the_shares_of_its_files(tmp_path, capsys):
    path = tmp_path / "suite.json"
    path.write_text(json.dumps({"rows": gait_rows({("slopes", 4): (0.3, 0), ("bumps", 1): (1.1, 2)})}))
    gaits = tmp_path / "gaits"
    at = shares()
    at[("blocks", 5)] = 0.03
    write_gaits(gaits, at)
    script = load_script("training/suite_criteria.py")
    out = tmp_path / "criteria.json"
    assert script.main.__wrapped__([str(path), "--casadi", "--casadi-gaits", str(gaits), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "casadi: 22 of 25 cells met" in text
    assert "| slopes | 4 | 0.300 m/s | 0.30x | 0/20 | 1.00% | no |" in text
    assert "| blocks | 5 | 0.900 m/s | 0.90x | 0/20 | 3.00% | no |" in text
    cells = json.loads(out.read_text())["casadi"]
    assert [(c["kind"], c["level"]) for c in cells if not c["met"]] == [("bumps", 1), ("blocks", 5), ("slopes", 4)]
    # a kind and level without a gait file: not met, its share null in the JSON
    (gaits / "stairs_up_L2.yaml").unlink()
    assert script.main.__wrapped__([str(path), "--casadi", "--casadi-gaits", str(gaits), "--json", str(out)]) == 0
    cell = next(c for c in json.loads(out.read_text())["casadi"] if (c["kind"], c["level"]) == ("stairs_up", 2))
    assert cell["share"] is None and not cell["met"]
    assert "casadi: 21 of 25 cells met" in capsys.readouterr().out


def test_the_script_refuses_bad_casadi_input(tmp_path, capsys):
    path = tmp_path / "suite.json"
    path.write_text(json.dumps({"rows": gait_rows()}))
    gaits = tmp_path / "gaits"
    write_gaits(gaits, shares())
    script = load_script("training/suite_criteria.py")
    casadi = [str(path), "--casadi", "--casadi-gaits", str(gaits)]
    assert script.main(casadi) == 0
    capsys.readouterr()
    assert script.main([str(path)]) == 2  # neither --controller nor --casadi
    assert "nothing to check" in capsys.readouterr().err
    assert script.main([str(path), "--casadi", "--casadi-gaits", str(tmp_path / "none")]) == 2
    assert "no CasADi gait files" in capsys.readouterr().err
    path.write_text(json.dumps({"rows": [{k: v for k, v in r.items() if k != "speed_mean"} for r in gait_rows()]}))
    assert script.main(casadi) == 2
    assert "a row has no 'speed_mean'" in capsys.readouterr().err
    path.write_text(json.dumps({"rows": [1, 2]}))
    assert script.main(casadi) == 2
    assert "not a list of mappings" in capsys.readouterr().err
    path.write_text(json.dumps({"rows": gait_rows()}))
    (gaits / "bumps_L1.yaml").write_text("name: g\n")  # a gait file without its share
    assert script.main(casadi) == 2
    assert "bumps_L1.yaml: not a CasADi gait file with source.share_of_search" in capsys.readouterr().err
