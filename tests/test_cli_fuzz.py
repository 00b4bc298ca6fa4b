"""A fuzz test of the command line: random argument lists for every command but crosscheck.

Hypothesis draws argument lists for grasp, sweep, quality, best, design,
export-mjcf, explore and reproduce, mixing valid values (often: a share of
the runs is accepted and does its work) with numbers of every magnitude and
sign, NaN, infinities, text, malformed ranges and odd option combinations.
Whatever the input, a command must end with exit code 0 or 2, print no
traceback, print exactly one non-empty error line on exit code 2 that names
an option or argument of that command (or the file it was given), and print
no NaN or infinity on exit code 0 (undefined values are said in words). The
grid limit is lowered to 3,000 grasps so that every accepted sweep stays fast
and every larger one exercises the refusal; design searches start from a
budget of two designs. ``explore`` runs with its server replaced by one that
announces its address and returns, ``reproduce`` with its pipeline replaced by
one that returns an empty result: both are checked up to where the work
starts.
"""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from unittest import mock

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.main import get_command
from typer.testing import CliRunner

from underact import validation
from underact.cli import app

runner = CliRunner()
#: Grid limit during the fuzz test [grasps].
FUZZ_MAX_GRASPS = 3000
NAN_OR_INF = re.compile(r"\b(nan|inf|infinity)\b", re.IGNORECASE)

WEIRD = ["0", "-0", "1e-300", "-1e-300", "1e300", "1e308", "5e-324", "nan", "NaN", "inf", "-inf",
         "abc", "", " ", "1e", "0x10", "--", "1;2", "1,,2", ",", ":", "::", "1:2", "1:2:3:4",
         "0.1:0.9:1e-12", "0.1:0.9:0", "0.9:0.1:0.1", "0:1:-0.1", "0:1:nan", "-1:1:0.5",
         "1e-3", "1e3", "1000.0001", "10", "2", "1.999", "-1", "4", "5", "1e6", "1e9"]


def numbers() -> st.SearchStrategy[str]:
    """Text of numbers of every magnitude and sign, special values and junk."""
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(-10**30, 10**30).map(str),
        st.sampled_from(WEIRD),
        st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=6),
    )


def grids(valid: list[str]) -> st.SearchStrategy[str]:
    """Valid grids of the option (often), or anything (a range, a list, a number)."""
    ranges = st.builds(lambda a, b, c: f"{a}:{b}:{c}", numbers(), numbers(), numbers())
    lists = st.lists(numbers(), min_size=1, max_size=3).map(",".join)
    valid_values = st.sampled_from(valid)
    return st.one_of(valid_values, valid_values, valid_values, valid_values, valid_values,
                     numbers(), ranges, lists)


OBJECTS = st.one_of(st.sampled_from(["circle:0.5", "ellipse:0.6,0.35,20", "polygon:6,0.5", "square:0.4",
                                     "0.5", "polygon:3.99,0.5", "polygon:100000,0.5", "polygon:1000,0.5",
                                     "square:-1", "ellipse:0.5", "blob:1", ""]),
                    st.builds(lambda kind, values: f"{kind}:{values}",
                              st.sampled_from(["circle", "ellipse", "polygon", "square"]),
                              st.lists(numbers(), min_size=1, max_size=3).map(",".join)))


