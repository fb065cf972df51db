"""cli: the `regshock` command line (DESIGN section 8), one module per command group and the
shared helpers in `common`. The top layer: it may import every layer, and nothing imports it.

Exit codes: 0 success, 1 model or simulation error, 2 usage error, 130 interrupted (Ctrl-C,
SIGINT), 143 terminated (SIGTERM; both unwind the same way, ``signals``). Errors print one line;
``--debug`` shows the traceback. Output files are written atomically, only on success.
"""
from __future__ import annotations

import argparse
import os
import sys
import threading
import weakref
from typing import NoReturn, Sequence

from ..core.errors import RegshockError
from .common import UsageError
from .comfort_commands import add_comfort_commands
from .design_commands import add_design_commands
from .export_commands import add_export_commands
from .fit_commands import add_fit_commands
from .frequency_commands import add_frequency_commands
from .model_commands import add_model_commands
from .signals import exit_code, signal_name, stop_on_signals
from .road_commands import add_road_commands
from .study_commands import add_study_commands


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit 2): 'regshock simulate: error: ...'."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="regshock", description="Regenerative shock absorber networks: "
                "check, simulate, state equations, impedance and mobility.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the disk cache of reduced "
                   "modes (also REGSHOCK_NO_CACHE=1; see `regshock cache`)")
    from .. import __version__
    p.add_argument("--version", action="version", version=f"regshock {__version__}",
                   help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True)
    add_model_commands(sub)
    add_frequency_commands(sub)
    add_study_commands(sub)
    add_comfort_commands(sub)
    add_road_commands(sub)
    add_fit_commands(sub)
    add_design_commands(sub)
    add_export_commands(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.no_cache:
        from ..core.disk_cache import disable
        disable()
    try:
        with stop_on_signals():
            return int(args.func(args) or 0)
    except UsageError as exc:
        print(f"regshock {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RegshockError as exc:
        if getattr(args, "debug", False):
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:   # Ctrl-C or SIGTERM: 130 or 143
        print(f"regshock {args.command}: interrupted by {signal_name(exc)}", file=sys.stderr)
        return exit_code(exc)
    except BrokenPipeError:            # output piped into `head`: not an error of ours
        sys.stderr.close()
        return 0
    except Exception as exc:   # an engine bug: still one line, but say so
        if getattr(args, "debug", False):
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (please report; --debug shows the traceback)",
              file=sys.stderr)
        return 1


def teardown_needed() -> str | None:
    """Why the interpreter's own teardown must run at exit (None when it may be skipped): another
    thread still running, a worker process alive, or a finalizer registered to run at exit (a
    temporary directory still to remove)."""
    if threading.active_count() > 1:
        return "threads"
    multiprocessing = sys.modules.get("multiprocessing")
    if multiprocessing is not None and multiprocessing.active_children():
        return "worker processes"
    registry = getattr(weakref.finalize, "_registry", None)
    if registry is None or any(getattr(info, "atexit", True) for info in registry.values()):
        return "finalizers"
    return None


def exit_now(code: int) -> NoReturn:
    """End the process with `code`: the output flushed and the logging handlers closed first, then
    ``os._exit``, skipping the interpreter's teardown (about 0.1-0.4 s of CPU once sympy and
    scipy are loaded) where ``teardown_needed`` finds nothing that needs it; ``sys.exit``
    otherwise. Only the command-line entry points call it, never library code."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):       # a closed pipe or stream: nothing left to deliver
            pass
    if "logging" in sys.modules:
        sys.modules["logging"].shutdown()
    if teardown_needed() is None:
        os._exit(code)
    sys.exit(code)


def run() -> NoReturn:
    """The `regshock` console script: ``main`` on sys.argv, then ``exit_now``."""
    exit_now(main())


if __name__ == "__main__":
    run()
