"""The shared Typer application, its options and its error handling.

Every command takes numbers as text and checks them with
:mod:`underact.validation`, so bad input is one line naming the flag and the
allowed range (exit code 2), never a traceback or a formatted box. Options
shared by several commands are defined once here, so each has one name, one
short flag and one help text everywhere.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

try:  # typer >= 0.22 carries its own copy of click
    from typer._click import exceptions as click_exceptions
except ImportError:  # pragma: no cover - older typer on click
    from click import exceptions as click_exceptions  # type: ignore[no-redef]

from .. import __version__
from ..backends import STOP
from ..core.options import CONTACT_LAWS, DEFAULT_MECHANICS, MECHANICS, SCENARIOS
from ..errors import Interrupted, InvalidParameterError, UnderactError
from ..validation import LIMITS, check_jobs, flag_for
from ._signals import EXIT_INTERRUPTED, interruptible, report

#: Commands in the order a user meets them: one grasp, a sweep, its quality,
#: the recommendation, a design of one's own, the paper, the physics check.
ORDER = ("grasp", "sweep", "quality", "best", "design", "reproduce", "crosscheck", "export-mjcf",
         "explore")
#: The module of :mod:`underact.cli` that defines each command. The console script imports a
#: command's module only when that command runs (or ``--help`` lists it): start-up then costs
#: the imports of one command, not those of every command (scipy, matplotlib, xarray, ...).
COMMAND_MODULES = {"grasp": "grasp", "sweep": "sweep", "quality": "sweep", "best": "sweep",
                   "design": "design", "reproduce": "reproduce", "crosscheck": "crosscheck",
                   "export-mjcf": "export_mjcf", "explore": "explore"}
#: The first paragraph of each command's help, which ``underact --help`` lists without
#: importing the commands' modules (a test checks that each is its command's).
SUMMARIES = {
    "grasp": "Simulate one quasi-static grasp (Dollar & Howe 2011, Section 2): the paper's hand on "
             "a circle, or any hand on any object with --object, --palm-width, --link-lengths, "
             "--stiffnesses, --torque-ratios, finger 2's --rest-angles2... or three rest angles "
             "(the contact engine).",
    "sweep": "Simulate the grasp over a grid of object sizes, offsets and torque ratios.",
    "quality": "Compute the quality measures Q_FRu, Q_xcmax and Q of a sweep (Section 3.1.1).",
    "best": "Print the recommended torque ratio and target per object size.",
    "design": "Search the hand design with the best grasp quality on a set of objects "
              "(Section 3.1.1).",
    "reproduce": "Reproduce the paper: sweeps, Figures 9-14, a grasp gallery, the claims, "
                 "report.md/html.",
    "crosscheck": "Compare the model with a MuJoCo simulation of the same hand.",
    "export-mjcf": "Write the hand (joint springs, tendons with the pulley ratios, motors) and "
                   "its fixed object as MJCF.",
    "explore": "Explore grasps interactively: controls, the grasp and its forces, the force map "
               "(Bokeh).",
}


def _one_line(text: str) -> str:
    return " ".join(text.split())


class OrderedGroup(TyperGroup):
    """Lists the commands in :data:`ORDER`; every error is one line on stderr, exit code 2.

    A command's module is imported when the command is looked up
    (:data:`COMMAND_MODULES`); the list of ``--help`` shows :data:`SUMMARIES`.
    """

    _listing = False

    def list_commands(self, ctx: typer.Context) -> list[str]:  # type: ignore[override]
        known = [c for c in ORDER if c in self.commands or c in COMMAND_MODULES]
        return known + sorted(set(self.commands) - set(known))

    def get_command(self, ctx: typer.Context, cmd_name: str) -> Any:  # type: ignore[override]
        if cmd_name not in self.commands and cmd_name in COMMAND_MODULES:
            if self._listing:
                return typer.core.TyperCommand(cmd_name, help=SUMMARIES[cmd_name])
            # A command not imported yet: import its module, which registers it on the Typer
            # app, and take its click command from the app built again.
            from importlib import import_module

            import_module(f"{__package__}.{COMMAND_MODULES[cmd_name]}")
            built = typer.main.get_command(app)
            command = getattr(built, "commands", {}).get(cmd_name)
            if command is not None:
                self.add_command(command, cmd_name)
        return super().get_command(ctx, cmd_name)

    def format_commands(self, ctx: typer.Context, formatter: Any) -> None:  # type: ignore[override]
        self._listing = True
        try:
            super().format_commands(ctx, formatter)
        finally:
            self._listing = False

    def resolve_command(self, ctx: typer.Context, args: list[str]) -> Any:  # type: ignore[override]
        if args and args[0] not in self.commands and args[0] not in COMMAND_MODULES:
            # not a command: import them all, so the error suggests the nearest names
            for name in COMMAND_MODULES:
                self.get_command(ctx, name)
        return super().resolve_command(ctx, args)

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             windows_expand_args: bool = True, **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, windows_expand_args, **extra)
        try:
            code = super().main(args, prog_name or "underact", complete_var, False,
                                windows_expand_args, **extra)
        except click_exceptions.NoArgsIsHelpError as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("underact: interrupted", err=True)
            sys.exit(130)
        except click_exceptions.ClickException as exc:
            typer.echo(f"underact: error: {_one_line(exc.format_message())}", err=True)
            sys.exit(exc.exit_code)
        except UnderactError as exc:
            typer.echo(f"underact: error: {_one_line(str(exc))}", err=True)
            sys.exit(2)
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    name="underact",
    help="Design compliant, underactuated robot hands (Dollar & Howe 2011 grasp model). "
         "Units: lengths in link lengths l, torques in k1, forces in k1/l, angles in degrees.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    cls=OrderedGroup,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"underact {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """underact: grasp simulation, sweeps, quality measures and the paper's figures."""