HAND = {
    "--torque-ratio": grids(["1", "0.5", "2", "0.5,1.5", "0.5:2:0.5", "1e-3", "1e3"]),
    "--rest-angles": grids(["25,45", "30,30", "10,0", "60,20", "89,0.5", "100,0.5", "89,89", "25"]),
    "--stiffness-ratio": grids(["1", "0.5", "3"]),
    "--friction": grids(["2", "0", "0.5", "10"]),
    "--skin-stiffness": grids(["1000", "10", "1e9"]),
    "--force-limit": grids(["1", "0.1", "1e-6", "1e6"]),
    "--scenario": st.sampled_from(["1", "1a", "2", "2b", "3", "1,2", "1,1a", "", "1,1"]),
    "--mechanics": st.sampled_from(["paper", "contacts", "newton", ""]),
    "--side-contact": st.sampled_from(["fail", "wrap", "both", "fail,wrap", "roll"]),
    "--distal-force": st.sampled_from(["derived", "paper", "both", "derived,paper"]),
    "--travel": grids(["0", "0.05", "0.09", "2"]),
}
GRASP = {
    **HAND,
    "--radius": grids(["0.5", "0.1", "0.9", "1.2", "1.3", "2"]),
    "--xc": grids(["0", "0.1", "-0.2", "0.5", "1.7", "1.8"]),
    "--link-length": grids(["0.075", "0", "0.2"]),
    "--proximal-stiffness": grids(["0.1", "0", "1"]),
    "--json": st.none(),
    "--bogus": numbers(),
    # any hand and object (underact.hands.grasp)
    "--object": OBJECTS,
    "--palm-width": grids(["0", "0.3", "4", "-1"]),
    "--link-lengths": grids(["1,1", "0.7,0.7,0.6", "1,0"]),
    "--stiffnesses": grids(["1,1", "1,2", "1,1,1"]),
    "--torque-ratios": grids(["1", "1.5", "1,1"]),
    "--rest-angles2": grids(["30,40", "25,30,30"]),
    "--link-lengths2": grids(["1.2,0.9", "1,1,1"]),
}
SWEEP = {
    **HAND,
    "--radius": grids(["0.5", "0.3,0.9", "0.1:0.9:0.4", "2", "1.3"]),
    "--xc-step": grids(["0.25", "0.1", "0.05", "1e-6"]),
    "--xc-stop": grids(["0.5", "1", "0", "3.9", "4"]),
    "--jobs": st.sampled_from(["1", "2", "16", "0", "-1", "two", "1.5"]),
    "--backend": st.sampled_from(["serial", "process", "gpu"]),
    "--dask-address": st.sampled_from(["tcp://127.0.0.1:1", ""]),
    "--quiet": st.none(),
}
READ = {
    "--sigma": grids(["1.5", "0.1", "1.5,0.5,0.1", "1e300", "0"]),
    "--targets": grids(["0:0.4:0.1", "0", "0,0.2", "5", "1.2", "-0.3"]),
    "--range-rule": st.sampled_from(["envelope", "strict", "loose"]),
    "--mechanics": st.sampled_from(["paper", "contacts", "x"]),
}


def bounds(valid: list[str]) -> st.SearchStrategy[str]:
    """Valid bounds of a design variable (often), or anything."""
    valid_values = st.sampled_from(valid)
    pairs = st.builds(lambda a, b: f"{a}:{b}", numbers(), numbers())
    return st.one_of(valid_values, valid_values, valid_values, numbers(), pairs)


def small(valid: list[str]) -> st.SearchStrategy[str]:
    """Small valid counts (often), or junk: never a count that makes a valid run long."""
    junk = st.sampled_from(["0", "-1", "x", "1.5", "", "1e3x", "99999999999999999999999"])
    return st.one_of(st.sampled_from(valid), st.sampled_from(valid), junk)


