"""Cost of quadctl's ROS 2 interfaces, printed and written as JSON.

Every figure is the median of ``--repeats`` runs. The publishing cost is a ratio measured in the
same loop as its reference, the simulation itself (the same machine, the same moment), because the
machines are shared and noisy. All DDS traffic stays on loopback.

    python benchmarks/ros2_publish.py [--repeats 5] [--seconds 10] [--json benchmarks/results/ros2_publish.json]

Figures, per world (flat ground, and generated terrain seed 0 at the default level):

    publish_fraction          wall time of one tick's publishing (taking /cmd_vel and, for the topics
                              that have a subscriber, reading the state, encoding and writing the
                              samples) over the simulation's wall time of that tick (driver,
                              physics, sensors), the bridge running as fast as possible at the
                              50 Hz controller rate
    step_us, publish_us       those two times per tick [us]
    wait_us                   of publish_us, waiting for the publisher thread when it was
                              ``max_pending`` ticks behind [us]
    emit_us, emit_cpu_us      the publisher thread's wall and CPU time per tick, computing the
                              messages, encoding and writing the samples alongside the simulation [us]
    max_backlog               most ticks waiting for the publisher thread at once (1: it kept up)
    real_time_load            publish_us over the 20 ms controller period: the share of each period a
                              real-time bridge spends publishing
  each with no subscriber and with one subscriber process taking every topic.

and, for the bag storages (a 10 s run at 50 Hz, every topic at every tick, 3500 messages):

    record_us                 wall time of BagRecorder.record per tick, plus close() spread over the
                              ticks [us]
    record_fraction           record_us over the simulation's wall time per tick
    bag_kb                    size of the bag directory [kB]
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

from quadctl import paths
from quadctl.cli import ArgumentParser, command, nonnegative_int, output_path, positive_float, positive_int
from quadctl.robot import load_robot
from quadctl.ros2.bag import BagRecorder
from quadctl.ros2.bridge import BaselineDriver, Bridge, make_simulation
from quadctl.ros2.dds import LOOPBACK_CONFIG, DdsNode
from quadctl.worlds import build_world, load_world

#: A subscriber of every bridge topic, run in its own process for ``seconds`` of wall time.
SUBSCRIBER = """
import sys, time
from quadctl.ros2.dds import LOOPBACK_CONFIG, DdsNode
from quadctl.ros2.topics import BRIDGE_TOPICS
node = DdsNode(int(sys.argv[1]), LOOPBACK_CONFIG)
readers = [node.reader(t, depth=1000) for t in BRIDGE_TOPICS]
n, end = 0, time.monotonic() + float(sys.argv[2])
while time.monotonic() < end:
    n += sum(len(r.take()) for r in readers)
    time.sleep(0.005)
