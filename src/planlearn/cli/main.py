"""The ``planlearn`` command: ``gait …``, ``terrain …``, ``plot …``, ``report``, ``check-gl``, ``robot …`` and ``demo``.

Every handler returns an exit code. Expected failures — a :class:`~planlearn.errors.PlanlearnError` (bad input, an
infeasible plan, no GL, an output another run holds) or a file-system ``OSError`` — are printed as one line naming
the input and the cause, exit status 2; bad option values are refused by argparse before any work (exit 2); an
interruption — Ctrl-C, SIGTERM, SIGHUP or SIGQUIT — exits 128 + the signal (130 for Ctrl-C; what was written so far is
complete and a rerun resumes it). Only a bug prints a traceback,
and says it is one (exit 1).
"""

from __future__ import annotations

import argparse
import os
import platform
import signal
import sys
import traceback
from collections.abc import Sequence

from planlearn._version import __version__
from planlearn.errors import PlanlearnError, exit_code, interruption
from planlearn.interrupts import ENDING_SIGNALS, Interrupts

INTERRUPTED = "planlearn: interrupted ({}); files written so far are complete and a rerun resumes them"


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that shows every option's default (unless its help already says it, or it is a plain on/off flag)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        plain_flag = isinstance(
            action, argparse._StoreTrueAction | argparse._StoreFalseAction | argparse._StoreConstAction
        )
        if (not action.option_strings or plain_flag or action.default is argparse.SUPPRESS
                or "default" in text.lower()):  # fmt: skip
            return text
        expected = getattr(action.type, "expected", None)  # a Number's range, where the help does not show one
        if isinstance(expected, str) and "[" not in text:
            text = f"{text} [{expected.removeprefix('a ').replace('%', '%%')}]"
        return f"{text} (default: {shown_default(action)})".replace("%(default)", "%%(default)")


def shown_default(action: argparse.Action) -> str:
    """An option's default as ``--help`` shows it: ``none``, ``on``/``off`` for a switch, a list space-separated."""
    value = action.default
    if isinstance(action, argparse.BooleanOptionalAction):
        return "on" if value else "off"
    if value is None:
        return "none"
    if isinstance(value, list | tuple):
        return " ".join(map(str, value))
    return str(value).replace("%", "%%")


