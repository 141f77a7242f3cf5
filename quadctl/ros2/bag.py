"""Recording the robot's ROS 2 topics into a bag, once per controller tick.

:class:`BagRecorder` writes a ROS 2 bag directory (``metadata.yaml`` plus one storage file) with
rosbags' ``Writer``: the type names, message definitions, type hashes and CDR bytes are those of
rosbags' ROS 2 Jazzy type store, so Foxglove opens the bag and ``ros2 bag play DIR`` replays it.
The topics are those of :mod:`quadctl.ros2.topics`; every stamp and every bag time is simulated
time, so replaying the recorded ``/clock`` drives ``use_sim_time`` nodes (play without
``--clock``, which would publish a second clock).

Use from an ``on_step(env)`` callback (an env exposes ``env.sim``, whose ``data.ctrl`` holds the
last joint targets, and ``env.commands``, the velocity command in force in an environment with
commands)::

    with BagRecorder("runs/walk_bag") as bag:
        run_trial(env, policy, on_step=bag.on_step)

or per controller tick, ``bag.record(sim, reading, q_target, command)``. :class:`TrialBags` keeps
one bag per trial under a directory, for the ``on_step(env, trial)`` hooks of
:func:`quadctl.evaluation.run_trials`: it is what the ``--bag DIR`` option of
``examples/walk_baseline.py``, ``examples/deploy_runner.py`` and ``training/evaluate.py`` records
with (through :func:`quadctl.ros2.trial_bags`).

Storage, chosen by measurement (``benchmarks/ros2_publish.py``: a 10 s baseline run on flat ground
at 50 Hz, 500 ticks, 7 topics every tick, 3500 messages; medians of 5 runs, two runs of it on this
project's 2-core machine):

============================= ======================= ==========
storage                       record() per tick [us]  bag [kB]
============================= ======================= ==========
MCAP                          120                     1414
MCAP, zstd chunks (default)   126                     474
sqlite3                       132                     1467
============================= ======================= ==========

MCAP writes faster than sqlite3 (by 9 %) and is the default storage of ROS 2 Jazzy and what
Foxglove opens natively; zstd chunk compression makes the bag three times smaller for 5 % more
time, and both Foxglove and rosbag2's MCAP plugin read it. A record() costs about 40 % of the
simulation's own time per tick (0.31 ms on flat ground); two thirds of it is rosbags' writer
(pure Python, about 13 us per message), the rest reading and encoding the state. Lower ``rates``
record less.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

import quadctl
from quadctl.errors import UnknownNameError
from quadctl.ros2 import topics
from quadctl.ros2.cdr import FrameEncoder
from quadctl.ros2.errors import RecordingError, Ros2DependencyError
from quadctl.ros2.messages import TYPESTORE, StateReader, VelocityCommand, as_command
from quadctl.ros2.topics import BAG_TOPICS, QOS_DEPTH, RateSchedule
from quadctl.sim import SensorReading, Simulation

try:
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise Ros2DependencyError("rosbags", "quadctl.ros2.bag") from exc

#: Storage backends by name.
STORAGES: dict[str, StoragePlugin] = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
#: rosbag2 metadata version written (that of ROS 2 Jazzy).
BAG_VERSION = 9

_UNSET = QosTime(0, 0)  # rmw's "default" duration: infinite deadline, lifespan and lease
#: The QoS profile stored for every topic: the one the bridge offers (ROS 2's default profile).
OFFERED_QOS = Qos(
    history=QosHistory.KEEP_LAST,
    depth=QOS_DEPTH,
    reliability=QosReliability.RELIABLE,
    durability=QosDurability.VOLATILE,
    deadline=_UNSET,
    lifespan=_UNSET,
    liveliness=QosLiveliness.AUTOMATIC,
    liveliness_lease_duration=_UNSET,
    avoid_ros_namespace_conventions=False,
)


def _checked_options(
    rates: Mapping[str, float] | None, storage: str, compress: bool | None
) -> tuple[RateSchedule, bool]:
    """The rate schedule and the compression of a recorder with these options.

    Raises:
        UnknownNameError: an unknown storage or topic name, or compression asked of sqlite3.
        ConfigError: a rate that is not a finite number > 0.
    """
    if storage not in STORAGES:
        raise UnknownNameError("bag storage", storage, STORAGES)
    if compress is None:
        compress = storage == "mcap"
    if compress and storage != "mcap":
        raise UnknownNameError("bag storage with compress=True", storage, ("mcap",))
    return RateSchedule([t.name for t in BAG_TOPICS], rates), bool(compress)


class BagRecorder:
    """Records the topics of :data:`quadctl.ros2.topics.BAG_TOPICS` into a new ROS 2 bag.

    The bag directory is created by the first :meth:`record` that reads the simulation's state,
    so a recorder that records nothing, or whose first record fails, leaves no directory.

    Args:
        path: the bag directory to create (it must not exist).
        rates: per-topic rates [Hz], by topic name (``{"/tf": 25.0}``); a topic not named is
            recorded at every :meth:`record` call, i.e. at the caller's rate (the 50 Hz controller
            tick when called from ``on_step``).
        storage: ``"mcap"`` (default) or ``"sqlite3"``.
        compress: compress MCAP chunks with zstd (a third of the size for about 5 % more write
            time; Foxglove and rosbag2's MCAP plugin read it); None (default): for MCAP, not for
            sqlite3, which cannot.

    Raises:
        RecordingError: ``path`` exists.
        UnknownNameError: an unknown storage or topic name.
        ConfigError: a rate that is not a finite number > 0.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        rates: Mapping[str, float] | None = None,
        storage: str = "mcap",
        compress: bool | None = None,
    ) -> None:
        schedule, compress = _checked_options(rates, storage, compress)
        self.path = Path(path)
        if self.path.exists():
            raise RecordingError(self.path, "exists already; a recorder only creates new bags")
        self.schedule = schedule
        self._encoder = FrameEncoder([t.name for t in BAG_TOPICS])
        self._storage, self._compress = STORAGES[storage], compress
        self._writer: Writer | None = None
        self._started = self._closed = False
        self._connections: dict[str, Any] = {}
        self._reader: StateReader | None = None
        self._last_stamp: int | None = None
        self.counts: dict[str, int] = dict.fromkeys((t.name for t in BAG_TOPICS), 0)

    @property
    def started(self) -> bool:
        """Whether the bag directory exists: from the first successful :meth:`record` on."""
        return self._started

    def _open(self) -> Writer:
        if self.path.exists():
            raise RecordingError(self.path, "exists already; a recorder only creates new bags")
        writer = Writer(self.path, version=BAG_VERSION, storage_plugin=self._storage)
        if self._compress:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        writer.set_custom_data("quadctl.version", quadctl.__version__)
        writer.set_custom_data("quadctl.time", "simulated")
        writer.open()
        self._writer, self._started = writer, True
        for spec in BAG_TOPICS:
            if not spec.needs_command:  # command topics are added when a command first comes
                self._add_connection(spec)
        return writer

    def _add_connection(self, spec: topics.TopicSpec) -> Any:
        conn = self._writer.add_connection(
            spec.name, spec.msgtype, typestore=TYPESTORE, serialization_format="cdr", offered_qos_profiles=[OFFERED_QOS]
        )
        self._connections[spec.name] = conn
        return conn

    def record(
        self,
        sim: Simulation,
        reading: SensorReading | None = None,
        q_target: np.ndarray | None = None,
        command: VelocityCommand | tuple[float, float, float] | None = None,
    ) -> None:
        """Record the topics due at the simulation's current time.

        Args:
            sim: the simulation (the same one at every call).
            reading: its sensors now (``sim.read()`` when None, which leaves the trajectory as it is).
            q_target: (12,) joint targets [rad]; ``sim.data.ctrl`` (the targets in force) when None.
            command: the velocity command in force (vx [m/s], vy [m/s], yaw rate [rad/s]), or None;
                while one is given, ``/cmd_vel`` and ``/cmd_vel_in_force`` are recorded too.

        Raises:
            RecordingError: the recorder is closed, simulated time did not advance since the
                last call (a reset: record each episode into its own bag), or the bag directory
                appeared since the recorder was made.
            StaleReadingError: ``reading`` is not of the simulation's current time.
            ActionError: ``q_target`` is not (12,) or ``command`` not three finite numbers.
            ModelStructureError: the simulation's world lacks a name of its robot's MJCF.
        """
        if self._closed:
            raise RecordingError(self.path, "the recorder is closed")
        if self._reader is None or self._reader.sim is not sim:
            self._reader = StateReader(sim)
        command = as_command(command)
        state = self._reader.read(reading, q_target, command)
        stamp = state.stamp_ns
        if self._last_stamp is not None and stamp <= self._last_stamp:
            raise RecordingError(
                self.path,
                f"simulated time went from {self._last_stamp * 1e-9:.6f} s to {stamp * 1e-9:.6f} s (a reset?): "
                "record each episode into its own bag",
            )
        self._last_stamp = stamp
        writer = self._writer if self._writer is not None else self._open()
        self._encoder.encode(state)
        for name in self.schedule.due(stamp):
            spec = topics.TOPIC_BY_NAME[name]
            if spec.needs_command:
                if command is None:
                    continue
                conn = self._connections[name] if name in self._connections else self._add_connection(spec)
            else:
                conn = self._connections[name]
            writer.write(conn, stamp, self._encoder.payload(name))
            self.counts[name] += 1

    def on_step(self, env: Any) -> None:
        """``on_step(env)`` callback of :func:`quadctl.evaluation.run_trial`: records ``env.sim`` with
        its current sensors, the joint targets in force and, in an environment with commands
        (``env.commands`` not None), the velocity command of the step just taken."""
        commands = getattr(env, "commands", None)
        self.record(env.sim, command=None if commands is None else commands.command)

    def close(self) -> None:
        """Finish the storage file and write ``metadata.yaml`` (idempotent; without a bag
        directory, see :attr:`started`, nothing is written)."""
        self._closed = True
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.close()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        # Close even on an error: what was recorded up to it stays readable.
        self.close()