print(n)
"""


def _wait_for_subscriber(bridge: Bridge, timeout: float = 20.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if all(n > 0 for name, n in bridge.subscribers.items() if name != "/cmd_vel_in_force"):
            return
        time.sleep(0.02)
    raise RuntimeError("the subscriber process did not match the bridge's writers")


def publish_cost(robot, world, node: DdsNode, seconds: float, repeats: int, subscriber: bool) -> dict[str, float]:
    runs: dict[str, list[float]] = {
        "publish_fraction": [],
        "step_us": [],
        "publish_us": [],
        "emit_us": [],
        "emit_cpu_us": [],
        "wait_us": [],
        "max_backlog": [],
        "real_time_load": [],
    }
    for _ in range(repeats):
        bridge = Bridge(make_simulation(world, robot), BaselineDriver(robot), node=node)
        if subscriber:
            _wait_for_subscriber(bridge)
        stats = bridge.run(seconds, real_time_factor=None)
        bridge.close()
        runs["publish_fraction"].append(stats.publish_fraction)
        runs["step_us"].append(1e6 * stats.step_seconds / stats.ticks)
        runs["publish_us"].append(1e6 * stats.publish_seconds / stats.ticks)
        runs["emit_us"].append(1e6 * stats.emit_seconds / stats.ticks)
        runs["emit_cpu_us"].append(1e6 * stats.emit_cpu_seconds / stats.ticks)
        runs["wait_us"].append(1e6 * stats.wait_seconds / stats.ticks)
        runs["max_backlog"].append(stats.max_backlog)
        runs["real_time_load"].append(stats.publish_seconds / stats.sim_seconds)
    return {k: statistics.median(v) for k, v in runs.items()}


def bag_cost(robot, world, storage: str, compress: bool, seconds: float, repeats: int) -> dict[str, float]:
    runs: dict[str, list[float]] = {"record_us": [], "record_fraction": [], "bag_kb": []}
    for _ in range(repeats):
        sim = make_simulation(world, robot)
        driver = BaselineDriver(robot)
        driver.reset(sim)
        ticks = round(seconds / sim.dt_control)
        record_s = step_s = 0.0
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "bag"
            bag = BagRecorder(path, storage=storage, compress=compress)
            for _ in range(ticks):
                t0 = time.perf_counter()
                reading = sim.read()
                q_target = driver.step(sim, reading)
                sim.set_joint_targets(q_target)
                t1 = time.perf_counter()
                bag.record(sim, reading, q_target)
                t2 = time.perf_counter()
                sim.step()
                step_s += (t1 - t0) + (time.perf_counter() - t2)
                record_s += t2 - t1
            t0 = time.perf_counter()
            bag.close()
            record_s += time.perf_counter() - t0
            size = sum(f.stat().st_size for f in path.iterdir())
        runs["record_us"].append(1e6 * record_s / ticks)
        runs["record_fraction"].append(record_s / step_s)
        runs["bag_kb"].append(size / 1000)
    return {k: statistics.median(v) for k, v in runs.items()}


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--repeats", type=positive_int, default=5, help="timed runs per figure (their median)")
    p.add_argument("--seconds", type=positive_float, default=10.0, help="simulated seconds per repeat")
    p.add_argument(
        "--domain-id", type=nonnegative_int, default=150 + os.getpid() % 80, help="DDS domain (loopback only)"
    )
    p.add_argument(
        "--json",
        type=output_path,
        default=Path("benchmarks/results/ros2_publish.json"),
        help="where to write the figures",
    )
    args = p.parse_args(argv)

    robot = load_robot()
    worlds = {"flat": load_world(paths.WORLD_FLAT_PATH), "rough": build_world(0)}
    results: dict = {
        "machine": platform.platform(),
        "cpus": os.cpu_count(),
        # 1-minute load average: figures taken beside other work (a training run) say so.
        "load_average_start": os.getloadavg()[0],
        "python": platform.python_version(),
        "rosbags": version("rosbags"),
        "cyclonedds": version("cyclonedds"),
        "repeats": args.repeats,
        "seconds": args.seconds,
        "publish": {},
        "bag": {},
    }
    node = DdsNode(args.domain_id, LOOPBACK_CONFIG)
    for name, world in worlds.items():
        results["publish"][name] = {
            "no_subscriber": publish_cost(robot, world, node, args.seconds, args.repeats, subscriber=False)
        }
    budget = 30.0 + 2 * args.repeats * args.seconds  # wall seconds the subscriber stays up
    sub = subprocess.Popen(
        [sys.executable, "-c", SUBSCRIBER, str(args.domain_id), str(budget)], stdout=subprocess.PIPE, text=True
    )
    try:
        for name, world in worlds.items():
            results["publish"][name]["one_subscriber"] = publish_cost(
                robot, world, node, args.seconds, args.repeats, subscriber=True
            )
    finally:
        sub.kill()
        sub.wait(timeout=10)
    node.close()
    for label, storage, compress in (
        ("mcap", "mcap", False),
        ("mcap_zstd", "mcap", True),
        ("sqlite3", "sqlite3", False),
    ):
        results["bag"][label] = bag_cost(robot, worlds["flat"], storage, compress, args.seconds, args.repeats)

    for name, by_case in results["publish"].items():
        for case, r in by_case.items():
            print(
                f"publish {name:5s} {case:14s}: {100 * r['publish_fraction']:5.1f} % of the simulation "
                f"(step {r['step_us']:.0f} us, publish {r['publish_us']:.1f} us, "
                f"of which waiting {r['wait_us']:.1f} us; "
                f"publisher thread {r['emit_us']:.1f} us, backlog {r['max_backlog']:g}; "
                f"{100 * r['real_time_load']:.2f} % of a real-time period)"
            )
    for label, r in results["bag"].items():
        print(
            f"bag {label:9s}: {r['record_us']:6.1f} us per tick ({100 * r['record_fraction']:.1f} % of the "
            f"simulation), {r['bag_kb']:.0f} kB for {args.seconds:g} s"
        )
    results["load_average_end"] = os.getloadavg()[0]
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