def with_defaults_shown(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """``parser`` and every sub-command's parser below it, formatted by :class:`DefaultsFormatter`."""
    parser.formatter_class = DefaultsFormatter
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                with_defaults_shown(sub)
    return parser


def build_parser() -> argparse.ArgumentParser:
    # The command modules load here, inside main's error handling (an interrupt during imports is handled too).
    from planlearn.cli.demo import add_demo_parser
    from planlearn.cli.gait import add_gait_parser
    from planlearn.cli.interop import add_terrain_interop_parsers
    from planlearn.cli.robot import add_robot_parser
    from planlearn.cli.ros import add_ros_parser
    from planlearn.cli.terrain import add_terrain_parser
    from planlearn.cli.viz import add_viz_parsers

    parser = argparse.ArgumentParser(prog="planlearn", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"planlearn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    add_gait_parser(sub)
    terrain = add_terrain_parser(sub)
    add_terrain_interop_parsers(terrain)
    add_viz_parsers(sub)
    add_robot_parser(sub)
    add_ros_parser(sub)
    add_demo_parser(sub)
    return with_defaults_shown(parser)


def command() -> int:
    """The ``planlearn`` executable and ``python -m planlearn``: :func:`main`, then the ending signals ignored while
    the interpreter shuts down. The command has finished and its output is complete; a Ctrl-C or SIGTERM in the
    shutdown would otherwise end the process by signal, with no message. (Not in ``main``: tests call it in their own
    process.)"""
    code = main()
    for sig in ENDING_SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    try:
        sys.stdout.flush()  # what is still buffered: a reader gone now is no error either
    except BrokenPipeError:
        _quiet_stdout()
    return code


def _quiet_stdout() -> None:
    """Point stdout at /dev/null: the interpreter's last flush would otherwise fail on the closed pipe again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


# What MuJoCo's import accepts as MUJOCO_GL (its rendering/classic/gl_context.py): anything else makes every
# ``import mujoco`` raise, so it is refused here in one line before any command imports it.
_GL_OFF = ("disable", "disabled", "off", "false", "0")
_GL_ON = ("enable", "enabled", "on", "true", "1", "glfw", "")
_GL_PLATFORM = {"Linux": ("glx", "egl", "osmesa"), "Windows": ("wgl",), "Darwin": ("cgl",)}


def gl_setting_problem(value: str | None, system: str | None = None) -> str | None:
    """Why MuJoCo would refuse ``MUJOCO_GL=value`` at import (None: it accepts it)."""
    chosen = (value or "").lower().strip()
    platform_gl = _GL_PLATFORM.get(system or platform.system(), ())
    if chosen in _GL_OFF or chosen in _GL_ON + platform_gl:
        return None
    usable = ", ".join((*platform_gl, "glfw"))
    return (f"MUJOCO_GL={value} is not a GL back-end MuJoCo knows: use one of {usable}, `off` to turn rendering "
            "off, or unset it (then `planlearn check-gl` says which work here)")  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    problem = gl_setting_problem(os.environ.get("MUJOCO_GL"))
    if problem is not None:
        print(f"planlearn: error: {problem}", file=sys.stderr)
        return 2
    with Interrupts() as interrupts:
        try:
            try:
                args = _parse(argv, interrupts)
            except OSError as exc:  # an option's path the system refuses to look at (a name too long, a link loop)
                print(_os_error(exc), file=sys.stderr)
                return 2
            return _run(args, interrupts)
        except KeyboardInterrupt as exc:
            interrupts.seen()
            cause = interrupts.error() if interrupts.pending else exc  # a library may raise a plain one for it
            print(INTERRUPTED.format(interruption(cause)), file=sys.stderr)
            return exit_code(cause)


def _parse(argv: Sequence[str] | None, interrupts: Interrupts) -> argparse.Namespace:
    try:
        return build_parser().parse_args(argv)  # imports the command modules: numpy, z3, MuJoCo …
    except Exception:
        if (
            interrupts.pending
        ):  # a Ctrl-C inside a C extension's import surfaces as "ImportError: initialization failed"
            raise interrupts.error() from None
        raise


def _run(args: argparse.Namespace, interrupts: Interrupts) -> int:
    try:
        code = int(args.handler(args))
    except PlanlearnError as exc:  # bad input, an infeasible plan, no GL, a locked output: the user can act
        print(f"planlearn: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`| head`): not an error, as for any Unix tool
        _quiet_stdout()
        return 128 + signal.SIGPIPE if hasattr(signal, "SIGPIPE") else 1
    except OSError as exc:  # the file system refused: a full disk, a permission, a path that went away
        print(_os_error(exc), file=sys.stderr)
        return 2
    except Exception:
        if interrupts.pending:  # a Ctrl-C that a library turned into another error (ctypes does)
            raise interrupts.error() from None
        traceback.print_exc()  # anything else is planlearn's fault: say so, with the traceback to report
        print("planlearn: this is a bug in planlearn (the traceback above says where); please report it",
              file=sys.stderr)  # fmt: skip
        return 1
    if interrupts.pending:  # the interrupt was lost (in a destructor) and the command finished anyway
        raise interrupts.error()
    return code


def _os_error(exc: OSError) -> str:
    """One line for what the file system refused, naming the file (a long name clipped, as it is not the point)."""
    name = str(exc.filename) if exc.filename else ""
    shown = name if len(name) <= 120 else f"{name[:60]}…{name[-40:]} ({len(name)} characters)"
    return f"planlearn: error: {shown + ': ' if shown else ''}{exc.strerror or exc}"
