"""The ``catchplan`` command group and its error handling.

Bad input of any kind -- a click usage error, a parameter out of range, an unreachable
request -- ends as one line on stderr and exit status 2; never a traceback.
"""

from __future__ import annotations

import sys
import warnings

import click

import catchplan
from catchplan import __version__
from catchplan.errors import CatchplanError

from .groups import OnceGroup

# the application's first act, before any command module loads numpy: the committed
# records' numerics on any x86-64 CPU (catchplan._numerics)
catchplan.pin_numerics()


def _one_line(msg: str) -> str:
    return "; ".join(line.strip() for line in str(msg).splitlines() if line.strip())


def _sigterm_as_interrupt() -> None:
    """SIGTERM (what ``timeout`` and batch schedulers send) ends a command as Ctrl-C does:
    files being written are left as they were, pool workers are ended, exit status 130."""
    import signal
    import threading

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, interrupt)


class CatchplanGroup(OnceGroup):
    """A group whose ``main`` turns bad input into one line and exit status 2, and that
    refuses an option given twice where only one value is taken."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        _sigterm_as_interrupt()
        if sys.stdout is None:  # closed by the shell (``>&-``): refuse before any work
            click.echo("catchplan: error: cannot write the output: standard output is closed",
                       err=True)
            if standalone_mode:
                sys.exit(2)
            return 2
        try:
            with warnings.catch_warnings():
                # numpy's overflow and invalid-value warnings are not for the user's screen:
                # every result is checked, and bad input gets its own one-line message
                warnings.simplefilter("ignore", RuntimeWarning)
                rv = super().main(args=args, prog_name=prog_name or "catchplan",
                                  complete_var=complete_var, standalone_mode=False, **extra)
            code = rv if isinstance(rv, int) else 0
        except click.exceptions.NoArgsIsHelpError as exc:
            click.echo(exc.ctx.get_help() if exc.ctx else str(exc), err=True)
            code = 2
        except click.UsageError as exc:
            hint = f" (see `{exc.ctx.command_path} --help`)" if exc.ctx and exc.ctx.parent else ""
            click.echo(f"catchplan: error: {_one_line(exc.format_message())}{hint}", err=True)
            code = 2
        except CatchplanError as exc:
            click.echo(f"catchplan: error: {_one_line(str(exc))}", err=True)
            code = 2
        except click.ClickException as exc:
            click.echo(f"catchplan: error: {_one_line(exc.format_message())}", err=True)
            code = exc.exit_code
        except click.Abort:
            click.echo("catchplan: aborted", err=True)
            code = 130
        except BrokenPipeError:
            code = 0
        if standalone_mode:
            sys.exit(code)
        return code


@click.group(cls=CatchplanGroup,
             context_settings=dict(help_option_names=["-h", "--help"], max_content_width=100))
@click.version_option(__version__, "--version", prog_name="catchplan")
def cli() -> None:
    """Design and validate dynamic active catching with a high-speed multifingered hand.

    Implements Namiki & Ishikawa's active catch: the finger hits the falling target to
    steer it into the grasp. Units: --D in cm and angles in degrees; --set and config
    files in SI (m, kg, s, rad). Data go to stdout, messages to stderr; bad input exits
    with status 2.
    """


def _register() -> None:
    # the engines' own settings (``mujoco.*``) are parameters of every command; the registry
    # imports no engine's package
    import catchplan.validation.engines  # noqa: F401

    from . import (derive_cmd, design_cmd, export_cmd, fit_cmd, hand_cmd, models_cmd, params_cmd,
                   plot_cmd, referee_cmd, sweep_cmd, table_cmd, validate_cmd)

    for mod in (table_cmd, plot_cmd, validate_cmd, sweep_cmd, design_cmd, referee_cmd, hand_cmd,
                derive_cmd, params_cmd, fit_cmd, models_cmd, export_cmd):
        cli.add_command(mod.command)


_register()


def main(argv=None) -> None:
    """Console-script entry point."""
    cli.main(args=argv, prog_name="catchplan")