def fail(message: str, code: int = 2) -> None:
    """Print ``message`` on one line to stderr and exit with ``code``."""
    typer.echo(f"underact: error: {_one_line(message)}", err=True)
    raise typer.Exit(code)


#: Notes of the running command, printed once its input has passed every check.
_NOTES: list[str] = []


def note(message: str) -> None:
    """A one-line note for stderr, printed when the command's checks pass (:func:`cli_errors`):
    a refused command prints its one error line and nothing else."""
    _NOTES.append(message)


def _flush_notes() -> None:
    for message in _NOTES:
        typer.echo(f"underact: note: {message}", err=True)
    _NOTES.clear()


@contextmanager
def cli_errors(flags: Mapping[str, str] | None = None) -> Iterator[None]:
    """Turn bad input into a one-line error naming the CLI flag, and exit code 2.

    ``flags`` maps API parameter names to this command's flags where they
    differ from :func:`underact.validation.flag_for`.
    """
    try:
        yield
    except InvalidParameterError as exc:
        _NOTES.clear()
        fail(str(InvalidParameterError(flag_for(exc.name, flags), exc.value, exc.allowed)))
    except (UnderactError, OSError, ImportError) as exc:
        _NOTES.clear()
        fail(str(exc))
    except BaseException:
        _NOTES.clear()
        raise
    _flush_notes()


def jobs_option(jobs: int | None) -> int | None:
    """``--jobs``: None (all cores) or an integer >= 1; above the cores, capped with a note."""
    if jobs is None:
        return None
    capped, message = check_jobs(jobs, "--jobs")
    if message:
        note(message)
    return capped


def check_mechanics(value: str) -> str:
    """``--mechanics``: one of :data:`underact.core.options.MECHANICS`."""
    if value not in MECHANICS:
        raise InvalidParameterError("--mechanics", value, f"one of {', '.join(MECHANICS)}")
    return value


def check_contact_law(value: str, robust: bool = False) -> str:
    """``--contact-law``: one of :data:`underact.core.options.CONTACT_LAWS` (or ``robust``
    where a sweep over both laws is read)."""
    allowed = CONTACT_LAWS + (("robust",) if robust else ())
    if value not in allowed:
        raise InvalidParameterError("--contact-law", value, f"one of {', '.join(allowed)}")
    return value


