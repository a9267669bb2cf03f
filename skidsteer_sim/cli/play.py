"""skidsteer_sim_play: publish a scenario file's commands in real time, to a robot or the node.

The same file then drives the real robot and the simulator: the wheel speeds go to
``wheel_speed_cmd/left`` and ``wheel_speed_cmd/right`` (std_msgs/Float64), or with
``--cmd-vel`` to ``cmd_vel`` (geometry_msgs/Twist, ``--stamped`` TwistStamped, from the
no-slip kinematics of ``--params-file``'s wheel radius and track), at ``--rate`` Hz on the
node's clock (with ``--ros-args -p use_sim_time:=true`` on /clock).  It starts when every
command topic has a subscriber, so the first segment reaches the robot.  Names are
relative, so ``--ros-args -r __ns:=/robot1`` and remappings apply.  At the end, and at
Ctrl-C, it sends rest once and exits.  A pip-only user drives the node with it without the
ros2 CLI::

    skidsteer_sim_play config/scenarios/calibration_grid.yaml --top-speed 10
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from skidsteer_sim.cli.params_file import tables_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import ModelParameters, twist_for_wheel_speeds
from skidsteer_sim.runtime import NodeParameters, Scenario, load_scenario

PROGRAM = "skidsteer_sim_play"
REST_DELIVERY_TIMEOUT = 2.0  # s the tool waits for its last command (rest) to be acknowledged
# What a tool plays: the scenario, its arguments (rate, cmd_vel) and the robot's tables.
Played = tuple[Scenario, argparse.Namespace, ModelParameters, NodeParameters]
CheckArguments = Callable[[list[str]], Played]


def parse(argv: list[str]) -> argparse.Namespace:
    """The tool's own arguments (the ROS arguments are rclpy's)."""
    parser = argparse.ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("scenario", type=Path, help="scenario file (config/scenarios/)")
    parser.add_argument("--top-speed", type=float, default=None,
                        help="rad/s that a 'units: top_speed' file's 1.0 means")  # fmt: skip
    parser.add_argument("--rate", type=float, default=20.0, help="commands per second (20)")
    parser.add_argument("--cmd-vel", action="store_true",
                        help="publish cmd_vel (Twist) instead of the per-side topics")  # fmt: skip
    add_robot_arguments(parser)
    return parser.parse_args(argv)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """--stamped and --params-file, shared with skidsteer_sim_drive."""
    parser.add_argument("--stamped", action="store_true",
                        help="with --cmd-vel: TwistStamped (Jazzy's diff_drive_controller, "
                             "Clearpath's platforms)")  # fmt: skip
    parser.add_argument("--params-file", type=Path,
                        help="robot params file: wheel radius and track for --cmd-vel")  # fmt: skip


def robot_tables(arguments: argparse.Namespace) -> tuple[ModelParameters, NodeParameters]:
    """--rate checked, and the robot's tables from --params-file (defaults without)."""
    if not 0.1 <= arguments.rate <= 1000.0:
        raise InputError(f"--rate {arguments.rate:g} is invalid: allowed is 0.1 <= value <= 1000")
    if arguments.params_file:
        return tables_from_params_file(arguments.params_file)
    return ModelParameters(), NodeParameters()


def _check_play(argv: list[str]) -> Played:
    arguments = parse(argv)
    top_speed = arguments.top_speed
    if top_speed is not None and not (math.isfinite(top_speed) and top_speed > 0.0):
        raise InputError(f"--top-speed {top_speed:g} is invalid: allowed is 0 < value < inf rad/s")
    tables = robot_tables(arguments)
    return load_scenario(arguments.scenario, top_speed=top_speed), arguments, *tables


