"""Run records: what a training run writes beside its checkpoints.

runs/<name>/
    config.yaml          resolved TrainConfig (environment included)
    command.txt          the command line
    versions.json        Python, package and MuJoCo versions
    sessions.jsonl       append-only log of the sessions (processes) that worked on the run: a start
                         record, a heartbeat every HEARTBEAT_S seconds, an end record (see SessionLog)
    learning_curve.csv, learning_curve.png
    timing.json          wall-clock time actually spent (every session's, redone work included),
                         environment steps, the sessions, the learning curve rows

The learning curve and the timing also travel inside every checkpoint (``run_state.json``, see
:mod:`quadctl.training.checkpoints`), so a kill after a checkpoint loses none of the rows it holds.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import os
import platform
import sys
import threading
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from quadctl.fileio import atomic_path, write_text_atomic

#: Packages whose versions a run records.
RECORDED_PACKAGES: tuple[str, ...] = (
    "quadctl",
    "mujoco",
    "pin",
    "osqp",
    "qpsolvers",
    "casadi",
    "gymnasium",
    "stable-baselines3",
    "torch",
    "numpy",
)
SESSIONS_FILE = "sessions.jsonl"
#: Seconds between two heartbeats of a session: a SIGKILL loses at most this much of its wall time.
HEARTBEAT_S = 0.25


def package_versions() -> dict[str, str]:
    """Python, platform and the versions of :data:`RECORDED_PACKAGES`."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in RECORDED_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def command_line() -> str:
    """The running command, as ``python <args>``."""
    return " ".join([Path(sys.executable).name, *sys.argv])


def process_started_at() -> float | None:
    """Wall-clock time (``time.time()``) this process started, from the kernel's record of it
    (Linux: ``/proc/self/stat`` against ``CLOCK_BOOTTIME``, 10 ms resolution); None elsewhere.

    A command-line run counts its session from here, so the imports and the set-up before
    :func:`~quadctl.training.loop.train` count as time spent too."""
    try:
        with open("/proc/self/stat") as fh:
            fields_after_name = fh.read().rsplit(")", 1)[1].split()
        start_ticks = int(fields_after_name[19])  # field 22, starttime [clock ticks after boot]
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError, AttributeError):
        return None
    return time.time() - age if 0.0 <= age < 86_400.0 else None


@dataclass
class CurveRow:
    """One learning-curve row, written at the end of every PPO rollout.

    Attributes:
        step: environment steps so far. wall_s: wall-clock seconds spent on the run so far (every
            session's, work redone after a kill included).
        episodes: training episodes in the averaging window (SB3's last 100).
        ep_reward_mean: their mean reward. ep_length_s_mean: their mean length [s simulated].
        eval_distance_mean, eval_speed_mean, eval_falls: the validation evaluation at this row
            (NaN when none ran) [m], [m/s], [count], of the weights updated on this row's rollout
            (what a checkpoint of this step holds).
    """

    step: int
    wall_s: float
    episodes: int
    ep_reward_mean: float
    ep_length_s_mean: float
    eval_distance_mean: float = float("nan")
    eval_speed_mean: float = float("nan")
    eval_falls: float = float("nan")


@dataclass
class RunState:
    """Bookkeeping carried across a resume: the wall time the earlier sessions spent [s] and the
    learning-curve rows (restored from the checkpoint resumed from)."""

    wall_s_before: float = 0.0
    curve: list[dict] = field(default_factory=list)


class SessionSummary(NamedTuple):
    """One session (process) of a run, from the session log.

    Attributes:
        session: its number (1, 2, ...).
        started_at, last_seen: wall-clock times of its start and its last record [s since the epoch].
        start_step: environment steps of the state it started from (the checkpoint resumed from).
        last_step: the most environment steps it recorded.
        resumed_from: the checkpoint's name, or None.
        complete: it finished the run (wrote the end record with ``complete``).
    """

    session: int
    started_at: float
    last_seen: float
    start_step: int
    last_step: int
    resumed_from: str | None
    complete: bool

    @property
    def wall_s(self) -> float:
        """Wall time it spent [s] (to its last record: a kill loses at most one heartbeat)."""
        return max(self.last_seen - self.started_at, 0.0)


def read_sessions(run_dir: Path) -> list[SessionSummary]:
    """The sessions of ``run_dir``'s session log, in order; [] when there is none. A line that
    does not parse (the last one, cut by a kill mid-write) is skipped."""
    path = Path(run_dir) / SESSIONS_FILE
    if not path.is_file():
        return []
    by_session: dict[int, dict[str, Any]] = {}
    for line in path.read_text(errors="replace").splitlines():
        try:
            rec = json.loads(line)
            k = int(rec["session"])
            t = float(rec["t"])
            step = int(rec["step"])
        except (ValueError, KeyError, TypeError):
            continue
        s = by_session.setdefault(
            k,
            {"started_at": t, "last_seen": t, "start_step": step, "last_step": step, "resumed_from": None},
        )
        if rec.get("event") == "start":
            s.update(started_at=t, start_step=step, resumed_from=rec.get("resumed_from"))
        s.setdefault("complete", False)
        s["last_seen"] = max(s["last_seen"], t)
        s["last_step"] = max(s["last_step"], step)
        if rec.get("event") == "end" and rec.get("complete"):
            s["complete"] = True
    return [SessionSummary(k, **by_session[k]) for k in sorted(by_session)]