DESIGN = {
    "--radius": grids(["0.5", "0.4,0.6", "0.4:0.6:0.2", "1.3", "2"]),
    "--objects": st.one_of(OBJECTS, st.sampled_from(["circle:0.4,circle:0.6", "ellipse:0.5,0.3;0.4",
                                                     "0.4,0.6", ";", ","])),
    "--weights": grids(["1", "1,3", "1e308,1e308", "2,0", "-1,1"]),
    "--sigma": grids(["0.3", "0.5", "1e-3", "0"]),
    "--scenario": st.sampled_from(["1", "1a", "2", "2b", "3", ""]),
    "--torque-ratio": bounds(["0.6:1.2", "1", "3:0.2", "0:2", "1:2:3"]),
    "--rest-proximal": bounds(["25", "20:30", "80", "0:30"]),
    "--rest-distal": bounds(["45", "40:50", "100", "180"]),
    "--stiffness-ratio": bounds(["1", "0.5:2", "0"]),
    "--link-ratio": bounds(["1", "0.8:1.2", "0.01"]),
    "--palm-width": bounds(["0", "0:0.3", "-1"]),
    "--target": bounds(["0", "0:0.2", "5"]),
    "--seed": small(["0", "1", "7"]),
    "--coarse": small(["1", "2"]),
    "--budget": small(["2", "3"]),
    "--method": st.sampled_from(["Nelder-Mead", "Powell", "bfgs"]),
    "--xc-step": grids(["0.1", "0.05", "0.5"]),
    "--range-weight": grids(["0.5", "0", "1", "2"]),
    "--range-rule": st.sampled_from(["envelope", "strict", "loose"]),
    "--jobs": small(["1"]),
    "--slices": small(["0", "2"]),
    "--link-length": grids(["0.05", "20", "0"]),
    "--force-budget": grids(["20", "0", "1e6"]),
    "--quiet": st.none(),
}
EXPORT = {
    "--radius": grids(["0.5", "0.3", "1.3", "0"]),
    "--xc": grids(["0", "0.1", "-0.2", "1.9"]),
    "--object": OBJECTS,
    "--torque-ratio": grids(["1", "2", "0"]),
    "--rest-angles": grids(["25,45", "30,30", "25,30,30", "89,89", "25"]),
    "--stiffness-ratio": grids(["1", "0.5"]),
    "--link-lengths": grids(["1,1", "0.7,0.7,0.6", "1,0"]),
    "--stiffnesses": grids(["1,1", "1,2"]),
    "--torque-ratios": grids(["1", "1.5", "1,1"]),
    "--palm-width": grids(["0", "0.3", "-1"]),
    "--rest-angles2": grids(["30,40", "25,30,30"]),
    "--link-lengths2": grids(["1.2,0.9"]),
    "--friction": grids(["2", "0.5", "-1"]),
    "--scenario": st.sampled_from(["1", "1a", "2", "2b", "3", ""]),
    "--link-length": grids(["0.075", "0.05", "0", "20"]),
    "--proximal-stiffness": grids(["0.1", "1", "0"]),
}
EXPLORE = {
    "--host": st.sampled_from(["127.0.0.1", "localhost", "::1", "0.0.0.0", "", " ", " 127.0.0.1"]),
    "--port": st.one_of(st.sampled_from(["0", "5006", "65535", "-1", "65536", "x", "1.5"]), numbers()),
    "--no-browser": st.none(),
}
REPRODUCE = {
    "--quick": st.none(),
    "--quiet": st.none(),
    "--jobs": st.sampled_from(["1", "2", "16", "0", "-1", "two", "1.5"]),
    "--mechanics": st.sampled_from(["paper", "contacts", "newton", ""]),
}
#: Options of each command.
OPTIONS = {"grasp": GRASP, "sweep": SWEEP, "quality": READ, "best": READ, "design": DESIGN,
           "export-mjcf": EXPORT, "explore": EXPLORE, "reproduce": REPRODUCE}


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Input files of quality and best: sweeps (normal, no success, one size), a quality file, junk."""
    folder = tmp_path_factory.mktemp("fuzz")
    grid = ["--xc-step", "0.05", "--xc-stop", "0.6", "--torque-ratio", "0.5:2:0.5", "-q"]
    made = {"sweep": ["-r", "0.3,0.9", *grid], "nosuccess": ["-r", "0.5", *grid, "--force-limit", "1e-6"],
            "norange": ["-r", "0.5", "--torque-ratio", "1000", "--xc-step", "0.1", "-q"]}
    out = {}
    for name, args in made.items():
        out[name] = folder / f"{name}.nc"
        assert runner.invoke(app, ["sweep", "-o", str(out[name]), *args]).exit_code == 0
    out["quality"] = folder / "q.nc"
    assert runner.invoke(app, ["quality", str(out["sweep"]), "-o", str(out["quality"])]).exit_code == 0
    out["junk"] = folder / "junk.nc"
    out["junk"].write_text("not a NetCDF file")
    out["missing"] = folder / "missing.nc"
    out["folder"] = folder
    return out


#: A small design search: one size, the torque ratio free, two designs; drawn options override it.
DESIGN_BASE = ["--torque-ratio", "0.6:1.2", "--rest-proximal", "25", "--rest-distal", "45",
               "--link-ratio", "1", "--coarse", "1", "--budget", "2", "--xc-step", "0.1", "-q"]


@st.composite
def command_lines(draw: st.DrawFn, files: dict[str, Path]) -> list[str]:
    command = draw(st.sampled_from(sorted(OPTIONS)))
    options = OPTIONS[command]
    args = [command]
    folder = files["folder"]
    if command in ("quality", "best"):
        args.append(str(files[draw(st.sampled_from(["sweep", "nosuccess", "norange", "quality", "junk",
                                                   "missing"]))]))
    elif command == "sweep":  # a small grid first; drawn options override it
        args += ["-r", "0.5", "--xc-step", "0.25", "--torque-ratio", "1", "-q", "--backend", "serial"]
    elif command == "design":
        args += DESIGN_BASE + (["--radius", "0.5"] if draw(st.booleans()) else ["--objects", "0.5"])
    elif command == "export-mjcf":
        name = draw(st.sampled_from(["h.xml", "h.xml", "H.XML", "h.txt", "h", "nofolder/h.xml"]))
        args.append(str(folder / f"{draw(st.integers(0, 3))}-{name}"))
    if command in ("sweep", "quality"):
        name = draw(st.sampled_from(["out.nc", "out.zarr", "out.txt", "nofolder/out.nc"]))
        args += ["-o", str(folder / f"{draw(st.integers(0, 3))}-{name}")]
    if command in ("design", "reproduce") and draw(st.integers(0, 3)) == 0:
        name = draw(st.sampled_from(["hand", "nofolder/hand", "junk.nc"]))
        args += ["-o", str(folder / name) if name == "junk.nc" else str(folder / f"{command}-{name}")]
    for flag in draw(st.lists(st.sampled_from(sorted(options)), max_size=4)):
        value = draw(options[flag])
        args += [flag] if value is None else [flag, value]
    return args


def names_of(command: str) -> list[str]:
    """The options (long and short) and argument names of ``command``: what its errors name."""
    from underact.cli import _commands

    del _commands
    click_command = get_command(app).commands[command]  # type: ignore[attr-defined]
    names = []
    for param in click_command.params:
        if param.param_type_name == "argument":
            names.append(param.metavar or param.name.upper())
        else:
            names += [*param.opts, *param.secondary_opts]
    return names


def _serve(host: str, port: int, *, open_browser: bool, announce: Any) -> None:
    """The explorer's server as far as its address: announce it, return at once."""
    announce(f"serving on http://{host}:{port}")


