"""Pick a run's checkpoint on validation terrain, by a rule fixed before any test trial is seen.

    python training/select_checkpoint.py runs/adaptive_gait
    python training/select_checkpoint.py runs/adaptive_gait --export policies/adaptive_gait

Every complete checkpoint (every file SHA-256 verified against its ``meta.json``) is evaluated
from its pickle-free ``policy/`` directory on ``--trials`` validation terrains (validation seeds
from ``--seed-start``, default 10000: never trained on, and disjoint from the test seeds that
``training/evaluate.py`` uses; see quadctl.splits), ``--seconds`` simulated seconds each, with
perturbed starts; a run trained under a curriculum, on each of its kinds at the middle level (the
falls summed, the distance averaged over the kinds). The trials run in the run's own environment,
its training randomisation included. The rule: fewest falls, then the largest mean distance.
``--corner`` (a randomised run): the same trials are also run at the hard corner of the training
randomisation (``Randomization.hardest``: lowest friction, servo gain and torque limit, highest
masses, latency and push speed, all at once), and the rule becomes fewest falls in both sets, then
the largest mean distance at the corner: for a policy meant for a robot, what it keeps at the worst
of what it was trained for, rather than its top speed. A policy trained with
velocity commands (``env.commands`` set) is ranked by how it follows them instead: a grid of
3 x 3 x 3 commands over its command box (quadctl.command_tracking), each held for ``--seconds`` on
a validation terrain of its training kind and level (the grid's commands cycle over the
``--trials`` validation seeds), and the zero command for 10 s on each of the first ``STAND_TRIALS``
of those terrains; the rule: fewest falls (grid and zero-command trials), then the checkpoints
whose trunk ended within the standing target (5 cm of where it was reset, after 10 s) in every
zero-command trial, then the lowest tracking score (windowed RMS errors in units of their targets,
0.1 m/s and 0.2 rad/s, summed). The standing condition was added after the shipped command
policy's selection, which ranked by tracking alone and picked a checkpoint that drifted 5.4 cm on
test; ranked again by this rule that run keeps the same checkpoint (none of its checkpoints without
a fall stands within 5 cm on validation terrain, so tracking decides). PPO's last iterate is
not its best policy (the learning curve of the shipped run went from 0 to 2 falls in 4 validation
trials over its last 100k steps), so the final model is one candidate among the checkpoints rather
than the answer by default.

Writes ``RUN/selection.json`` (every checkpoint's row and the choice). ``--export DIR`` writes the
chosen checkpoint's pickle-free policy to ``DIR/policy/`` and, for SB3 users, copies its SB3 files
to ``DIR/final_model.zip`` and ``DIR/vec_normalize.pkl``, with ``DIR/selection.json`` and the run's
records beside them; the exported ``command.txt`` holds the training command and then this one.
``--reuse`` takes the rows of an existing ``RUN/selection.json`` (same seeds and trial length and,
for a command run or ``--corner``, the same rule) instead of evaluating those checkpoints again;
checkpoints the record does not hold (a run resumed or extended since) are evaluated.

``--confirm K`` (the distance rule, or ``--corner``'s): the best of many checkpoints on one set of
trials is partly the luckiest one, since falls in 20 trials are few and noisy. So the K best by the
rule walk again on ``--trials`` fresh validation terrains (the seeds after the first set's, reset
seeds after its reset seeds), and the same rule on those trials alone picks among them. The first
set's rows stay in ``rows``, ``chosen`` is the checkpoint the confirmation picked (its first-set
row), and ``confirmation`` holds the shortlist's new rows, its seeds and its pick. The confirmation
always runs again (``--reuse`` reuses the first set only).

Checkpoints written before the pickle-free format have no ``policy/``: ``--trust-pickle`` converts
their SB3 files (into a temporary directory; the checkpoints stay as they are), which unpickles
them, i.e. executes any code they hold: only for runs you made yourself.
"""

from __future__ import annotations

import json
import shlex
import tempfile
from pathlib import Path

