"""The one place where the command-line tools (``train.py``, ``play.py``, ``scripts/``) turn an error into a
message: the library raises typed exceptions (``ConfigError``, ``CheckpointMismatch``, ``FileNotFoundError``,
...); ``run_cli`` prints ``error: <message>`` (the message's own lines, no traceback) and exits with status 2.
``--debug`` on the command line, or ``MCTT_DEBUG=1`` in the environment, shows the traceback instead. A
``sys.exit("message")`` of the tools (argument checks) exits the same way, status 2.
Ctrl-C outside training (where the runner saves) exits with status 130. Imports nothing of the project.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

DEBUG_FLAG = "--debug"
DEBUG_ENV = "MCTT_DEBUG"


def describe(err: BaseException) -> str:
    """``<message>`` of a typed error, ``<ErrorType>: <message>`` of anything else (e.g. torch's or
    onnxruntime's)."""
    message = str(err).strip() or repr(err)
    own = ("ConfigError", "CheckpointMismatch", "FileNotFoundError", "RunNotFound", "DeviceUnavailable", "WriteFailed",
           "RunLocked")
    return message if type(err).__name__ in own else f"{type(err).__name__}: {message}"


def run_cli(main: Callable[..., object], argv: list[str] | None = None) -> None:
    """Call ``main(argv)`` (argv without ``--debug``); exit 2 with a one-message error on any exception."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = DEBUG_FLAG in argv or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    argv = [a for a in argv if a != DEBUG_FLAG]
    try:
        result = main(argv)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    except SystemExit as exit_:
        if isinstance(exit_.code, str):  # sys.exit("message"): a user error like any other, status 2
            message = exit_.code if exit_.code.startswith("error: ") else f"error: {exit_.code}"
            print(message, file=sys.stderr)
            sys.exit(2)
        raise
    except Exception as err:  # noqa: BLE001 -- the CLI boundary: every error becomes a message
        if debug:
            raise
        print(f"error: {describe(err)}\n(run with {DEBUG_FLAG} or {DEBUG_ENV}=1 for the traceback)", file=sys.stderr)
        sys.exit(2)
    if isinstance(result, int) and not isinstance(result, bool):
        sys.exit(result)