def _reproduce(out: Path, **kwargs: Any) -> SimpleNamespace:
    """The paper's pipeline, stopped before its work: an empty result."""
    return SimpleNamespace(reused={}, figures={}, out=out, seconds=0.0, claims={},
                           report_md=out / "report.md")


def check_command_line(args: list[str]) -> None:
    with mock.patch.object(validation, "MAX_GRASPS", FUZZ_MAX_GRASPS), \
            mock.patch("underact.explore.server.serve", _serve), \
            mock.patch("underact.paper.pipeline.reproduce", _reproduce), \
            mock.patch("underact.paper.report.tally", lambda claims: "0 claims"):
        result = runner.invoke(app, args)
    event(f"{args[0]} exit {result.exit_code}")
    context = f"underact {' '.join(args)!r}\nstdout: {result.stdout}\nstderr: {result.stderr}"
    assert result.exit_code in (0, 2), f"exit {result.exit_code}: {result.exception!r}\n{context}"
    assert result.exception is None or isinstance(result.exception, SystemExit), context
    assert "Traceback" not in result.stdout + result.stderr, context
    if result.exit_code == 2:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("underact: error: ") and len(lines[0]) > 17, context
        named = names_of(args[0]) + [a for a in args[1:] if "/" in a]
        assert any(name in lines[0] for name in named), f"names no option of {args[0]}\n{context}"
    else:
        assert not NAN_OR_INF.search(result.stdout), context


FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                       HealthCheck.data_too_large])


#: Examples of the default suite's fuzz test and of the slow one (the default's are the first
#: of the slow one's: the draws are derandomised).
FUZZ_EXAMPLES, SLOW_FUZZ_EXAMPLES = 60, 2000


@settings(FUZZ, max_examples=FUZZ_EXAMPLES)
@given(data=st.data())
def test_cli_fuzz(files, data):
    """:func:`check_command_line` of :data:`FUZZ_EXAMPLES` drawn command lines."""
    check_command_line(data.draw(command_lines(files)))


@pytest.mark.slow
@settings(FUZZ, max_examples=SLOW_FUZZ_EXAMPLES)
@given(data=st.data())
def test_cli_fuzz_long(files, data):
    """:func:`check_command_line` of :data:`SLOW_FUZZ_EXAMPLES` drawn command lines."""
    check_command_line(data.draw(command_lines(files)))