from quadctl.cli import (
    ArgumentParser,
    add_ray_argument,
    add_workers_argument,
    command,
    nonnegative_int,
    positive_float,
    positive_int,
)
from quadctl.command_tracking import (
    STAND_SECONDS,
    TARGET_STAND_DISPLACEMENT,
    command_grid,
    summarise_tracking,
    track_command,
    tracking_score,
    zero_command_trials,
)
from quadctl.envs import make_env
from quadctl.envs.command_walk import command_terrain
from quadctl.envs.config import EnvConfig
from quadctl.errors import CheckpointError
from quadctl.fileio import copy_atomic, write_json_atomic
from quadctl.parallel import make_executor
from quadctl.policy_format import POLICY_DIR, is_policy_dir, read_policy_dir, write_policy_dir
from quadctl.splits import SPLITS, check_split
from quadctl.training import command_line, list_checkpoints, load_policy, read_run_config, verify_checkpoint
from quadctl.training.fanout import validation_rows
from quadctl.training.policies import CONFIG_FILE, MODEL_FILE, NORMALIZE_FILE, check_policy_env, export_policy

RUN_RECORDS = (CONFIG_FILE, "command.txt", "versions.json", "timing.json", "learning_curve.csv", "learning_curve.png")
#: Reset seeds of the validation trials: trial i starts from reset seed RESET_SEED_START + i.
RESET_SEED_START = 5000
#: The command grid (vx, vy, yaw rate) a command policy's checkpoints are ranked on.
TRACKING_GRID = (3, 3, 3)
#: Simulated seconds of each tracking trial before its errors count [s], and their window [s].
TRACKING_SETTLE, TRACKING_WINDOW = 1.0, 0.5
#: Zero-command trials per command-policy checkpoint, from reset seeds STAND_SEED_START + i.
STAND_TRIALS = 10
STAND_SEED_START = 6000
#: The rule a command run's selection.json records (``--reuse`` takes only rows ranked by it).
TRACKING_RULE = (
    f"command grid {'x'.join(map(str, TRACKING_GRID))} and {STAND_TRIALS} zero-command trials of "
    f"{STAND_SECONDS:g} s: fewest falls, then trunk ending within {TARGET_STAND_DISPLACEMENT * 100:g} cm of its "
    "reset position in every zero-command trial, then lowest tracking score, then later step"
)


#: The rule a selection.json records: the default one, and ``--corner``'s.
DISTANCE_RULE = "fewest falls, then largest mean distance, then later step"
CORNER_RULE = (
    "fewest falls under the training randomisation and at its hard corner together, then largest mean "
    "distance at the corner, then later step"
)


def distance_key(r: dict) -> tuple:
    """The selection rule as a sort key (smallest first): fewest falls, then the largest mean
    distance, then the later step."""
    return (r["falls"], -r["distance_mean"], -r["step"])


def corner_key(r: dict) -> tuple:
    """``--corner``'s rule as a sort key: fewest falls in both trial sets, then the largest mean
    distance at the hard corner of the training randomisation, then the later step."""
    return (r["falls"] + r["corner"]["falls"], -r["corner"]["distance_mean"], -r["step"])


def choose(rows: list[dict]) -> dict:
    """The selection rule: fewest falls, then the largest mean distance, then the later step."""
    return min(rows, key=distance_key)


def choose_corner(rows: list[dict]) -> dict:
    """``--corner``'s rule: fewest falls in both trial sets, then the largest mean distance at the
    hard corner of the training randomisation, then the later step."""
    return min(rows, key=corner_key)


def choose_tracking(rows: list[dict]) -> dict:
    """The rule for command policies: fewest falls (grid and zero-command trials), then standing
    within the target in every zero-command trial, then the lowest tracking score, then the later step."""
    return min(
        rows,
        key=lambda r: (
            r["falls"] + r["stand_falls"],
            not r["stand_displacement_max"] < TARGET_STAND_DISPLACEMENT,
            r["tracking_score"],
            -r["step"],
        ),
    )