class TrialBags:
    """One ROS 2 bag per trial, ``directory/<name>``, each written by a :class:`BagRecorder`.

    The caller names the trials: ``on_step(env, name)`` records into the bag ``name``, opening it
    on its first step and closing the bag before it when the name changes, which suits the
    ``on_step(env, trial)`` hooks of :func:`quadctl.evaluation.run_trials`::

        with TrialBags("runs/bags") as bags:
            run_trials(env, policy, specs, seconds, lambda e, i: bags.on_step(e, f"flat_{i:03d}"))

    A loop that drives the simulation itself takes the recorder: ``bags.recorder(name).record(...)``.

    Args:
        directory: where the bags go (created with the first bag that records).
        names: the bags that will be written, checked now: none may exist yet (so that a long run
            does not stop at its last trial on an old bag). Others may still be recorded.
        rates, storage, compress: the options of every :class:`BagRecorder`.

    Attributes:
        written: the bag directories closed so far, in order.

    Raises:
        RecordingError: a bag of ``names`` exists, or a name is not one path component.
        UnknownNameError, ConfigError: as :class:`BagRecorder`.
    """

    def __init__(
        self,
        directory: str | Path,
        names: Iterable[str] = (),
        *,
        rates: Mapping[str, float] | None = None,
        storage: str = "mcap",
        compress: bool | None = None,
    ) -> None:
        _checked_options(rates, storage, compress)  # refused now, not at the first trial's first step
        self.directory = Path(directory)
        self._options: dict[str, Any] = {"rates": rates, "storage": storage, "compress": compress}
        for name in names:
            path = self._path(name)
            if path.exists():
                raise RecordingError(path, "exists already; a recorder only creates new bags")
        self.written: list[Path] = []
        self._name: str | None = None
        self._bag: BagRecorder | None = None

    def _path(self, name: str) -> Path:
        if not name or name in (".", "..") or Path(name).name != name:
            raise RecordingError(self.directory / name, "a bag name is one path component (no '/')")
        return self.directory / name

    def recorder(self, name: str) -> BagRecorder:
        """The recorder of the bag ``name``: the open one, or a new bag (closing the open one)."""
        if name != self._name or self._bag is None:
            path = self._path(name)
            self.close()
            self._bag = BagRecorder(path, **self._options)
            self._name = name
        return self._bag

    def on_step(self, env: Any, name: str) -> None:
        """Record ``env`` into the bag ``name`` (:meth:`BagRecorder.on_step`)."""
        self.recorder(name).on_step(env)

    def close(self) -> Path | None:
        """Close the open bag; its directory, or None when none was open or it recorded nothing
        (:attr:`BagRecorder.started`)."""
        if self._bag is None:
            return None
        bag, self._bag, self._name = self._bag, None, None
        bag.close()
        if not bag.started:
            return None
        self.written.append(bag.path)
        return bag.path

    def __enter__(self) -> TrialBags:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
