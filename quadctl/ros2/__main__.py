"""Run the simulated quadruped live on ROS 2 (Cyclone DDS), without rclpy.

    python -m quadctl.ros2                                  # flat ground, real time, until Ctrl-C
    python -m quadctl.ros2 --terrain rough --level 3 --seed 7 --seconds 60
    python -m quadctl.ros2 --fast --seconds 20              # as fast as possible, then stop
    python -m quadctl.ros2 --loopback --rate /tf=25         # this machine only; /tf at 25 Hz

Publishes, stamped with simulated time (topic, type):
  /clock              rosgraph_msgs/msg/Clock
  /joint_states       sensor_msgs/msg/JointState     position [rad], velocity [rad/s], effort [N m]
  /joint_targets      sensor_msgs/msg/JointState     position-servo targets [rad]
  /imu                sensor_msgs/msg/Imu            frame trunk; no linear acceleration
  /odom               nav_msgs/msg/Odometry          odom -> trunk, twist in trunk
  /tf                 tf2_msgs/msg/TFMessage         odom -> trunk, trunk -> <leg>_foot
  /foot_contacts      sensor_msgs/msg/JointState     legs: position = contact 1/0, effort = force [N]
  /cmd_vel_in_force   geometry_msgs/msg/TwistStamped the velocity command in force (while one is)
Subscribes to:
  /cmd_vel            geometry_msgs/msg/Twist        handed to the controller (set_command, if any)

Every topic goes out at the 50 Hz controller rate unless --rate says otherwise. A ROS 2 Jazzy
node sees them with RMW_IMPLEMENTATION=rmw_cyclonedds_cpp on the same ROS_DOMAIN_ID (and, with
--loopback, CYCLONEDDS_URI=file://<the config path printed at start>), e.g.
"ros2 topic hz /joint_states" or "ros2 topic pub /cmd_vel geometry_msgs/msg/Twist ..."; set
use_sim_time:=true on nodes that should follow /clock. Without --loopback, Cyclone uses
CYCLONEDDS_URI or its defaults (the machine's network, as ROS 2 does).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from quadctl.cli import ArgumentParser, int_in, nonnegative_float, nonnegative_int, positive_float, run_cli
from quadctl.terrain import DEFAULT_LEVEL, LEVEL_RANGE

PROG = "python -m quadctl.ros2"


def _rate(text: str) -> tuple[str, float]:
    topic, sep, hz = text.partition("=")
    try:
        if not sep:
            raise ValueError(text)
        return topic, float(hz)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected TOPIC=HZ (e.g. /tf=25); got {text!r}") from None


#: DDS domain ids ROS 2 can use (its port mapping ends at 232).
MAX_DOMAIN_ID = 232


def _env_domain_id() -> int:
    try:
        return int(os.environ.get("ROS_DOMAIN_ID", "") or 0)
    except ValueError:
        return 0


def parser() -> ArgumentParser:
    """The command line of ``python -m quadctl.ros2``."""
    p = ArgumentParser(prog=PROG, description=__doc__)
    world = p.add_argument_group("world")
    world.add_argument("--terrain", choices=("flat", "rough"), default="flat", help="flat ground or generated terrain")
    world.add_argument("--seed", type=nonnegative_int, default=0, help="terrain seed of --terrain rough")
    world.add_argument(
        "--level", type=int, choices=LEVEL_RANGE, default=DEFAULT_LEVEL, help="terrain level of --terrain rough"
    )
    world.add_argument("--world", type=Path, help="a world XML including the robot (instead of --terrain)")
    run = p.add_argument_group("run")
    run.add_argument(
        "--seconds", type=positive_float, help="simulated seconds to run, then exit (default: until Ctrl-C)"
    )
    pace = run.add_mutually_exclusive_group()
    pace.add_argument("--fast", action="store_true", help="run as fast as possible instead of in real time")
    pace.add_argument(
        "--real-time-factor", type=positive_float, default=1.0, help="simulated seconds per wall second (default 1.0)"
    )
    run.add_argument(
        "--rate", type=_rate, action="append", default=[], metavar="TOPIC=HZ", help="publishing rate of a topic"
    )
    run.add_argument(
        "--command-timeout",
        type=nonnegative_float,
        default=0.5,
        help="wall seconds after the last /cmd_vel at which the command lapses; 0: never (default 0.5)",
    )
    dds = p.add_argument_group("DDS")
    dds.add_argument(
        "--domain-id",
        type=int_in(0, MAX_DOMAIN_ID),
        default=_env_domain_id(),
        help="DDS domain (default: $ROS_DOMAIN_ID or 0)",
    )
    dds.add_argument(
        "--loopback",
        action="store_true",
        help="restrict DDS to this machine (interface lo, no multicast, peer 127.0.0.1)",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the bridge; a user error is one line on stderr and exit status 2 (quadctl.cli)."""
    return run_cli(_main, argv, prog=PROG)


def _main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    from quadctl import paths
    from quadctl.robot import load_robot
    from quadctl.ros2.bridge import BaselineDriver, Bridge, make_simulation
    from quadctl.ros2.dds import LOOPBACK_CONFIG, write_loopback_config
    from quadctl.worlds import build_world, load_world

    if args.world is not None:
        world = load_world(args.world)
    elif args.terrain == "rough":
        world = build_world(args.seed, args.level)
    else:
        world = load_world(paths.WORLD_FLAT_PATH)
    robot = load_robot()
    sim = make_simulation(world, robot)
    config = None
    if args.loopback:
        path = write_loopback_config(Path(tempfile.gettempdir()) / "quadctl_cyclonedds_loopback.xml")
        config = LOOPBACK_CONFIG
        say(f"loopback only: CYCLONEDDS_URI={path.as_uri()}")
    rates = dict(args.rate)
    timeout = args.command_timeout if args.command_timeout > 0 else None
    rtf = None if args.fast else args.real_time_factor
    with Bridge(
        sim, BaselineDriver(robot), domain_id=args.domain_id, config=config, rates=rates, command_timeout=timeout
    ) as bridge:
        hz = 1.0 / sim.dt_control
        say(
            f"world: {world.source}; domain {args.domain_id}; "
            + ("as fast as possible" if rtf is None else f"real time x{rtf:g}")
        )
        for t in bridge.topics:
            say(f"  publishing {t.name:20s} {t.msgtype:32s} {min(rates.get(t.name, hz), hz):g} Hz (simulated)")
        say(f"  subscribed {'/cmd_vel':20s} geometry_msgs/msg/Twist")
        try:
            stats = bridge.run(args.seconds, rtf)
        except KeyboardInterrupt:
            say("interrupted")
            return 0
    say(
        f"done: {stats.ticks} ticks, {stats.sim_seconds:.2f} s simulated in {stats.wall_seconds:.2f} s wall; "
        f"publishing cost {100 * stats.publish_fraction:.1f} % of the simulation's time; "
        f"{stats.commands} /cmd_vel received; {stats.late_ticks} late ticks"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
