"""``skidsteer_sim_node``'s run: init, the node, its loop, and the exit code.

As ros2/examples' minimal publisher: rclpy.init, the node, spin until a stop, destroy,
try_shutdown; bad input is one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import gc
import sys
import threading
import time

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.signals import SignalHandlerOptions

from skidsteer_sim.errors import InputError
from skidsteer_sim.ros import clock_guard
from skidsteer_sim.ros.node import NODE_NAME, SkidSteerSimNode
from skidsteer_sim.ros.parameters import ros_parameter_refusal
from skidsteer_sim.ros.recorder import EXIT_BAG_INCOMPLETE
from skidsteer_sim.runtime.ros_arguments import check_params_files, unused_params_files
from skidsteer_sim.signals import stop_on_signals

SPIN_TIMEOUT = 0.1  # s: how long a stop request may wait for the executor


def make_executor() -> Executor:
    """The EventsExecutor of rclpy, chosen by measurement for both modes (see bench/).

    Fast mode polls the executor once per tick (spin_once with zero timeout, so commands
    and parameter requests are served between ticks); the SingleThreadedExecutor rebuilds
    its wait set on each poll, the EventsExecutor does not, and in real-time mode it also
    costs less CPU.  The loop always spins with a timeout and never shuts rclpy down from a
    callback, which avoids the EventsExecutor's known hangs on Jazzy.
    """
    return EventsExecutor()


def spin(node: SkidSteerSimNode, executor: Executor, stop: threading.Event) -> None:
    """Serve callbacks (and, in fast mode, run the ticks) until a stop or the scenario's end."""
    # Everything allocated so far (rclpy, numpy, scipy, ...) is permanent: keep the cyclic
    # collector from walking it every few hundred ticks, which showed as tick jitter.
    gc.collect()
    gc.freeze()
    if not node.fast_mode:
        while not stop.is_set() and not node.finished and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)  # the timer runs the ticks
            node.say_if_waiting_for_clock()
        return
    polls = node.fast_polls()
    while not stop.is_set() and not node.finished and rclpy.ok():
        if polls.due(time.monotonic()):
            executor.spin_once(timeout_sec=0.0)  # commands and requests arrive between ticks
        node.fast_tick()


def _refuse(error: object) -> int:
    """Bad input: one line on stderr, exit code 2 (no log line: it would say it twice)."""
    print(f"{NODE_NAME}: {error}", file=sys.stderr)
    return 2


def main(args: list[str] | None = None, *, stop: threading.Event | None = None) -> int:
    """Entry point of ``skidsteer_sim_node``: spin until SIGINT/SIGTERM/SIGHUP; 2 on bad input.

    ``stop``: the event the entry point's early signal handlers set (a signal during the
    imports ends the run without a traceback); without one, handlers are installed here.
    """
    stop = stop if stop is not None else stop_on_signals()
    arguments = sys.argv if args is None else args
    try:
        files = check_params_files(arguments)
    except InputError as error:
        return _refuse(error)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except rclpy_implementation.RCLError as error:  # what rcl refuses beyond the checks above
        return _refuse(str(error).split(", at ")[0])
    executor: Executor | None = None
    node = None
    clock_guard.install(NODE_NAME)
    try:
        if stop.is_set():
            return 0
        node = SkidSteerSimNode()
        for warning in unused_params_files(files, node.get_fully_qualified_name()):
            node.get_logger().warn(warning)  # type: ignore[no-untyped-call]
        executor = make_executor()
        executor.add_node(node)
        spin(node, executor, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except InputError as error:  # a bad parameter, scenario file or bag path
        return _refuse(error)
    except ParameterException as error:  # ROS's own parameters at start: use_sim_time:=abc
        return _refuse(ros_parameter_refusal(error))
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return EXIT_BAG_INCOMPLETE if node is not None and node.bag_incomplete else 0


if __name__ == "__main__":
    sys.exit(main())