def tracking_row(env_config: EnvConfig, home: Path, seeds: list[int], seconds: float) -> dict:
    """A command policy's tracking summary on the grid (without its per-command rows), its score,
    and its zero-command trials' falls and largest trunk displacement [m]."""
    trained = load_policy(home)
    commands = command_grid(env_config.commands.ranges, TRACKING_GRID)
    terrain_seeds = [seeds[i % len(seeds)] for i in range(len(commands))]
    config = env_config.replace(
        terrain=command_terrain(env_config.terrain.level, tuple(seeds), kind=env_config.terrain.kind),
        episode_seconds=seconds + 1.0,
        randomization=None,
    )
    env = make_env(config)
    try:
        trials = [
            track_command(
                env,
                trained.policy,
                c,
                seconds,
                TRACKING_SETTLE,
                TRACKING_WINDOW,
                RESET_SEED_START + i,
                seed,
            )
            for i, (c, seed) in enumerate(zip(commands, terrain_seeds, strict=True))
        ]
    finally:
        env.close()
    env = make_env(config.replace(episode_seconds=STAND_SECONDS + 1.0))
    try:
        still = zero_command_trials(
            env,
            trained.policy,
            STAND_SECONDS,
            TRACKING_SETTLE,
            TRACKING_WINDOW,
            range(STAND_SEED_START, STAND_SEED_START + STAND_TRIALS),
            [seeds[i % len(seeds)] for i in range(STAND_TRIALS)],
        )
    finally:
        env.close()
    summary = summarise_tracking(trials)
    del summary["per_command"]
    stand = summarise_tracking(still)
    return {
        **summary,
        "tracking_score": tracking_score(summary),
        "stand_falls": stand["falls"],
        "stand_displacement_max": stand["max_displacement"],
    }


def print_row(row: dict) -> None:
    """One line of a checkpoint's distance row."""
    at_corner = (
        f"; corner {row['corner']['distance_mean']:6.2f} m, falls {row['corner']['falls']}" if "corner" in row else ""
    )
    print(
        f"{row['checkpoint']}: distance {row['distance_mean']:6.2f} +- {row['distance_std']:5.2f} m, "
        f"min {row['distance_min']:6.2f}, falls {row['falls']}/{row['trials']}, "
        f"left the terrain {row['left_terrain']}/{row['trials']}{at_corner}",
        flush=True,
    )


