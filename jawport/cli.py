"""The ``jawport`` command line: one subcommand per module, each module owning its parser.

Every subcommand module defines ``add_parser(subparsers)``, which registers its parser and
sets ``handler`` to a function taking the parsed arguments and returning an exit code, and
``output_kind`` (``"folder"``, ``"resumable folder"`` or ``"file"``, see
:mod:`jawport.ground.output_paths`) when ``-o`` names its output. What every command shares is done
here, once:

- the output is checked before the handler runs (a file where a folder goes, an existing
  output file or folder without ``--force``, which this module adds to every command whose
  output it replaces, a folder that is not writable), then claimed for the run
  (:func:`jawport.ground.staging.claimed_output`: a second command on the same output is refused, and the
  command's temporary files live in the output's work folder);
- every way of failing ends with one line on stderr and an exit code of
  :data:`jawport.ground.errors.EXIT_CODES`, never a traceback: a usage mistake, a
  :class:`~jawport.ground.errors.JawportError`, a missing optional engine (the line names its extra),
  an operating-system error, Ctrl-C (exit 130) and, as "internal error", anything else
  (``JAWPORT_TRACEBACK=1`` shows its traceback);
- warnings are one line each; OpenSim logs warnings only unless ``--verbose`` is given.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading
import warnings
from collections.abc import Iterator
from dataclasses import dataclass

from jawport.ground.errors import (
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OUTPUT,
    JawportError,
    Terminated,
    ending_behind,
    missing_extra,
)
from jawport.ground.output_paths import FORCED_KINDS, check_output, check_output_replaceable
from jawport.ground.staging import claimed_output
from jawport.version import __version__

COMMAND_MODULES = (
    "jawport.commands.convert",
    "jawport.commands.simulate",
    "jawport.commands.compare",
    "jawport.commands.report",
    "jawport.commands.fmu",
    "jawport.commands.inverse",
    "jawport.commands.artisynth_probe",
    "jawport.commands.sweep",
)
TRACEBACK_VARIABLE = "JAWPORT_TRACEBACK"
MAX_LINE = 600
RESEND_DELAY_S = 0.05  # long enough for the callback that swallowed a Ctrl-C to return


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (with a pointer to ``--help``)."""

    def error(self, message: str):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def one_line(text: str) -> str:
    """``text`` on one line, at most MAX_LINE characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_LINE else text[: MAX_LINE - 3] + "..."


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="jawport",
        description="Port the ArtiSynth Hannam et al. 2008 jaw model to OpenSim, DART, MuJoCo and FMI.",
    )
    parser.add_argument("--version", action="version", version=f"jawport {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="show OpenSim's info messages and every library warning (default: warnings only)")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).add_parser(subparsers)
    for command in command_parsers(parser):
        _add_shared_options(command)
    return parser


def command_parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """Every parser below ``parser`` that has no subcommands of its own (``convert``, ``fmu build`` ...)."""
    children = [action for action in parser._actions if isinstance(action, argparse._SubParsersAction)]
    if not children:
        return [parser]
    found, seen = [], set()
    for action in children:
        for child in action.choices.values():
            if id(child) not in seen:
                seen.add(id(child))
                found += command_parsers(child)
    return found


def _add_shared_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                         help="show OpenSim's info messages and every library warning")
    kind = command.get_default("output_kind")
    if kind in FORCED_KINDS:
        what = "file" if kind == "file" else "folder's outputs"
        command.add_argument("--force", action="store_true", help=f"replace the output {what} if it exists")


def main(argv: list[str] | None = None) -> int:
    with _working_folder_kept():
        return _main(argv)


@contextlib.contextmanager
def _working_folder_kept() -> Iterator[None]:
    """The command ends in the folder it started in: a library that changes into a model's or an FMU's
    folder and stays there when it fails (the folder removed afterwards) would leave the caller nowhere."""
    working = os.getcwd()
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            os.chdir(working)


def _main(argv: list[str] | None) -> int:
    command, args, endings = "", None, _Endings()
    try:
        with _termination_raised(endings):
            parser = build_parser()
            args = parser.parse_args(argv)
            command = args.command or ""
            if not getattr(args, "handler", None):
                parser.print_help()
                return EXIT_INPUT
            with warnings.catch_warnings():
                _configure_output(args.verbose)
                check_declared_output(args)
                with claimed_declared_output(args):
                    code = int(args.handler(args) or 0)
                    endings.raise_dropped()
                    return code
    except JawportError as error:
        return _fail(f"error: {error}", error.exit_code)
    except (KeyboardInterrupt, Terminated) as ending:
        return _ended(ending)
    except ImportError as error:
        behind = ending_behind(error) or endings.last
        if behind is not None:
            return _ended(behind)
        found = missing_extra(error, f"jawport {command}".strip())
        if found is not None:
            return _fail(f"error: {found}", found.exit_code)
        return _internal(error)
    except OSError as error:
        where = error.filename or _declared_output(args)[1] if args is not None else error.filename
        where = f"{where}: " if where else ""
        return _fail(f"error: {where}{error.strerror or error}", EXIT_OUTPUT)
    except Exception as error:  # noqa: BLE001 - a bug still ends in one line (JAWPORT_TRACEBACK=1 shows it)
        behind = ending_behind(error) or endings.last
        return _internal(error) if behind is None else _ended(behind)


def _ended(ending: BaseException) -> int:
    """The one line and exit code of a command a Ctrl-C (KeyboardInterrupt) or a termination ended."""
    if isinstance(ending, Terminated):
        return _fail(f"{ending.word} ({ending.name}); no partial output was left", ending.exit_code)
    return _fail("interrupted (Ctrl-C); no partial output was left", EXIT_INTERRUPTED)


@dataclass
class _Endings:
    """The last Ctrl-C or termination raised while a command ran. A compiled library whose loading one
    stops may replace it by an error of its own that keeps no trace of it (numpy's C extension: an
    ImportError with numpy's advice); an error after one of them stands for it.

    One raised where Python cannot pass it on (a weakref callback of the import machinery, a
    ``__del__``) reaches ``sys.unraisablehook`` instead, which would print its traceback and let the
    command run on: :meth:`resend` records it and sends its signal again a moment later, from a
    timer thread, so that its handler runs where the command can unwind."""

    last: BaseException | None = None
    resending: threading.Timer | None = None

    def raise_dropped(self) -> None:
        """Raise the last Ctrl-C or termination again once the command has returned: one was raised
        while it ran, and its return says that something caught it and went on (a step that records
        its failures, whose error kept no trace of it), so the command ends as the signal meant."""
        if self.last is not None:
            raise self.last

    def resend(self, ending: KeyboardInterrupt | Terminated) -> None:
        """Record an ending Python dropped and send its signal again (once at a time)."""
        self.last = ending
        if self.resending is None or not self.resending.is_alive():
            signum = ending.signum if isinstance(ending, Terminated) else signal.SIGINT
            self.resending = threading.Timer(RESEND_DELAY_S, os.kill, (os.getpid(), signum))
            self.resending.daemon = True
            self.resending.start()

    def stop_resending(self) -> None:
        """Cancel a signal not yet sent again, and wait for one being sent (its handler may run here)."""
        if self.resending is not None:
            self.resending.cancel()
            self.resending.join()

    def raise_resent(self) -> None:
        """Raise the ending once sent again, whose handler may not have run before the handlers were
        restored: the command ends as the signal meant, whatever it did after."""
        if self.resending is not None and self.last is not None:
            raise self.last


@contextlib.contextmanager
def _termination_raised(endings: _Endings):
    """SIGTERM and SIGHUP handled as Ctrl-C is while a command runs (main thread only), then restored;
    each of them, and Ctrl-C, recorded in ``endings`` as it is raised, and sent again when it was
    raised where it could not propagate."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def raise_ending(signum, _frame):
        ending = KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)
        endings.last = ending
        raise ending

    def unraisable(report):
        if isinstance(report.exc_value, (KeyboardInterrupt, Terminated)):
            endings.resend(report.exc_value)
        else:
            previous_hook(report)

    handled = (signal.SIGINT, *Terminated.CODES) if signal.getsignal(signal.SIGINT) is signal.default_int_handler \
        else tuple(Terminated.CODES)
    previous_hook, sys.unraisablehook = sys.unraisablehook, unraisable
    previous = {signum: signal.signal(signum, raise_ending) for signum in handled}
    try:
        yield
    finally:
        try:
            endings.stop_resending()
        finally:
            sys.unraisablehook = previous_hook
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        endings.raise_resent()


