"""What every rclpy shell shares: start-up with DDS isolation, a clean spin loop, exit codes."""
from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any

from rotor_twin import rosenv
from rotor_twin.errors import ModelError, RotorTwinError

EXIT_OK = 0
EXIT_CONFIG = 2
EXIT_DIVERGED = 3
EXIT_FAILED = 1


def run(make_node: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Init rclpy (SIGINT/SIGTERM -> clean shutdown), spin ``make_node()`` until it finishes.

    A node signals completion by setting ``node.exit_code`` (an int). Errors end as one line on
    stderr, with the exit codes of the ``rotor-twin`` command: the :class:`RotorTwinError`
    family (a wrong scenario or parameter, a bad bag) ``EXIT_CONFIG`` (2), a
    :class:`ModelError` (a diverging model) ``EXIT_DIVERGED`` (3).
    """
    rosenv.apply()
    # rclpy is loaded only once the DDS isolation is in the environment (not at module level)
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=list(args) if args is not None else None)
    node = None
    code = EXIT_OK
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while rclpy.ok() and getattr(node, "exit_code", None) is None:
            executor.spin_once(timeout_sec=0.1)
        code = getattr(node, "exit_code", None) or EXIT_OK
        finish = getattr(node, "finish", None)
        if callable(finish):
            finish()
    except (KeyboardInterrupt, ExternalShutdownException):
        code = EXIT_OK
    except RotorTwinError as e:  # a wrong scenario or parameter, a bad bag: one line
        print(f"rotor-twin: error: {e}", file=sys.stderr)
        code = EXIT_CONFIG
    except ModelError as e:  # a diverging model: one line, as the CLI reports it
        print(f"rotor-twin: error: {e}", file=sys.stderr)
        code = EXIT_DIVERGED
    except Exception:
        if rclpy.ok():
            raise
        code = EXIT_OK  # a callback that raced the shutdown (e.g. publishing on a dead context)
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if callable(close):
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


def import_msg(msgtype: str) -> Any:
    """The rclpy message class for ``pkg/msg/Name``."""
    import importlib

    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