def policy_home(checkpoint: Path, converted: Path, trust_pickle: bool) -> Path:
    """A directory holding the checkpoint's pickle-free ``policy/``: the checkpoint itself, or (for a
    checkpoint written before the format, with ``trust_pickle``) ``converted/<name>`` holding the
    conversion of its SB3 files. :class:`CheckpointError` when neither applies."""
    if is_policy_dir(checkpoint / POLICY_DIR):
        return checkpoint
    home = converted / checkpoint.name
    if not is_policy_dir(home / POLICY_DIR):
        if not trust_pickle:
            raise CheckpointError(
                checkpoint / POLICY_DIR,
                "missing (written before the pickle-free format); --trust-pickle converts the checkpoint's SB3 "
                "files, which executes any code they hold: only for runs you made",
            )
        export_policy(checkpoint / "model.zip", home / POLICY_DIR, trust=True)
    return home


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("run_dir", type=Path, help="the training run directory")
    p.add_argument("--trials", type=positive_int, default=20, help="validation trials per checkpoint")
    p.add_argument("--seconds", type=positive_float, default=17.0, help="simulated seconds per trial")
    p.add_argument(
        "--seed-start",
        type=nonnegative_int,
        default=SPLITS["validation"].start,
        help="first validation terrain seed (validation seeds only, see quadctl.splits)",
    )
    p.add_argument("--min-step", type=nonnegative_int, default=0, help="ignore checkpoints before this step")
    p.add_argument("--export", type=Path, help="copy the chosen policy and the run's records here")
    p.add_argument(
        "--reuse", action="store_true", help="take the rows of an existing RUN/selection.json (same settings)"
    )
    p.add_argument(
        "--corner",
        action="store_true",
        help="for a randomised run: also validate at the hard corner of its randomisation "
        "(Randomization.hardest) and rank by it (fewest falls in both, then distance at the corner)",
    )
    p.add_argument(
        "--confirm",
        type=nonnegative_int,
        default=0,
        metavar="K",
        help="re-run the K best checkpoints by the rule on --trials fresh validation terrains (the next "
        "seeds) and choose among them by the same rule on those trials alone (0: off)",
    )
    p.add_argument(
        "--trust-pickle",
        action="store_true",
        help="convert checkpoints that have no policy/ from their SB3 pickles (executes code from them: "
        "only for runs you made)",
    )
    add_ray_argument(p, "the checkpoints' trials")
    add_workers_argument(p, "the checkpoints' trials")
    args = p.parse_args(argv)

    config = read_run_config(args.run_dir)
    tracking = config.env.commands is not None
    if args.corner and (config.env.randomization is None or tracking or config.env.terrain.curriculum is not None):
        p.error("--corner needs a run trained under randomisation, without commands or a curriculum")
    if args.confirm and tracking:
        p.error("--confirm applies to the distance rule (and --corner's), not to a command run")
    rule = TRACKING_RULE if tracking else CORNER_RULE if args.corner else DISTANCE_RULE
    seeds = list(range(args.seed_start, args.seed_start + args.trials))
    check_split("select_checkpoint.py", "--seed-start", seeds, "validation")
    # The confirmation's terrains and reset seeds follow the first set's.
    confirm_seeds = list(range(seeds[-1] + 1, seeds[-1] + 1 + args.trials)) if args.confirm else []
    check_split("select_checkpoint.py", "--confirm", confirm_seeds, "validation")
    executor = None  # started when trials run (a Ray instance only then)
    corner = config.env.randomization.hardest() if args.corner else None
    ckpts = list_checkpoints(args.run_dir)
    previous = args.run_dir / "selection.json"
    if args.reuse and previous.is_file():
        record = json.loads(previous.read_text())
        same = (record["validation_terrain_seeds"], record["seconds"]) == (seeds, args.seconds)
        if not same:
            p.error(f"{previous} was made with other validation seeds or trial length; run without --reuse")
        if record["rule"] != rule and (tracking or args.corner):
            p.error(f"{previous} was ranked by another rule ({record['rule']!r}); run without --reuse")
        rows = [r for r in record["rows"] if r["step"] >= args.min_step]
        for r in rows:
            verify_checkpoint(args.run_dir / "checkpoints" / r["checkpoint"])
        # Checkpoints written since the record (a resumed or extended run) walk the same trials.
        known = {r["checkpoint"] for r in record["rows"]}
        ckpts = [c for c in ckpts if c.name not in known]
    else:
        rows = []
    steps = {c: int(verify_checkpoint(c)["step"]) for c in ckpts}
    todo = [c for c in ckpts if steps[c] >= args.min_step]
    converted_dir = tempfile.TemporaryDirectory(prefix="select_checkpoint_")  # removed on exit
    converted = Path(converted_dir.name)
    # The directories holding each checkpoint's policy/: its own, or a conversion of its pickles.
    sources = [policy_home(c, converted, args.trust_pickle) for c in todo]
    for source in sources:  # the run's config.yaml must fit every checkpoint's network
        data = read_policy_dir(source / POLICY_DIR)
        check_policy_env(data, config.env, args.run_dir / CONFIG_FILE, source / POLICY_DIR)
    if todo and tracking:
        for ckpt, source in zip(todo, sources, strict=True):
            row = tracking_row(config.env, source, seeds, args.seconds)
            rows.append({"checkpoint": ckpt.name, "step": steps[ckpt], **row})
            print(
                f"{ckpt.name}: RMS (vx, vy) {row['rms_velocity_error']:.3f} m/s, yaw rate "
                f"{row['rms_yaw_rate_error']:.3f} rad/s, score {row['tracking_score']:.2f}, "
                f"falls {row['falls']}/{row['trials']}; zero command: trunk moved at most "
                f"{row['stand_displacement_max'] * 100:.1f} cm, falls {row['stand_falls']}/{STAND_TRIALS}",
                flush=True,
            )
    elif todo:
        executor = make_executor(args.ray, args.workers)
        found = validation_rows(config.env, sources, seeds, RESET_SEED_START, args.seconds, executor, corner)
        for ckpt, row in zip(todo, found, strict=True):
            rows.append({"checkpoint": ckpt.name, "step": steps[ckpt], **row})
            print_row(rows[-1])
    if not rows:
        raise CheckpointError(
            args.run_dir / "checkpoints",
            f"no complete checkpoint at or after step {args.min_step} to select from; allowed: a run directory "
            "with a complete checkpoint (checkpoints/step_<N>/) at or after --min-step",
        )
    best = choose_tracking(rows) if tracking else choose_corner(rows) if args.corner else choose(rows)
    record = {
        "rule": rule,
        "validation_terrain_seeds": seeds,
        "seconds": args.seconds,
        "terrain_level": config.env.terrain.level,
        "validation_terrains": [label for label, _ in config.env.validation_envs(args.seconds, tuple(seeds))],
        "chosen": best,
        "rows": rows,
    }
    if args.confirm:
        # The best of many checkpoints on one set of trials is partly the luckiest (its falls in
        # 20 trials per kind are few and noisy): the shortlist walks fresh trials, which decide.
        key = corner_key if args.corner else distance_key
        shortlist = sorted(rows, key=key)[: args.confirm]
        homes = [
            policy_home(args.run_dir / "checkpoints" / r["checkpoint"], converted, args.trust_pickle) for r in shortlist
        ]
        print(
            f"confirmation: the {len(shortlist)} best on validation seeds {confirm_seeds[0]}-{confirm_seeds[-1]}",
            flush=True,
        )
        if executor is None:
            executor = make_executor(args.ray, args.workers)
        again = validation_rows(
            config.env, homes, confirm_seeds, RESET_SEED_START + args.trials, args.seconds, executor, corner
        )
        confirmed = []
        for first, row in zip(shortlist, again, strict=True):
            confirmed.append({"checkpoint": first["checkpoint"], "step": first["step"], **row})
            print_row(confirmed[-1])
        pick = min(confirmed, key=key)
        best = next(r for r in rows if r["checkpoint"] == pick["checkpoint"])
        record["chosen"] = best
        record["confirmation"] = {
            "rule": f"the {args.confirm} best by the rule, re-run on {args.trials} fresh validation terrains: "
            "the best of them by the same rule on those trials alone",
            "checkpoints": args.confirm,
            "validation_terrain_seeds": confirm_seeds,
            "reset_seed_start": RESET_SEED_START + args.trials,
            "chosen": pick,
            "rows": confirmed,
        }
    write_json_atomic(args.run_dir / "selection.json", record)
    if tracking:
        figure = (
            f"falls {best['falls']} + {best['stand_falls']} standing, zero command at most "
            f"{best['stand_displacement_max'] * 100:.1f} cm, score {best['tracking_score']:.2f}"
        )
    elif args.corner:
        figure = (
            f"falls {best['falls']} + {best['corner']['falls']} at the corner, distance "
            f"{best['distance_mean']:.2f} m, at the corner {best['corner']['distance_mean']:.2f} m"
        )
    else:
        figure = f"falls {best['falls']}, distance {best['distance_mean']:.2f} m"
        # Rows reused from a record written before the total was stored carry it per terrain only.
        left = best.get("left_terrain", sum(r["left_terrain"] for r in best.get("per_terrain", {}).values()))
        figure += f", left the terrain {left}/{best['trials']} (not counted by the rule)"
    print(f"chosen: {best['checkpoint']} ({figure})")
    if args.confirm:
        again = f"falls {pick['falls']}/{pick['trials']}, distance {pick['distance_mean']:.2f} m"
        print(f"  on the confirmation's trials: {again}")
    if args.export is not None:
        out = args.export
        src = args.run_dir / "checkpoints" / best["checkpoint"]
        home = policy_home(src, converted, args.trust_pickle)
        write_policy_dir(out / POLICY_DIR, read_policy_dir(home / POLICY_DIR))  # verified, then written
        copy_atomic(src / "model.zip", out / MODEL_FILE)
        copy_atomic(src / "vec_normalize.pkl", out / NORMALIZE_FILE)
        for name in RUN_RECORDS:
            if (args.run_dir / name).is_file():
                copy_atomic(args.run_dir / name, out / name)
        # The policy's command.txt: the training command, then this selection command.
        with open(out / "command.txt", "a") as fh:
            fh.write((command_line() if argv is None else shlex.join(["python", __file__, *argv])) + "\n")
        write_json_atomic(out / "selection.json", record)
        print(f"exported to {out}")
    converted_dir.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
