"""The command-line tools: a user error is one line on stderr and exit status 2 (a traceback only
with --debug), every option has help text, and argument values are checked at the door."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest
import yaml
from conftest import REPO_ROOT, load_script

from quadctl.cli import (
    ArgumentParser,
    command,
    nonnegative_float,
    output_path,
    path_or_none,
    plain_name,
    positive_float,
    positive_int,
    run_cli,
)
from quadctl.errors import ConfigFileError, UsageError
from quadctl.training import TrainConfig

TOOLS = sorted(
    p.relative_to(REPO_ROOT).as_posix()
    for d in ("training", "examples", "benchmarks")
    for p in (REPO_ROOT / d).glob("*.py")
    if p.name != "__init__.py"
)


def _tool(path: str):
    return load_script(path)


@pytest.mark.parametrize("path", TOOLS)
def test_every_tool_documents_every_option_and_reports_errors_as_one_line(path, capsys):
    main = _tool(path).main
    assert callable(getattr(main, "__wrapped__", None)), f"{path}: main is not decorated with quadctl.cli.command"
    with pytest.raises(SystemExit) as info:  # quadctl.cli.ArgumentParser refuses an option without help text
        main(["--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert "--debug" in text and "on an error, show its traceback" in text
    assert main(["--no-such-option"]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    tool = path.split("/")[1]
    assert line.startswith(f"{tool}: error: ") and line.endswith(f"(see {tool} --help)")  # unknown or missing


@pytest.fixture
def finished_run(tmp_path):
    """What train_ppo.py needs to see a finished run (nothing is trained: it refuses first)."""
    run = tmp_path / "done"
    run.mkdir()
    (run / "config.yaml").write_text(yaml.safe_dump(TrainConfig(total_timesteps=2048).to_dict()))
    (run / "timing.json").write_text(json.dumps({"complete": True, "env_steps": 2048, "wall_clock_s": 1.0}))
    return run


def _probes(tmp_path, finished_run):
    """(tool, arguments, what the one line must say) for the user errors of the issue."""
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)))
    broken = tmp_path / "broken.yaml"
    broken.write_text("gait: {step_height: [0.05\n")
    null = tmp_path / "null.yaml"
    null.write_text("name: x\ngait: null\n")
    return [
        ("training/evaluate.py", ["--trials", "0"], "argument --trials: '0' is invalid; allowed: an integer >= 1"),
        (
            "training/evaluate.py",
            ["--seconds", "nan"],
            "argument --seconds: 'nan' is invalid; allowed: a finite number > 0",
        ),
        (
            "training/evaluate.py",
            ["--residual-model", "policies/residual_wlk"],
            "argument --residual-model: 'policies/residual_wlk': no such file or directory; allowed: an existing "
            "path or 'none'",
        ),
        (
            "training/evaluate.py",
            ["--level", "9"],
            "argument --level: invalid choice: 9 (choose from 0, 1, 2, 3, 4, 5)",
        ),
        ("training/evaluate.py", ["--gait", str(broken)], f"{broken}: YAML syntax error at line 2, column 1"),
        (
            "training/evaluate.py",
            ["--half-width", "-2"],
            "argument --half-width: '-2' is invalid; allowed: a finite number > 0",
        ),
        ("training/select_checkpoint.py", ["runs/x", "--trials", "0"], "argument --trials: '0' is invalid"),
        ("training/select_checkpoint.py", [str(tmp_path / "nope")], f"{tmp_path / 'nope'}: no such run or policy"),
        ("training/train_ppo.py", ["--resume", "runs/nope"], "--resume runs/nope: no such run directory; allowed: a "),
        ("training/train_ppo.py", ["--extend", "100"], "--extend needs --resume RUN_DIR"),
        ("training/train_ppo.py", ["--config", "quik"], "unknown training preset 'quik'; valid: adaptive, "),
        ("training/train_ppo.py", ["--config", str(tmp_path)], f"{tmp_path}: is a directory, not a file; allowed: "),
        ("training/train_ppo.py", ["--steps", "-5"], "argument --steps: '-5' is invalid; allowed: an integer >= 1"),
        (
            "training/train_ppo.py",
            ["--resume", str(finished_run), "--no-progress"],
            f"run {finished_run} is complete (2048 environment steps of a 2048-step budget; final_model.zip "
            "written); resuming it would retrain and overwrite it. Allowed: extend its budget",
        ),
        ("training/train_ppo.py", ["--resume", str(finished_run), "--seed", "3"], "--seed cannot change it"),
        (
            "training/train_ppo.py",
            ["--resume", str(finished_run), "--config", "quick", "--runs-dir", "elsewhere"],
            "--config, --runs-dir cannot change it",
        ),
        ("examples/walk_baseline.py", ["--gait", str(tmp_path)], f"{tmp_path}: is a directory, not a file"),
        ("examples/walk_baseline.py", ["--gait", str(binary)], f"{binary}: not UTF-8 text (byte 128 is 0x80)"),
        ("examples/walk_baseline.py", ["--gait", str(null)], f"{null}: 'gait' is null; allowed: 'gait': a mapping"),
        ("examples/walk_baseline.py", ["--gait", str(tmp_path / "no.yaml")], f"{tmp_path / 'no.yaml'}: no such file"),
        ("examples/walk_baseline.py", ["--trials", "1.5"], "argument --trials: '1.5' is invalid; allowed: an integer"),
        ("examples/tune_gait.py", ["--speed", "-1"], "argument --speed: '-1' is invalid; allowed: a finite number > 0"),
        ("examples/gait_patterns.py", ["--variants", "walk=x"], "--variants: cycle time 'x' in 'walk=x' is not a"),
        ("examples/gait_patterns.py", ["--variants", "walk=0.01"], "GaitParams.cycle_time = 0.01 is invalid; allowed"),
        ("benchmarks/soak.py", ["--steps", "0"], "argument --steps: '0' is invalid; allowed: an integer >= 1"),
        (
            "benchmarks/bench.py",
            ["--sections", "gpu"],
            "unknown sections ['gpu']; valid: ik, env, training, suite, terrain, deploy",
        ),
    ]


def test_user_errors_print_one_line_naming_the_input_and_exit_2(tmp_path, finished_run, capsys, monkeypatch):
    monkeypatch.chdir(REPO_ROOT)  # relative default paths (policies/...) as from a checkout
    for path, args, expected in _probes(tmp_path, finished_run):
        rc = _tool(path).main(args)
        err = capsys.readouterr().err
        lines = err.splitlines()
        assert rc == 2, (path, args, err)
        assert len(lines) == 1 and "Traceback" not in err, (path, args, err)
        tool = path.split("/")[1]
        assert lines[0].startswith(f"{tool}: error: ") and expected in lines[0], (path, args, lines[0])


def test_debug_raises_the_error_with_its_traceback(tmp_path):
    walk = _tool("examples/walk_baseline.py").main
    with pytest.raises(ConfigFileError, match="no such file"):
        walk(["--gait", str(tmp_path / "no.yaml"), "--debug"])
    with pytest.raises(UsageError, match="argument --trials"):
        walk(["--trials", "0", "--debug"])


def test_a_bug_keeps_its_traceback():
    def broken(argv):
        return 1 // 0

    with pytest.raises(ZeroDivisionError):
        run_cli(broken, [])
    assert run_cli(lambda argv: 7, []) == 7


def test_a_tool_exits_2_with_one_line_at_the_shell(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(REPO_ROOT / "training" / "train_ppo.py"), "--resume", str(tmp_path / "nope")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        f"train_ppo.py: error: --resume {tmp_path / 'nope'}: no such run directory; allowed: a directory "
        "train_ppo.py wrote"
    ]


def test_argument_types_check_values_at_the_door(tmp_path):
    assert positive_int("3") == 3 and positive_float("0.5") == 0.5 and nonnegative_float("0") == 0.0
    for parse, text in (
        (positive_int, "0"),
        (positive_int, "1.5"),
        (positive_int, "true"),
        (positive_float, "0"),
        (positive_float, "inf"),
        (positive_float, "nan"),
        (nonnegative_float, "-1e-9"),
        (path_or_none, str(tmp_path / "nope")),
        (plain_name, "../x"),
        (plain_name, "a/b"),
        (plain_name, ".hidden"),
        (plain_name, "-x"),
        (plain_name, ""),
    ):
        with pytest.raises(argparse.ArgumentTypeError, match="allowed: "):
            parse(text)
    assert path_or_none("none") is None and path_or_none(str(tmp_path)) == tmp_path
    assert plain_name("curriculum_seed0") == "curriculum_seed0" and plain_name("run-1.2") == "run-1.2"


@pytest.mark.parametrize("tool", ["training/train_ppo.py", "training/distill.py", "examples/tune_gait.py"])
def test_a_name_that_would_be_a_path_is_refused(tool, capsys):
    """--name becomes runs/<name>/ or gaits/<name>.yaml: '../x' would write outside them."""
    assert load_script(tool).main(["--name", "../x"]) == 2
    err = capsys.readouterr().err.strip()
    assert "argument --name: '../x' is invalid; allowed: a plain name" in err and "\n" not in err


def test_an_option_without_help_text_is_refused():
    p = ArgumentParser(prog="tool")
    p.add_argument("positional")  # positionals name themselves in the usage line
    with pytest.raises(TypeError, match="option --quiet of tool has no help text"):
        p.add_argument("--quiet", action="store_true")

    @command
    def main(argv=None):
        ArgumentParser(prog="tool").parse_args(argv)
        return 0

    assert main([]) == 0 and main.__wrapped__([]) == 0


def test_an_output_path_that_cannot_be_written_is_refused_at_the_door(tmp_path):
    """Before a tool runs: not a directory, not under a file; a new file under new directories is
    fine (they are created when it is written)."""
    a_file = tmp_path / "f.txt"
    a_file.write_text("x")
    assert output_path(str(tmp_path / "new" / "dirs" / "out.json")) == tmp_path / "new" / "dirs" / "out.json"
    assert output_path(str(a_file)) == a_file  # an existing file is overwritten
    with pytest.raises(argparse.ArgumentTypeError, match=r"is a directory; allowed: a file path"):
        output_path(str(tmp_path))
    with pytest.raises(argparse.ArgumentTypeError, match=r"f\.txt is a file, not a directory; allowed: "):
        output_path(str(a_file / "out.json"))


def test_an_output_option_is_checked_before_the_work(tmp_path, capsys):
    """evaluate.py with --json naming a directory: one line, status 2, and no trial run."""
    evaluate = load_script("training/evaluate.py")
    assert evaluate.main(["--trials", "1", "--seconds", "0.5", "--json", str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert "argument --json" in err and "is a directory" in err and "trials" not in out


def test_a_write_that_fails_names_the_target_not_its_temporary_file(tmp_path):
    import errno

    from quadctl.fileio import atomic_path

    target = tmp_path / "out.json"
    with pytest.raises(OSError) as info, atomic_path(target) as tmp:
        tmp.write_text("partial")
        raise OSError(errno.ENOSPC, "No space left on device")
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(target)
    assert not target.exists() and not tmp.exists()
    (tmp_path / "d.json").mkdir()
    with pytest.raises(IsADirectoryError) as info, atomic_path(tmp_path / "d.json") as tmp:
        tmp.write_text("{}")
    assert info.value.filename == str(tmp_path / "d.json") and not tmp.exists()