class Player:
    """Publishes the scenario's commands on a timer; ``done`` when it has sent rest."""

    def __init__(self, node: Any, scenario: Scenario, arguments: argparse.Namespace,
                 track: float, wheel_radius: float) -> None:  # fmt: skip
        from geometry_msgs.msg import Twist, TwistStamped  # noqa: PLC0415 (rclpy's messages on demand)
        from std_msgs.msg import Float64  # noqa: PLC0415

        self._node, self._scenario = node, scenario
        self._float, self._stamped = Float64, arguments.stamped
        self._twist: Any = TwistStamped if arguments.stamped else Twist
        self._track, self._radius = track, wheel_radius
        if arguments.cmd_vel:
            self._cmd_vel = node.create_publisher(self._twist, "cmd_vel", 10)
        else:
            self._sides = [node.create_publisher(Float64, f"wheel_speed_cmd/{side}", 10)
                           for side in ("left", "right")]  # fmt: skip
        self._use_cmd_vel = arguments.cmd_vel
        self._start_ns: int | None = None
        self.done = False
        self.sent = 0
        self._said_waiting = False
        node.create_timer(1.0 / arguments.rate, self._tick)

    def stop(self) -> None:
        """Send rest now and end (Ctrl-C)."""
        if not self.done:
            self._send(0.0, 0.0)
            self.done = True

    def delivered(self, timeout: float) -> bool:
        """Wait until every subscriber has the commands sent (rest last), ``timeout`` s at most.

        A reliable publisher destroyed right after its last message can take it with it: the
        robot would keep its last command (with cmd_timeout 0, forever).
        """
        from rclpy.duration import Duration  # noqa: PLC0415 (rclpy on demand)

        publishers = [self._cmd_vel] if self._use_cmd_vel else self._sides
        wait = Duration(nanoseconds=round(timeout * 1e9))
        return all(publisher.wait_for_all_acked(wait) for publisher in publishers)

    def _send(self, left: float, right: float) -> None:
        if self._use_cmd_vel:
            linear, angular = twist_for_wheel_speeds(
                left, right, wheel_radius=self._radius, track=self._track
            )
            message = self._twist()
            twist = message.twist if self._stamped else message
            if self._stamped:
                message.header.stamp = self._node.get_clock().now().to_msg()
            twist.linear.x, twist.angular.z = linear, angular
            self._cmd_vel.publish(message)
        else:
            for publisher, value in zip(self._sides, (left, right), strict=True):
                publisher.publish(self._float(data=float(value)))
        self.sent += 1

    def _listened(self) -> bool:
        """Whether every command topic has a subscriber (said once while it has not)."""
        publishers = [self._cmd_vel] if self._use_cmd_vel else self._sides
        waiting = [p.topic_name for p in publishers if p.get_subscription_count() == 0]
        if waiting and not self._said_waiting:
            self._said_waiting = True
            self._node.get_logger().info(f"waiting for a subscriber on {', '.join(waiting)}")
        return not waiting

    def _tick(self) -> None:
        now_ns = self._node.get_clock().now().nanoseconds
        if self.done or now_ns == 0:  # use_sim_time: no /clock yet
            return
        if self._start_ns is None:
            if not self._listened():  # the first segment must reach the robot
                return
            self._start_ns = now_ns
        elapsed = (now_ns - self._start_ns) * 1e-9
        if elapsed >= self._scenario.profile.duration:
            self._send(0.0, 0.0)
            self.done = True
            return
        self._send(*self._scenario.profile.wheel_speeds_at(elapsed))


def run(program: str, argv: list[str] | None, check: CheckArguments) -> int:
    """Parse, check, and play until the end or Ctrl-C; rest is sent either way.

    ``check`` turns the tool's own arguments (the ROS ones removed) into what is played; an
    InputError from it is the one line and exit code 2.
    """
    raw = list(sys.argv[1:] if argv is None else argv)
    try:
        import rclpy  # noqa: PLC0415 (one line, not a traceback, without ROS 2)
        from rclpy.exceptions import ParameterException  # noqa: PLC0415
        from rclpy.executors import ExternalShutdownException  # noqa: PLC0415
        from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415
        from rclpy.utilities import remove_ros_args  # noqa: PLC0415
    except ModuleNotFoundError as error:
        from skidsteer_sim.node_entry_point import missing_ros_message  # noqa: PLC0415

        print(missing_ros_message(error.name or "rclpy", program), file=sys.stderr)
        return 2
    try:
        scenario, arguments, model_params, node_params = check(
            remove_ros_args([program, *raw])[1:]
        )
    except InputError as error:
        print(f"{program}: {error}", file=sys.stderr)
        return 2
    from skidsteer_sim.ros import clock_guard  # noqa: PLC0415 (rclpy on demand)
    from skidsteer_sim.ros.parameters import ros_parameter_refusal  # noqa: PLC0415

    clock_guard.install(program)
    # Ctrl-C stays a KeyboardInterrupt with the context alive, so rest can still be sent.
    rclpy.init(args=[program, *raw], signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node(program)
    except ParameterException as error:  # use_sim_time:=abc
        rclpy.try_shutdown()
        print(f"{program}: {ros_parameter_refusal(error)}", file=sys.stderr)
        return 2
    track = model_params.track_width * node_params.wheel_separation_multiplier
    player = Player(node, scenario, arguments, track, model_params.wheel_radius)
    node.get_logger().info(
        f"playing {scenario.name}: {len(scenario.profile.segments)} segments, "
        f"{scenario.profile.duration:g} s"
    )
    try:
        while rclpy.ok() and not player.done:
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        player.stop()  # the robot is not left on its last command
    except ExternalShutdownException:
        pass
    finally:
        if player.done and rclpy.ok() and not player.delivered(REST_DELIVERY_TIMEOUT):
            node.get_logger().warn("rest may not have reached every subscriber")
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: 0 at the scenario's end, 2 and one line on bad input."""
    return run(PROGRAM, argv, _check_play)


if __name__ == "__main__":
    sys.exit(main())