def check_declared_output(args: argparse.Namespace) -> None:
    """Check the command's ``-o`` against its declared ``output_kind`` before any work."""
    kind, path = _declared_output(args)
    if kind is not None and path is not None:
        check_output(path, kind, bool(getattr(args, "force", False)))


@contextlib.contextmanager
def claimed_declared_output(args: argparse.Namespace):
    """The claim on the command's ``-o`` for its run (nothing when it declares none), and the checks
    of what it replaces, made under the claim."""
    kind, path = _declared_output(args)
    if kind is None or path is None:
        yield
        return
    with claimed_output(path):
        check_output_replaceable(path, kind)
        yield


def _declared_output(args: argparse.Namespace) -> tuple:
    return getattr(args, "output_kind", None), getattr(args, getattr(args, "output_dest", "output"), None)


def _configure_output(verbose: bool) -> None:
    """One line per warning; library deprecation notices and OpenSim's info log only with --verbose."""
    if verbose:
        from jawport.porting.engines.opensim import OPENSIM_LOG_VARIABLE

        os.environ[OPENSIM_LOG_VARIABLE] = "info"
    else:
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"jawport: warning: {one_line(message)}", file=sys.stderr)

    warnings.showwarning = show


def _fail(text: str, code: int) -> int:
    print(f"jawport: {one_line(text)}", file=sys.stderr)
    return code


def _internal(error: BaseException) -> int:
    if os.environ.get(TRACEBACK_VARIABLE):
        raise error
    detail = str(error).strip() or "no message"
    return _fail(f"internal error: {type(error).__name__}: {detail} (a bug in jawport; run with "
                 f"{TRACEBACK_VARIABLE}=1 to see the traceback)", EXIT_INTERNAL)


if __name__ == "__main__":
    sys.exit(main())