def sessions_summary(sessions: list[SessionSummary]) -> dict[str, Any]:
    """For ``timing.json``: the wall time of every session summed, the environment steps redone
    (each session's last step beyond the step the next one resumed from), and the sessions."""
    redone = sum(max(a.last_step - b.start_step, 0) for a, b in itertools.pairwise(sessions))
    return {
        "wall_clock_s": sum(s.wall_s for s in sessions),
        "redone_env_steps": int(redone),
        "sessions": [
            {
                "session": s.session,
                "wall_s": s.wall_s,
                "start_step": s.start_step,
                "last_step": s.last_step,
                "resumed_from": s.resumed_from,
                "complete": s.complete,
            }
            for s in sessions
        ],
    }


class SessionLog:
    """This session's records in the run's append-only ``sessions.jsonl``: one start record, a
    heartbeat every :data:`HEARTBEAT_S` seconds (from a daemon thread, so a long PPO update or
    evaluation is counted too), one end record. A SIGKILL cannot lose what was written before it
    (each record is flushed to the kernel at once), so the wall time of a killed session is known
    to within one heartbeat, and the work it did after its last checkpoint (which the next session
    redoes) counts as time spent.

    Args:
        run_dir: the run directory.
        started_at: wall-clock time the session started (``time.time()``).
        start_step: environment steps of the state it starts from.
        resumed_from: the checkpoint it resumed from (its name), or None.
        extra: more fields for the start record (skipped checkpoints, ...).
    """

    def __init__(
        self,
        run_dir: Path,
        started_at: float,
        start_step: int,
        resumed_from: str | None = None,
        extra: dict[str, Any] | None = None,
    ) -> None:
        self.path = Path(run_dir) / SESSIONS_FILE
        previous = read_sessions(run_dir)
        self.session = previous[-1].session + 1 if previous else 1
        self.started_at = float(started_at)
        self.step = int(start_step)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        if self.path.is_file() and self.path.stat().st_size > 0:
            with open(self.path, "rb") as fh:
                fh.seek(-1, os.SEEK_END)
                cut = fh.read(1) != b"\n"  # a record cut by a kill mid-write: end it first
        else:
            cut = False
        self._fh = open(self.path, "a", encoding="utf-8")  # closed by close()
        if cut:
            self._fh.write("\n")
        start = {"session": self.session, "event": "start", "t": self.started_at, "step": self.step}
        start.update(resumed_from=resumed_from, pid=os.getpid(), **(extra or {}))
        self._write(start)
        self._thread = threading.Thread(target=self._beat, name="quadctl-session-heartbeat", daemon=True)
        self._thread.start()

    def _write(self, record: dict[str, Any]) -> None:
        with self._lock:
            if not self._fh.closed:
                self._fh.write(json.dumps(record) + "\n")
                self._fh.flush()

    def _beat(self) -> None:
        while not self._stop.wait(HEARTBEAT_S):
            self._write({"session": self.session, "t": time.time(), "step": self.step})

    def progress(self, step: int) -> None:
        """The environment steps reached so far (the next heartbeat records them)."""
        self.step = int(step)

    def wall_s(self) -> float:
        """Wall time of this session so far [s]."""
        return time.time() - self.started_at

    def close(self, complete: bool = False) -> None:
        """Stop the heartbeat and write the end record (``complete``: the run finished)."""
        self._stop.set()
        self._thread.join()
        end = {"session": self.session, "event": "end", "t": time.time(), "step": self.step, "complete": complete}
        self._write(end)
        with self._lock:
            self._fh.close()


def write_curve(run_dir: Path, rows: list[dict]) -> None:
    """``learning_curve.csv`` of the rows."""
    if not rows:
        return
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0].keys()), lineterminator="\r\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text_atomic(Path(run_dir) / "learning_curve.csv", buf.getvalue())


def plot_curve(run_dir: Path, rows: list[dict]) -> None:
    """``learning_curve.png``: training reward, episode length, validation evaluation."""
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["step"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    axes[0].plot(steps, [r["ep_reward_mean"] for r in rows])
    axes[0].set_title("training episode reward (mean of last 100)")
    axes[1].plot(steps, [r["ep_length_s_mean"] for r in rows])
    axes[1].set_title("training episode length [s simulated]")
    ev = [(r["step"], r["eval_distance_mean"], r["eval_falls"]) for r in rows if np.isfinite(r["eval_distance_mean"])]
    if ev:
        axes[2].plot([e[0] for e in ev], [e[1] for e in ev], "o-", label="distance [m]")
        axes[2].plot([e[0] for e in ev], [e[2] for e in ev], "x--", label="falls")
        axes[2].legend()
    axes[2].set_title("validation terrain evaluation")
    for ax in axes:
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_path(Path(run_dir) / "learning_curve.png") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