#: Help of every numeric model option, by key of :data:`underact.validation.LIMITS`:
#: one text whatever the command.
HELP = {
    "object_radius": "Object radius r/l [l], in {} and below half the fingertip gap.",
    "torque_ratio": "Torque ratio tau_r/k_r [-], in {}.",
    "stiffness_ratio": "Stiffness ratio k_r = k2/k1 [-], in {}.",
    "friction": "Coefficient of friction mu [-], in {}.",
    "skin_stiffness": "Skin stiffness k_s [k1/l^2], in {}.",
    "force_limit": "Limit on the unbalanced force F_Ru l/k1 [k1/l], in {}.",
    "travel": "Forward travel y/l after first contact [l], in {}; scenario 1a only.",
}
#: Short flags, the same in every command that has the option.
SHORT = {"object_radius": "-r"}


def number(key: str, metavar: str = "NUMBER") -> Any:
    """The option of numeric parameter ``key``: its flag, short flag and help everywhere.

    ``metavar`` is ``NUMBER`` for one value, ``GRID`` where a list or range is taken.
    """
    names = [LIMITS[key].flag] + ([SHORT[key]] if key in SHORT else [])
    return typer.Option(*names, metavar=metavar, help=HELP[key].format(LIMITS[key].interval))


Out = Annotated[Path, typer.Option("--out", "-o", metavar="FILE", help="Output file, .nc or .zarr.")]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")]
Jobs = Annotated[int | None, typer.Option(
    "--jobs", "-j", metavar="N",
    help="Worker processes (default: all cores; more than the cores is capped).")]
Mechanics = Annotated[str, typer.Option(
    "--mechanics", metavar="NAME",
    help=f"Grasp mechanics: {', '.join(MECHANICS)}.")]
ContactLaw = Annotated[str, typer.Option(
    "--contact-law", metavar="NAME",
    help="Tangential contact law of the contact engine: skin (the paper's elastic skin, sticking "
         "inside its friction cone) or creep (no tangential force: the quasi-static limit of "
         "regularised friction, as MuJoCo's soft contacts).")]
Scenario = Annotated[str, typer.Option(
    "--scenario", metavar="NAME", help=f"Grasp scenario (Section 2.2): {', '.join(SCENARIOS)}.")]
RestAngles = Annotated[str, typer.Option(
    "--rest-angles", metavar="PHI1,PHI2",
    help=f"Rest angles phi1,phi2 [deg]: proximal link from the palm line in {LIMITS['phi1'].interval}, "
         f"distal relative to it in {LIMITS['phi2'].interval}, fingertips apart.")]
SideContact = Annotated[str, typer.Option(
    "--side-contact", metavar="RULE", help="Link 4 touching along its side before link 3: fail or "
                                           "wrap (OPEN-QUESTIONS 4).")]
DistalForce = Annotated[str, typer.Option(
    "--distal-force", metavar="RULE", help="Distal normal force with two links in contact: derived "
                                           "or paper (OPEN-QUESTIONS 9).")]


@contextmanager
def stoppable(message: str = "interrupted") -> Iterator[None]:
    """Run a command's work so that SIGINT/SIGTERM stop it cleanly: one line, exit 130.

    The work's own cleanup (terminating worker processes) runs first; an
    :class:`~underact.errors.Interrupted` carries the line to print.
    """
    try:
        with interruptible():
            yield
    except KeyboardInterrupt as exc:
        report(str(exc) if isinstance(exc, Interrupted) else message)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except Exception:
        # A KeyboardInterrupt raised inside library code can come out as another error
        # (a SystemError from a compiled callback, a RuntimeError from class creation);
        # once a stop was requested, any error is the interrupt's.
        if not STOP.is_set():
            raise
        report(message)
        raise typer.Exit(EXIT_INTERRUPTED) from None


def run(argv: Sequence[str] | None = None) -> None:
    """Run the app (see :class:`OrderedGroup` for the error handling)."""
    app(args=list(argv) if argv is not None else None, prog_name="underact")


def main() -> None:
    """Console-script entry point (see :func:`underact.cli.main`)."""
    from . import main as cli_main

    cli_main()


__all__ = ["DEFAULT_MECHANICS", "app", "cli_errors", "fail", "main", "note", "run", "stoppable"]
