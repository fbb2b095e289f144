"""locomo's command line: a thin face over the ``toolkit`` library.

Each command parses its arguments, calls the library and renders the result. Exit codes: 0 ok,
1 findings (errors, or warnings with --strict), 2 usage, unreadable input or internal error.
Library modules are imported inside the commands so that ``locomo validate`` starts fast.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Any, NoReturn, TypeVar

import typer

app = typer.Typer(
    name="locomo",
    help="Prove animation sets, compile them to tables, plan and simulate locomotion on them.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

T = TypeVar("T")


class ReportFormat(str, Enum):
    text = "text"
    json = "json"
    github = "github"
    sarif = "sarif"
    junit = "junit"


def _fail(message: str, code: int = 2) -> NoReturn:
    from toolkit.findings import printable

    typer.echo(f"locomo: {printable(message)}", err=True)
    raise typer.Exit(code)


MAX_OPTION_FIGURE = 1e9
"""Largest figure a numeric option takes (a coordinate, a size, a budget): past it, a typo."""


def _figure(value: float | None, positive: bool) -> float | None:
    """A numeric option checked while the options are parsed: finite, within MAX_OPTION_FIGURE, and
    above 0 (``positive``) or at least 0; ``typer.BadParameter`` (exit 2, the option named) if not."""
    import math

    if value is None:
        return None
    bound = "positive" if positive else "0 or more"
    if not math.isfinite(value) or abs(value) > MAX_OPTION_FIGURE or (value <= 0 if positive else value < 0):
        raise typer.BadParameter(f"{value:g}: must be {bound} and finite, at most {MAX_OPTION_FIGURE:g}")
    return value


def _positive(value: float | None) -> float | None:
    return _figure(value, positive=True)


def _not_negative(value: float | None) -> float | None:
    return _figure(value, positive=False)


def _guarded(ctx: typer.Context, job: Callable[[], T]) -> T:
    """Run a command body: library errors become messages and exit codes, never tracebacks."""
    from toolkit.errors import LocomoError, OptionError

    debug = bool(ctx.obj and ctx.obj.get("debug"))
    try:
        return job()
    except typer.Exit:
        raise
    except LocomoError as exc:
        if debug:
            raise
        from toolkit.errors import FindingsError

        if isinstance(exc, FindingsError):
            _print_findings([f for f in exc.findings if f.severity.value != "info"], err=False)
        _fail(exc.spelled(_option) if isinstance(exc, OptionError) else str(exc), exc.exit_code)
    except BrokenPipeError:  # a pipe the command writes to lost its reader (standard output's is an OutputError)
        _fail("cannot write: the reader closed the pipe", 2)
    except KeyboardInterrupt:
        _fail("interrupted", 130)
    except Exception as exc:  # an exception here is a bug: say so, and how to report it
        if debug:
            raise
        _fail(f"internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback "
              "and report it)", 2)


def _option(name: str) -> str:
    """A library parameter as the command line spells its option: ``budget_ms`` -> ``--budget-ms``."""
    return "--" + name.replace("_", "-")


def _version(value: bool) -> None:
    if value:
        from toolkit import __version__

        typer.echo(f"locomo {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    ctx: typer.Context,
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks (for bug reports)."),
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    ctx.obj = {"debug": debug}


def _progress(total: int, what: str = "validating") -> tuple[Callable[[str], None] | None, Callable[[], None]]:
    """A progress bar on stderr for long runs in a terminal; nothing otherwise."""
    if total < 20 or not sys.stderr.isatty():
        return None, lambda: None
    from rich.console import Console
    from rich.progress import Progress

    bar = Progress(transient=True, console=Console(stderr=True))  # stdout stays the report's
    task = bar.add_task(what, total=total)
    bar.start()
    return (lambda _file: bar.advance(task)), bar.stop


def _validate(paths: list[Path], fmt: ReportFormat, strict: bool, config: Path | None,
              output: Path | None) -> int:
    from toolkit.validate import load_config, validate_paths
    from toolkit.validate.engine import collect
    from toolkit.validate.report import render

    cfg = load_config(config) if config else None
    files, refused = collect(paths)
    total = len(files)
    if output is not None:
        from toolkit.io import check_not_input

        check_not_input(output, files)
    if total == 0:
        for message in refused:
            typer.echo(f"locomo: {message}", err=True)
        _fail("no *.yaml or *.yml files found in " + ", ".join(map(str, paths)), 2)
    advance, done = _progress(total)
    try:
        report = validate_paths(paths, cfg, progress=advance)
    finally:
        done()
    text = render(report, fmt.value)
    from toolkit.findings import printable

    for message in report.unreadable:
        typer.echo(f"locomo: {printable(message)}", err=True)
    if output is not None:
        from toolkit.io import write_text_atomic

        write_text_atomic(output, text, inputs=[*files, *(p for r in report.files for p in r.inputs)])
    else:
        typer.echo(text, nl=False)
    return report.exit_code(strict)


_FORMAT = typer.Option(ReportFormat.text, "--format", "-f", help="Output format.")
_STRICT = typer.Option(False, "--strict", help="Warnings fail too (exit 1).")
_CONFIG = typer.Option(None, "--config", help="Rule configuration (locomo.toml or pyproject.toml); "
                       "default: the nearest one above each file.")
_OUTPUT = typer.Option(None, "--output", "-o", help="Write the report to this file (atomically).")


@app.command()
def validate(
    ctx: typer.Context,
    paths: list[Path] = typer.Argument(None, help="Animation-set files or folders (searched for "
                                       "*.yaml / *.yml). Default: the bundled soldier set."),
    fmt: ReportFormat = _FORMAT,
    strict: bool = _STRICT,
    config: Path | None = _CONFIG,
    output: Path | None = _OUTPUT,
) -> None:
    """Check animation sets: every mistake at its line, with how to fix it."""
    if not paths:
        from toolkit.resources import DEFAULT_ANIMSET, bundled_animset

        paths = [bundled_animset(DEFAULT_ANIMSET)]
    code = _guarded(ctx, lambda: _validate(_named(paths), fmt, strict, config, output))
    raise typer.Exit(code)


@app.command()
def lint(
    ctx: typer.Context,
    paths: list[Path] = typer.Argument(None, help="Files or folders (default: animsets/ if it "
                                       "exists, else the current folder)."),
    fmt: ReportFormat | None = typer.Option(None, "--format", "-f", help="Output format (default: "
                                            "github under GitHub Actions, else text)."),
    strict: bool = typer.Option(True, "--strict/--no-strict", help="Warnings fail (default on)."),
    config: Path | None = _CONFIG,
    output: Path | None = _OUTPUT,
    only_animsets: bool = typer.Option(False, "--only-animsets", help="Files named too are checked only when "
                                       "they are animation sets (for pre-commit, which names every YAML file)."),
) -> None:
    """Validate with CI defaults: strict, GitHub annotations under GitHub Actions.

    Folders are searched for animation sets only (see toolkit/validate/discover.py): hidden folders,
    virtual environments and build folders are skipped, and a YAML file counts when it declares the
    animset schema or has the set's top-level keys.
    """
    if not paths:
        paths = [Path("animsets")] if Path("animsets").is_dir() else [Path(".")]
    if fmt is None:
        fmt = ReportFormat.github if os.environ.get("GITHUB_ACTIONS") == "true" else ReportFormat.text
    code = _guarded(ctx, lambda: _lint(paths, fmt, strict, config, output, only_animsets))
    raise typer.Exit(code)


def _lint(paths: list[Path], fmt: ReportFormat, strict: bool, config: Path | None, output: Path | None,
          only_animsets: bool) -> int:
    from toolkit.validate.discover import discover

    found = discover(paths, only_animsets=only_animsets)
    for message in found.refused:
        typer.echo(f"locomo: {message}", err=True)
    if found.skipped:
        shown = ", ".join(found.skipped[:3]) + (f" and {len(found.skipped) - 3} more" if len(found.skipped) > 3 else "")
        typer.echo(f"locomo: skipped {len(found.skipped)} YAML file(s) that are not animation sets (neither the "
                   f"animset schema modeline nor two of the keys format, default_stance, stances, transfers, direct, "
                   f"clips at the top level): {shown}", err=True)
    if not found.files:
        if only_animsets and not found.refused:
            return 0  # the hook was handed no animation set: nothing to check
        _fail("no animation sets found in " + ", ".join(map(str, paths)), 2)
    code = _validate([Path(f) for f in found.files], fmt, strict, config, output)  # files, taken as given
    return 2 if found.refused else code


@app.command()
def lsp(ctx: typer.Context) -> None:
    """Serve the language server protocol on stdin/stdout: the validator's findings while you type."""
    from toolkit.lsp import serve

    if sys.stdin is not None and sys.stdin.isatty():
        typer.echo("locomo lsp: a language server talks to an editor over stdin/stdout, not to a terminal; "
                   "start it from the editor (README: In the editor). Ctrl-D quits.", err=True)
    _guarded(ctx, lambda: serve(debug=bool(ctx.obj and ctx.obj.get("debug"))))


@app.command()
def rules() -> None:
    """List every rule: id, name, default severity and what it checks."""
    from toolkit.validate import RULES

    for rule in RULES.values():
        typer.echo(f"{rule.id}  {rule.name:<28} {rule.severity.value:<8} {rule.summary}")


@app.command()
def explain(rule: str = typer.Argument(..., help="A rule id (R001) or name (unknown-clip).")) -> None:
    """Explain a rule, with failing and passing examples."""
    from toolkit.validate import explain as explain_rule

    text = explain_rule(rule)
    if text is None:
        _fail(f"no rule '{rule}'; `locomo rules` lists them", 2)
    typer.echo(text)


@app.command()
def schema(
    name: str = typer.Argument("animset", help="animset or tables."),
) -> None:
    """Print the path of a bundled JSON Schema (for editors and check-jsonschema)."""
    from toolkit.resources import schema_path

    path = schema_path(name)
    if not path.is_file():
        _fail(f"no schema '{name}'", 2)
    typer.echo(str(path))


class TableFormat(str, Enum):
    json = "json"
    npz = "npz"


def _print_findings(findings: list[Any], err: bool = True) -> None:
    from toolkit.findings import printable

    for f in findings:
        typer.echo(printable(f.text()), err=err)


def _named(paths: list[Path]) -> list[Path]:
    """Each argument as ``resources.animset_argument`` reads it: a bare bundled name is that set."""
    from toolkit.resources import animset_argument

    return [animset_argument(p) for p in paths]


def _compile(animset: Path, out: Path | None, fmt: TableFormat | None, check: bool) -> int:
    from toolkit.compile.compiler import compile_file, output_format
    from toolkit.compile.output import Freshness, check_output_name, freshness
    from toolkit.errors import FindingsError
    from toolkit.io import write_bytes_atomic

    [animset] = _named([animset])
    if not check:
        check_output_name(out, fmt.value if fmt else None)
    try:
        compiled = compile_file(animset)
    except FindingsError as exc:
        _print_findings(exc.findings, err=False)
        typer.echo(f"locomo: {exc}", err=True)
        return 1
    _print_findings(compiled.warnings)
    if check:
        if out is None:
            _fail("--check needs the compiled file: locomo compile --check ANIMSET OUT", 2)
        state = freshness(compiled.tables, out, fmt.value if fmt else None)
        if state is Freshness.MISSING:
            typer.echo(f"{out}: missing; compile it with `locomo compile {animset} -o {out}`")
            return 1
        if state is Freshness.CURRENT:
            typer.echo(f"{out}: up to date with {animset}")
            return 0
        typer.echo(f"{out}: stale; recompile with `locomo compile {animset} -o {out}`")
        return 1
    kind = output_format(out, fmt.value if fmt else None)
    target = out or Path(f"{animset.stem}.tables.{kind}")
    write_bytes_atomic(target, compiled.tables.to_bytes(kind), inputs=[animset, *compiled.inputs])
    t = compiled.tables
    typer.echo(f"wrote {target}: {len(t.state_names)} states, {len(t.clip_names)} clips, "
               f"min segment {t.derived['min_segment_m']:g} m (sha256 {t.source_sha256[:12]})")
    return 0


@app.command("compile")
def compile_(
    ctx: typer.Context,
    animset: Path = typer.Argument(..., help="The animation set (YAML, or a bundled set's name)."),
    out: Path | None = typer.Argument(None, help="With --check: the compiled file to check."),
    output: Path | None = typer.Option(None, "--output", "-o", help="Where to write the tables "
                                       "(default: ./NAME.tables.json)."),
    fmt: TableFormat | None = typer.Option(None, "--format", "-f", help="json (default) or npz; default: "
                                           "from the output's suffix."),
    check: bool = typer.Option(False, "--check", help="Exit 1 when OUT is stale (or missing), 0 when "
                               "current; writes nothing."),
) -> None:
    """Compile an animation set to the tables the planner reads (refuses sets with errors)."""
    if out is not None and not check:
        if output is not None:
            _fail("give the output once: -o OUT", 2)
        output = out
    target = out if check else output
    if check and target is None:
        target = output
    code = _guarded(ctx, lambda: _compile(animset, target, fmt, check))
    raise typer.Exit(code)


def _graph(animset: Path, output: Path | None) -> int:
    from toolkit.diagram import highlighted, render, state_diagram
    from toolkit.findings import Severity
    from toolkit.validate import validate_paths

    [animset] = _named([animset])
    report = validate_paths([animset])  # the project's rule configuration applies, as in validate
    for message in report.unreadable:
        _fail(message, 2)
    result = report.files[0]
    if result.animset is None:  # the model could not be built: schema or YAML errors
        _print_findings([f for f in result.findings if f.severity is Severity.ERROR], err=False)
        typer.echo(f"locomo: {animset}: fix these errors to draw the set", err=True)
        return 1
    target = output or Path(f"{animset.stem}.svg")
    written = render(state_diagram(result.animset, result.findings), target)
    problems = highlighted(result.findings)
    typer.echo(f"wrote {written}" + (f" ({len(problems)} problem(s) highlighted)" if problems else ""))
    return 0


@app.command()
def graph(
    ctx: typer.Context,
    animset: Path = typer.Argument(..., help="The animation set (YAML)."),
    output: Path | None = typer.Option(None, "--output", "-o", help="OUT.svg, .png, .pdf or .dot "
                                       "(default: ./NAME.svg)."),
) -> None:
    """Draw the set's state machines; unreachable states, traps and missing fail-safes highlighted."""
    code = _guarded(ctx, lambda: _graph(animset, output))
    raise typer.Exit(code)


def _coords(value: str | None) -> list[float] | None:
    if value is None:
        return None
    import math

    try:
        numbers = [float(v) for v in value.split(",")]
    except ValueError:
        raise typer.BadParameter(f"'{value}' is not X,Y or X,Y,Z") from None
    if len(numbers) not in (2, 3) or not all(math.isfinite(v) and abs(v) <= MAX_OPTION_FIGURE for v in numbers):
        raise typer.BadParameter(f"'{value}' is not X,Y or X,Y,Z with finite numbers (at most "
                                 f"{MAX_OPTION_FIGURE:g} each)")
    return numbers


def _tables_for(animset: Path | None) -> Any:
    from toolkit.compile.compiler import load_or_compile

    return load_or_compile(animset)


class TextOrJson(str, Enum):
    text = "text"
    json = "json"


class CorridorSearch(str, Enum):
    shortest = "shortest"
    taut = "taut"
    detour = "detour"


_CORRIDOR_OPT = typer.Option(CorridorSearch.shortest, "--corridor", help="Path search: shortest (the Euclidean "
                             "shortest path, Polyanya), taut (A* over polygons, then the funnel) or detour (the "
                             "corridors Detour's findPath picks, then the funnel).")


_RADIUS_OPT = typer.Option(None, "--radius", help="Clearance kept from walls, in metres, on grid maps and "
                           "polylines (default: the set's character radius where it has one, else 0; navmeshes "
                           "from Recast are eroded when baked and take 0).")
_EXTENTS_OPT = typer.Option(None, "--extents", help="Half-extents X,Y,Z, in the level's axes, of the box an end is "
                            "looked for in, as Detour's findNearestPoly (default 2,4,2 on navmeshes, Y up; grid "
                            "maps and polylines: the point must be on the walkable area).")


def _path(level_file: Path, start: list[float] | None, goal: list[float] | None, animset: Path | None,
          fmt: TextOrJson, plot: Path | None, up: str, cell_size: float, min_segment: float | None,
          corridor: CorridorSearch = CorridorSearch.shortest, radius: float | None = None,
          extents: str | None = None, queries: Path | None = None) -> int:
    from toolkit.documents import Layout, dumps, path_doc, queries_doc
    from toolkit.errors import UsageError
    from toolkit.navigation import ProcessOptions
    from toolkit.navigation.request import find_path, read_queries

    tables = _tables_for(animset)
    overrides = {"min_segment": min_segment} if min_segment is not None else {}
    options = ProcessOptions.from_tables(tables, **overrides)
    if queries is not None:
        if level_file.suffix.lower() == ".json" or start is not None or goal is not None:
            raise UsageError("--queries takes the ends from its file: give a .obj or .map level and no --from/--to")
        answers = queries_doc(level_file, read_queries(queries), tables, options, up, cell_size, corridor.value,
                              radius, extents)
        typer.echo(dumps(answers, Layout.RESULT_PER_LINE))
        return 1 if any("error" in r for r in answers["results"]) else 0
    result = find_path(level_file, start, goal, tables, options, up, cell_size, corridor.value, radius, extents)
    level, path = result.level, result.path
    for warning in level.warnings:
        typer.echo(f"warning: {warning}", err=True)
    doc = path_doc(result, options)
    if fmt is TextOrJson.json:
        typer.echo(dumps(doc, Layout.KEY_PER_LINE))
    else:
        unit = "cells" if level.kind == "grid" else "m"
        metres = f" ({path.length:g} m)" if level.kind == "grid" and level.scale != 1.0 else ""
        count = len(path.corridor)
        typer.echo(f"path on {level_file.name} ({level.kind}, {_plural(len(level.polys), 'polygon')}): "
                   f"{_plural(len(doc['points']), 'point')}, {doc['length']:g} {unit} long{metres}, corridor of "
                   f"{_plural(count, 'polygon')}; minimum segment {options.min_segment:g} m"
                   + (f"; clearance {doc['radius_m']:g} m" if doc["radius_m"] else ""))
        for i, (p, f) in enumerate(zip(doc["points"], path.flags, strict=True)):
            tags = f"  [{', '.join(sorted(f))}]" if f else ""
            typer.echo(f"  {i:>3}  " + "  ".join(f"{v:>10.3f}" for v in p) + tags)
        for note in path.notes:
            typer.echo(f"  note: {note}")
    if plot is not None:
        from toolkit.navigation.plot import plot_path

        plot_path(level, result.raw.points, path.points, path.flags, path.corridor, plot,
                  f"{level_file.name}: path {path.length:.2f} m")
        typer.echo(f"wrote {plot}", err=True)
    return 0


def _plural(n: int, word: str) -> str:
    return f"{n:,} {word}" + ("" if n == 1 else "s")


@app.command()
def path(
    ctx: typer.Context,
    level: Path = typer.Argument(..., help="A navmesh .obj, a Moving AI .map or a polyline .json."),
    start: str | None = typer.Option(None, "--from", help="Start X,Y[,Z] in the level's own coordinates "
                                     "(grid maps: cell units; cell (i, j) has its centre at i+0.5, j+0.5)."),
    goal: str | None = typer.Option(None, "--to", help="Goal X,Y[,Z]."),
    animset: Path | None = typer.Option(None, "--animset", help="Animation set (.yaml) or compiled tables "
                                        "whose figures shape the path (default: the bundled soldier)."),
    fmt: TextOrJson = typer.Option(TextOrJson.text, "--format", "-f", help="Output format."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a picture of the level and path (svg/png/pdf)."),
    up: str = typer.Option("y", "--up", help="Up axis of an OBJ navmesh: y or z."),
    cell_size: float = typer.Option(1.0, "--cell-size", help="Metres per grid-map cell.", callback=_positive),
    min_segment: float | None = typer.Option(None, "--min-segment", help="Override the minimum segment (m).",
                                             callback=_not_negative),
    corridor: CorridorSearch = _CORRIDOR_OPT,
    radius: float | None = _RADIUS_OPT,
    extents: str | None = _EXTENTS_OPT,
    queries: Path | None = typer.Option(None, "--queries", help="Answer many queries in one run: a JSON list of "
                                        "{\"from\": [x, y(, z)], \"to\": [...]}; prints {\"results\": [...]}, "
                                        "each a path answer (as -f json) or {\"error\": ...}, in order."),
) -> None:
    """Find the path on a level and shape it for animations (points and corridor)."""
    _out_targets(None, plot)
    start_xy, goal_xy = _coords(start), _coords(goal)
    code = _guarded(ctx, lambda: _path(level, start_xy, goal_xy, animset, fmt, plot, up, cell_size, min_segment,
                                       corridor, radius, extents, queries))
    raise typer.Exit(code)


def _resolve(animset: Path | None, level_file: Path | None, start: list[float] | None, goal: list[float] | None,
             path_file: Path | None, up: str, cell_size: float,
             corridor: CorridorSearch = CorridorSearch.shortest, radius: float | None = None,
             extents: str | None = None) -> tuple[Any, Any, str]:
    """Tables, the route on its level (``toolkit.routing``: the path, the room its corners leave),
    and a name for it (shared by plan and simulate)."""
    from toolkit.routing import route

    tables = _tables_for(animset)
    found, where = route(tables, level_file, start, goal, path_file, up, cell_size, corridor.value, radius,
                         extents)
    return tables, found, where


def _out_targets(html: Path | None, plot: Path | None = None, trace: Path | None = None) -> None:
    """Refuse an --html, --plot or --trace target that could not be written (or would not open as a page,
    a picture), before any work is done: the outputs are written after it."""
    from toolkit.errors import InputError
    from toolkit.io import check_target
    from toolkit.navigation.plot import plot_format

    if html is not None and html.suffix.lower() not in (".html", ".htm"):
        _fail(f"--html {html}: the page is HTML; give a file ending in .html", 2)
    try:
        if plot is not None:
            plot_format(plot)
        for out in (html, plot, trace):
            if out is not None:
                check_target(out)
    except InputError as exc:
        _fail(str(exc), exc.exit_code)


def _html_page(out: Path, doc: dict[str, Any]) -> None:
    from toolkit.view import write_page

    size = write_page(out, doc)
    typer.echo(f"wrote {out} ({size / 1e6:.2f} MB)", err=True)


def _heading(deg: float | None) -> float | None:
    """``--start-heading`` checked and wrapped to [-180, 180)."""
    import math

    from toolkit.errors import UsageError

    if deg is None:
        return None
    if not math.isfinite(deg):
        raise UsageError(f"--start-heading must be a finite number of degrees, not {deg}")
    return (deg + 180.0) % 360.0 - 180.0


def _plan(animset: Path | None, level_file: Path | None, start: list[float] | None, goal: list[float] | None,
          path_file: Path | None, start_state: str | None, fmt: TextOrJson, plot: Path | None, up: str,
          cell_size: float, corridor: CorridorSearch = CorridorSearch.shortest, html: Path | None = None,
          radius: float | None = None, extents: str | None = None, start_heading: float | None = None,
          explain: bool = False, end_stance: str | None = None) -> int:
    from toolkit.documents import Layout, dumps, level_coords, plan_doc
    from toolkit.planning.explain import explain_path

    tables, found, where = _resolve(animset, level_file, start, goal, path_file, up, cell_size, corridor, radius,
                                    extents)
    result = found.result
    level, path = result.level, result.path
    plan, why = explain_path(tables, found.points, path.flags, start_state=start_state, facing=_heading(start_heading),
                             room=found.room, end_stance=end_stance)

    def lv(point: Any) -> list[float]:
        return level_coords(point, level.scale)

    if fmt is TextOrJson.json:
        doc = plan_doc(tables, result, plan)
        if explain:
            doc["explain"] = [e.as_dict() for e in why]
        typer.echo(dumps(doc, Layout.KEY_PER_LINE))
    else:
        typer.echo(f"{tables.animset} on {where}: {len(path.points)} path points, {path.length:.2f} m, "
                   f"{len(plan.actions)} actions, {plan.duration:.2f} s")
        typer.echo(f"{'#':>3} {'seg':>3}  {'kind':<12} {'clip':<24} {'start':>15}  {'end':>15}  {'heading':>13}  "
                   f"{'at':>6}  {'scale':>5}  {'rate':>5}  {'time':>5}  foot")
        from toolkit.text import decimals as fx

        for n, a in enumerate(plan.actions):
            s_, e_ = lv(a.start), lv(a.end)
            typer.echo(f"{n:>3} {a.segment:>3}  {a.kind:<12} {a.clip:<24} {fx(s_[0]):>7},{fx(s_[1]):>7}  "
                       f"{fx(e_[0]):>7},{fx(e_[1]):>7}  {fx(a.heading_in, 1):>6}>{fx(a.heading_out, 1):>6}  "
                       f"{fx(a.trigger_at):>6}  {fx(a.speed_scale, 3):>5}  {fx(a.playback_rate, 3):>5}  "
                       f"{fx(a.duration):>5}  {a.foot or '-'}")
        for w in plan.warnings:
            typer.echo(f"warning: {w}")
        if explain:
            typer.echo("why each segment's stack won (cost terms in seconds; weights in toolkit/planning/costs.py):")
            for e in why:
                typer.echo(e.text())
    if plot is not None:
        from toolkit.navigation.plot import Floor
        from toolkit.view.plots import plot_plan

        plot_plan(Floor.of(found), tables, result.raw.points, path.points, path.corridor, plan, plot,
                  f"{tables.animset} on {where}: {len(plan.actions)} actions, {plan.duration:.1f} s")
        typer.echo(f"wrote {plot}", err=True)
    if html is not None:
        from toolkit.navigation.plot import Floor
        from toolkit.view import plan_document

        _html_page(html, plan_document(tables, Floor.of(found), path.points, path.flags, path.corridor, plan,
                                       f"{tables.animset} on {where}: plan", funnel=result.raw.points,
                                       explanations=why))
    return 0


# Options shared by the commands that take a set and a level (plan, simulate, path, crowd).
_ANIMSET_ARG = typer.Argument(None, help="Animation set (.yaml), compiled tables or a bundled set's name: "
                              "soldier, sentry, civilian (default: soldier).")
_LEVEL_OPT = typer.Option(None, "--level", help="A navmesh .obj or a Moving AI .map (default: the bundled "
                          "courtyard, from 2,0,2 to 28,0,18).")
_FROM_OPT = typer.Option(None, "--from", help="Start X,Y[,Z] in the level's own coordinates (grid maps: cell "
                         "units; cell (i, j) has its centre at i+0.5, j+0.5).")
_TO_OPT = typer.Option(None, "--to", help="Goal X,Y[,Z].")
_PATH_OPT = typer.Option(None, "--path", help="A polyline .json to follow instead of a level.")
_START_STATE_OPT = typer.Option(None, "--start-state", help="The stance the character starts in (default: the "
                                "set's default stance).")
_END_STANCE_OPT = typer.Option(None, "--end-stance", help="The stance to end in at the goal (default: the one "
                                "the character started in, unless the goal's flags ask for another).")
_START_HEADING_OPT = typer.Option(None, "--start-heading", help="The way the character faces at the start, degrees "
                                  "counter-clockwise from +x (default: along the path's first segment).")
_UP_OPT = typer.Option("y", "--up", help="Up axis of an OBJ navmesh: y or z.")
_CELL_OPT = typer.Option(1.0, "--cell-size", help="Metres per grid-map cell.", callback=_positive)
_HTML_OPT = typer.Option(None, "--html", help="Write a self-contained page (OUT.html) with the level, paths and a "
                         "scrubbable timeline of clips, feet, speed, corrections and events.")


@app.command()
def plan(
    ctx: typer.Context,
    animset: Path | None = _ANIMSET_ARG,
    level: Path | None = _LEVEL_OPT,
    start: str | None = _FROM_OPT,
    goal: str | None = _TO_OPT,
    path_file: Path | None = _PATH_OPT,
    start_state: str | None = _START_STATE_OPT,
    fmt: TextOrJson = typer.Option(TextOrJson.text, "--format", "-f", help="Output format."),
    plot: Path | None = typer.Option(None, "--plot", help="Picture of the level, path and actions (svg/png/pdf)."),
    up: str = _UP_OPT,
    cell_size: float = _CELL_OPT,
    corridor: CorridorSearch = _CORRIDOR_OPT,
    radius: float | None = _RADIUS_OPT,
    extents: str | None = _EXTENTS_OPT,
    html: Path | None = _HTML_OPT,
    start_heading: float | None = _START_HEADING_OPT,
    end_stance: str | None = _END_STANCE_OPT,
    explain: bool = typer.Option(False, "--explain", help="Say why each segment's stack won: its cost in named "
                                 "terms against the runner-up's (text), or an 'explain' list (json)."),
) -> None:
    """Plan the action stack that follows a path and stops exactly at the goal."""
    _out_targets(html, plot)
    start_xy, goal_xy = _coords(start), _coords(goal)
    code = _guarded(ctx, lambda: _plan(animset, level, start_xy, goal_xy, path_file, start_state, fmt, plot, up,
                                       cell_size, corridor, html, radius, extents, start_heading, explain,
                                       end_stance))
    raise typer.Exit(code)


class MeasureFormat(str, Enum):
    text = "text"
    json = "json"
    yaml = "yaml"


def _measure(paths: list[Path], fmt: MeasureFormat, plot: Path | None, unit_scale: float | None,
             up: str | None, root: str | None, relative_to: Path | None) -> int:
    import json

    from toolkit.mocap.measure import measure_files
    from toolkit.mocap.scaffold import clip_files, comment, measure_entries_yaml

    results, errors = measure_files(clip_files(paths), unit_scale=unit_scale, up=up, root=root)
    unreadable = len(errors)
    for exc in errors:
        typer.echo(comment(f"locomo: error: {exc}"), err=True)
    for r in results:
        for w in r.warnings:
            typer.echo(comment(f"locomo: warning: {r.file}: {w}"), err=True)
    if fmt is MeasureFormat.json:
        typer.echo(json.dumps([r.as_dict() for r in results], indent=1))
    elif fmt is MeasureFormat.yaml:
        given = {"up": up, "unit_scale": unit_scale, "root": root}
        typer.echo(measure_entries_yaml(results, relative_to or Path.cwd(), given), nl=False)
    else:
        for r in results:
            conf = ", ".join(f"{k} {v:.2f}" for k, v in r.confidence.items())
            typer.echo(comment(f"{r.file}: {r.kind.value}, {r.frames} frames at {r.fps:g} fps ({r.duration_s:.2f} s), "
                               f"unit {r.unit} ({r.unit_scale:.6g} m), {r.up} up, root motion on "
                               f"{r.root_joint} ({r.layout.value}); confidence {conf}"))
            typer.echo(f"  distance {r.distance_m:.2f} m, displacement forward {_signed(r.displacement_m[0], 2)} left "
                       f"{_signed(r.displacement_m[1], 2)} m, speed {r.speed_mps:.2f} m/s "
                       f"(start {r.start_speed_mps:.2f}, "
                       f"end {r.end_speed_mps:.2f})")
            typer.echo(f"  heading change {_signed(r.heading_change_deg)} deg, travel direction "
                       f"{_signed(r.travel_direction_deg)} deg (at the end {_signed(r.end_direction_deg)}), space "
                       f"{r.space_m:.2f} m, loop {'yes' if r.loop else 'no'}, stature {r.stature_m:.2f} m")
            feet = "; ".join(f"{k} " + (", ".join(f"{a:.2f}-{b:.2f}" for a, b in v) or "-")
                             for k, v in r.contacts.items())
            typer.echo(f"  planted: {feet or '-'}; entry foot {r.entry_foot or '-'}, exit foot {r.exit_foot or '-'}")
    if plot is not None:
        from toolkit.view.plots import plot_measure

        plot_measure(results, plot)
        typer.echo(f"wrote {plot}", err=True)
    return 1 if unreadable else 0


def _signed(value: float, digits: int = 1) -> str:
    """``value`` with its sign, a rounded-away negative zero written +0."""
    return f"{round(value, digits) + 0.0:+.{digits}f}"


def _up_axis(value: str | None) -> str | None:
    from toolkit.errors import UsageError
    from toolkit.mocap.measure import check_up

    try:
        return None if value is None else check_up(value, subject="")
    except UsageError as exc:
        raise typer.BadParameter(str(exc)) from None


def _unit_scale(value: float | None) -> float | None:
    from toolkit.errors import UsageError
    from toolkit.mocap.measure import check_unit_scale

    try:
        return None if value is None else check_unit_scale(value, subject="")
    except UsageError as exc:
        raise typer.BadParameter(str(exc)) from None


_UNIT_SCALE_OPT = typer.Option(None, "--unit-scale", callback=_unit_scale, help="Metres per file unit (default: "
                               "the unit among m, cm, mm, inch and CMU's that gives a human stature).")
_MOCAP_UP_OPT = typer.Option(None, "--up", callback=_up_axis, help="Up axis x, y, z, -x, -y or -z (default: the "
                             "axis of the head over the feet; of a lying body, out of its plane).")
_ROOT_OPT = typer.Option(None, "--root", help="The joint that carries the root motion (default: a ground root "
                         "that travels, else the hips).")


@app.command("measure")
def measure_cmd(
    ctx: typer.Context,
    paths: list[Path] = typer.Argument(..., help="BVH files or folders."),
    fmt: MeasureFormat = typer.Option(MeasureFormat.text, "--format", "-f", help="text, json, or yaml entries "
                                      "to paste into an animation set."),
    plot: Path | None = typer.Option(None, "--plot", help="Root tracks and speed profiles (svg/png/pdf)."),
    unit_scale: float | None = _UNIT_SCALE_OPT,
    up: str | None = _MOCAP_UP_OPT,
    root: str | None = _ROOT_OPT,
    relative_to: Path | None = typer.Option(None, "--relative-to", help="With -f yaml: write sources relative "
                                            "to this folder, the folder of the set they are pasted into "
                                            "(default: the current folder)."),
) -> None:
    """Measure clips from motion capture: duration, speed, displacement, turn, space, foot contacts."""
    _out_targets(None, plot)
    code = _guarded(ctx, lambda: _measure(paths, fmt, plot, unit_scale, up, root, relative_to))
    raise typer.Exit(code)


def _scaffold(folder: Path, output: Path, force: bool, up: str | None, unit_scale: float | None) -> int:
    from toolkit.errors import UsageError
    from toolkit.io import write_text_atomic
    from toolkit.kinds import ClipKind
    from toolkit.mocap.scaffold import comment, scaffold

    if output.exists() and not force:
        raise UsageError(f"{output} exists; give --force to replace it")
    if output.is_dir():
        raise UsageError(f"{output} is a folder; give the file to write")
    draft = scaffold(folder, output, up=up, unit_scale=unit_scale)
    write_text_atomic(output, draft.text)
    for note in draft.notes:
        typer.echo(comment(f"{output}: {note.severity.value} scaffold: {note.message}"))
    _print_findings([f for f in draft.findings if f.severity.value != "info"], err=False)
    placed = sum(role is not ClipKind.UNUSED for role in draft.roles.values())
    typer.echo(f"wrote {output}: {placed} of {len(draft.roles)} clips placed, {len(draft.notes)} notes, "
               f"{len(draft.findings)} findings", err=True)
    return 1 if draft.errors else 0


@app.command("scaffold")
def scaffold_cmd(
    ctx: typer.Context,
    folder: Path = typer.Argument(..., help="Folder of BVH clips (searched recursively)."),
    output: Path = typer.Option(..., "--output", "-o", help="The animation set to write (sources relative to it)."),
    force: bool = typer.Option(False, "--force", help="Replace the output if it exists."),
    unit_scale: float | None = _UNIT_SCALE_OPT,
    up: str | None = _MOCAP_UP_OPT,
) -> None:
    """Draft an animation set from a folder of clips: measure, place by kind, validate, say what is missing.

    --up and --unit-scale say what every clip holds; they are written into each clip's entry (a clip's
    entry can also say root:). A clip that cannot be read is left out with an error note.
    Exit 0: written, no errors; 1: written, with errors to fix (missing clips); 2: not written.
    """
    code = _guarded(ctx, lambda: _scaffold(folder, output, force, up, unit_scale))
    raise typer.Exit(code)


def _obstacle(value: str) -> tuple[float, float, float]:
    import math

    try:
        x, y, r = (float(v) for v in value.split(","))
    except ValueError:
        raise typer.BadParameter(f"'{value}' is not X,Y,R") from None
    if not all(math.isfinite(v) for v in (x, y, r)) or r <= 0:
        raise typer.BadParameter(f"'{value}': X,Y,R must be finite with R > 0")
    return x, y, r


def _simulate(animset: Path | None, level_file: Path | None, start: list[float] | None, goal: list[float] | None,
              path_file: Path | None, start_state: str | None, fmt: TextOrJson, plot: Path | None, up: str,
              cell_size: float, dt: float, obstacles: list[tuple[float, float, float]], trace: Path | None,
              corridor: CorridorSearch = CorridorSearch.shortest, html: Path | None = None,
              radius: float | None = None, extents: str | None = None, start_heading: float | None = None,
              end_stance: str | None = None) -> int:
    from toolkit.documents import Layout, dumps, simulation_doc
    from toolkit.execution import Obstacle, simulate
    from toolkit.execution.executor import check_dt
    from toolkit.planning.explain import explain_path

    check_dt(dt)
    tables, found, where = _resolve(animset, level_file, start, goal, path_file, up, cell_size, corridor, radius,
                                    extents)
    result = found.result
    level, path = result.level, result.path
    plan, why = explain_path(tables, found.points, path.flags, start_state=start_state, facing=_heading(start_heading),
                             explain=html is not None, room=found.room, end_stance=end_stance)
    scale = level.scale
    obs = [Obstacle(x * scale, y * scale, r * scale) for x, y, r in obstacles]
    sim = simulate(tables, plan, found.points, path.flags, dt=dt, obstacles=obs, walkable=found.walkable,
                   room=found.room_for)
    if trace is not None:
        from toolkit.execution.trace import trace_csv
        from toolkit.io import write_text_atomic

        write_text_atomic(trace, trace_csv(sim.frames, scale),
                          inputs=[p for p in (animset, level_file, path_file) if p])
    if fmt is TextOrJson.json:
        typer.echo(dumps(simulation_doc(sim), Layout.INDENTED))
    else:
        m = sim.metrics
        typer.echo(f"{tables.animset} on {where}: {len(sim.actions)} actions played, {len(sim.frames)} frames of "
                   f"{dt * 1000:.1f} ms, {m['duration_s']:.2f} s, {m['distance_m']:.2f} m")
        from toolkit.text import figure, metric_lines

        for line in metric_lines(m):
            typer.echo(line)
        for e in sim.events:
            typer.echo("  event: " + ", ".join(f"{k}={figure(v)}" for k, v in e.items()))
    if plot is not None:
        from toolkit.navigation.plot import Floor
        from toolkit.view.plots import plot_simulation

        plot_simulation(Floor.of(found), tables, result.raw.points, path.points, path.corridor, sim, obs, plot,
                        f"{tables.animset} on {where}: planned vs executed")
        typer.echo(f"wrote {plot}", err=True)
    if html is not None:
        from toolkit.navigation.plot import Floor
        from toolkit.view import simulation_document

        _html_page(html, simulation_document(tables, Floor.of(found), path.points, path.flags, path.corridor, plan, sim,
                                             f"{tables.animset} on {where}: simulation", funnel=result.raw.points,
                                             obstacles=obs, dt=dt, explanations=why))
    return 0


@app.command()
def simulate(
    ctx: typer.Context,
    animset: Path | None = _ANIMSET_ARG,
    level: Path | None = _LEVEL_OPT,
    start: str | None = _FROM_OPT,
    goal: str | None = _TO_OPT,
    path_file: Path | None = _PATH_OPT,
    start_state: str | None = _START_STATE_OPT,
    fmt: TextOrJson = typer.Option(TextOrJson.text, "--format", "-f", help="Output format."),
    plot: Path | None = typer.Option(None, "--plot", help="Planned vs executed path, actions, events (svg/png/pdf)."),
    up: str = _UP_OPT,
    cell_size: float = _CELL_OPT,
    dt: float = typer.Option(1.0 / 60.0, "--dt", help="Frame time in seconds."),
    obstacle: list[str] = typer.Option(None, "--obstacle", help="A dynamic obstacle X,Y,R on the plan (repeatable)."),
    trace: Path | None = typer.Option(None, "--trace", help="Per-frame CSV: clip, time, position, heading, speed "
                                      "scale, playback rate, foot contacts."),
    corridor: CorridorSearch = _CORRIDOR_OPT,
    radius: float | None = _RADIUS_OPT,
    extents: str | None = _EXTENTS_OPT,
    html: Path | None = _HTML_OPT,
    start_heading: float | None = _START_HEADING_OPT,
    end_stance: str | None = _END_STANCE_OPT,
) -> None:
    """Play the plan frame by frame and report how close the character came to where it was asked to go."""
    _out_targets(html, plot, trace)
    start_xy, goal_xy = _coords(start), _coords(goal)
    obstacles = [_obstacle(o) for o in (obstacle or [])]
    code = _guarded(ctx, lambda: _simulate(animset, level, start_xy, goal_xy, path_file, start_state, fmt, plot,
                                           up, cell_size, dt, obstacles, trace, corridor, html, radius,
                                           extents, start_heading, end_stance))
    raise typer.Exit(code)


def _crowd(animset: Path | None, level_file: Path, agents: int, frames: int, budget_ms: float | None,
           budget_units: float | None, seed: int, fmt: TextOrJson, plot: Path | None, up: str, cell_size: float,
           html: Path | None = None, stacks: str = "batch", radius: float | None = None,
           extents: str | None = None, clock: str = "wall") -> int:
    import time

    from toolkit.documents import Layout, crowd_doc, dumps
    from toolkit.errors import UsageError
    from toolkit.navigation import load_level
    from toolkit.navigation.request import search_settings
    from toolkit.runtime import run_crowd
    from toolkit.runtime.crowd import check_crowd

    check_crowd(agents, frames, budget_ms, budget_units, stacks)  # before the set and the level are read
    clocks = {"wall": time.perf_counter, "cpu": time.thread_time}
    if clock not in clocks:
        raise UsageError(f"--clock must be wall or cpu, not {clock!r}")
    tables = _tables_for(animset)
    level = load_level(level_file, up=up, cell_size=cell_size)
    radius_m, box = search_settings(level, tables, radius, extents)
    progress, done = _progress(frames, "crowd: frames") if frames >= 600 else (None, lambda: None)
    try:
        result = run_crowd(tables, level, agents, frames, budget_ms=budget_ms, budget_units=budget_units, seed=seed,
                           progress=(lambda _f: progress("")) if progress else None,
                           keep_positions=plot is not None or html is not None, stacks=stacks,
                           radius=radius_m, extents=box, clock=clocks[clock])
    finally:
        done()
    metrics = result.metrics()
    if fmt is TextOrJson.json:
        typer.echo(dumps(crowd_doc(metrics), Layout.INDENTED))
    else:
        budget = f"{budget_ms:g} ms" if budget_ms is not None else f"{budget_units:g} units"
        typer.echo(f"{agents} agents, {frames} frames on {level_file.name}, planning budget {budget} per frame")
        from toolkit.text import metric_lines

        for line in metric_lines(metrics):
            typer.echo(line)
    if plot is not None:
        from toolkit.view.plots import plot_crowd

        plot_crowd(level, result.positions, plot, f"crowd of {agents} on {level_file.name}: {frames} frames")
        typer.echo(f"wrote {plot}", err=True)
    if html is not None:
        from toolkit.view import crowd_document

        _html_page(html, crowd_document(level, result.positions, result.planning_ms, metrics,
                                        f"crowd of {agents} on {level_file.name}", budget_ms=budget_ms,
                                        budget_units=budget_units))
    return 0


@app.command()
def crowd(
    ctx: typer.Context,
    animset: Path | None = typer.Argument(None, help="Animation set (.yaml), compiled tables or a bundled "
                                         "set's name (default: soldier)."),
    level: Path = typer.Option(..., "--level", help="A navmesh .obj or a Moving AI .map."),
    agents: int = typer.Option(50, "--agents", help="How many characters."),
    frames: int = typer.Option(600, "--frames", help="How many frames to run (60 per second)."),
    budget_ms: float | None = typer.Option(None, "--budget-ms", help="Planning budget per frame, in milliseconds.",
                                           callback=_positive),
    budget_units: float | None = typer.Option(None, "--budget-units", callback=_positive, help="Planning budget "
                                              "per frame in work "
                                              "units (deterministic; a path is 3, a segment's stack 1)."),
    seed: int = typer.Option(0, "--seed", help="Random seed for positions, goals and re-targeting."),
    fmt: TextOrJson = typer.Option(TextOrJson.text, "--format", "-f", help="Output format."),
    plot: Path | None = typer.Option(None, "--plot", help="Tracks of every agent (svg/png/pdf)."),
    up: str = typer.Option("y", "--up", help="Up axis of an OBJ navmesh: y or z."),
    cell_size: float = typer.Option(1.0, "--cell-size", help="Metres per grid-map cell.", callback=_positive),
    html: Path | None = _HTML_OPT,
    stacks: str = typer.Option("batch", "--stacks", help="How a frame's stack requests are planned: batch (the "
                               "batch driver), sequential (one at a time) or adaptive (whichever is cheaper)."),
    radius: float | None = _RADIUS_OPT,
    extents: str | None = _EXTENTS_OPT,
    clock: str = typer.Option("wall", "--clock", help="What the budget in milliseconds measures: wall (wall time) "
                              "or cpu (this thread's CPU time, which leaves out what other processes on a busy "
                              "machine take)."),
) -> None:
    """Run a crowd with random goals and a re-targeting AI under a per-frame planning budget."""
    _out_targets(html, plot)
    code = _guarded(ctx, lambda: _crowd(animset, level, agents, frames, budget_ms, budget_units, seed, fmt, plot, up,
                                        cell_size, html, stacks, radius, extents, clock))
    raise typer.Exit(code)


class EvaluateFormat(str, Enum):
    text = "text"
    json = "json"
    junit = "junit"
    html = "html"


def _evaluate(animsets: list[Path], corpora: list[str], levels: list[Path], scenarios: int | None, seed: int,
              jobs: int | None, scheduler: str | None, fmt: EvaluateFormat, output: Path | None,
              baseline: Path | None, write_baseline: Path | None, atlas: Path | None,
              html: Path | None = None) -> int:
    import json

    from toolkit.errors import UsageError
    from toolkit.io import check_not_input, write_text_atomic
    from toolkit.quality import evaluate, find_thresholds
    from toolkit.quality.atlas import svg_all
    from toolkit.quality.evaluate import check_atlas
    from toolkit.quality.judge import baseline_doc, read_baseline
    from toolkit.quality.report import RENDERERS
    from toolkit.resources import bundled_dir

    animsets = _named(animsets) if animsets else sorted(bundled_dir("animsets").glob("*.yaml"))
    for level in levels:
        if not level.is_file():
            raise UsageError(f"{level}: no such level file")
    if atlas is not None:
        check_atlas(corpora or None, levels)
    # Every output is refused before the run when it is one of the inputs (sets, levels, the map
    # beside a .scen, the baseline), and written with them named so a link made meanwhile is refused too.
    inputs: list[Path] = [*animsets, *levels, *[lv.with_suffix("") for lv in levels if lv.suffix.lower() == ".scen"]]
    if baseline is not None:
        inputs.append(baseline)
    for out in (output, write_baseline, atlas, html):
        if out is not None:
            check_not_input(out, inputs)
    sets: list[tuple[str, Any]] = []
    for path in animsets:
        if not path.exists():
            raise UsageError(f"{path}: no such animation set")
        tables = _tables_for(path)
        if any(name == tables.animset for name, _t in sets):
            raise UsageError(f"two sets are named '{tables.animset}'; evaluate them apart")
        sets.append((tables.animset, tables))
    thresholds, _source = find_thresholds(Path.cwd())
    base = read_baseline(baseline) if baseline is not None else None
    state: dict[str, Any] = {}

    def on_total(n: int) -> None:
        state["advance"], state["done"] = _progress(n, "evaluating")

    def progress(n: int) -> None:
        if state.get("advance"):
            for _ in range(n):
                state["advance"]("")

    try:
        ev = evaluate(sets, corpora or None, levels, scenarios, seed, jobs, scheduler, thresholds, base,
                      progress=progress, on_total=on_total)
    finally:
        if state.get("done"):
            state["done"]()
    text = RENDERERS[fmt.value](ev)
    if output is not None:
        write_text_atomic(output, text, inputs)
        typer.echo(f"wrote {output}: {'FAIL' if ev.failures else 'ok'}, {len(ev.failures)} failure(s)", err=True)
    else:
        typer.echo(text, nl=False)
    if write_baseline is not None:
        write_text_atomic(write_baseline, json.dumps(baseline_doc(ev.results), indent=1, sort_keys=True) + "\n",
                          inputs)
        typer.echo(f"wrote baseline {write_baseline}", err=True)
    if atlas is not None and ev.atlases:
        write_text_atomic(atlas, svg_all(list(ev.atlases.values())), inputs)
        typer.echo(f"wrote {atlas}", err=True)
    if html is not None:
        from toolkit.quality.report import view_document

        _html_page(html, view_document(ev))
    return ev.exit_code


@app.command("evaluate")
def evaluate_cmd(
    ctx: typer.Context,
    animsets: list[Path] = typer.Argument(None, help="Animation sets (.yaml) or compiled tables; default: every "
                                          "bundled set."),
    corpus: list[str] = typer.Option(None, "--corpus", help="straight, corners, zigzag, flags or levels "
                                     "(repeatable; default: all but levels, and levels with --level)."),
    level: list[Path] = typer.Option(None, "--level", help="A level for the levels corpus: navmesh .obj, grid "
                                     ".map, or a Moving AI .scen (its map beside it). Repeatable."),
    scenarios: int | None = typer.Option(None, "--scenarios", help="Random start/goal pairs per level (default 20; "
                                         "a .scen file: that many of its rows, spread)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the levels corpus' random pairs."),
    jobs: int | None = typer.Option(None, "--jobs", "-j", help="Local worker processes (default: all cores)."),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Run on a Dask distributed scheduler, "
                                         "tcp://HOST:PORT (needs the cluster extra)."),
    fmt: EvaluateFormat = typer.Option(EvaluateFormat.text, "--format", "-f", help="Report format."),
    output: Path | None = typer.Option(None, "--output", "-o", help="Write the report here (atomically)."),
    baseline: Path | None = typer.Option(None, "--baseline", help="Fail when a metric is worse than this "
                                         "baseline beyond its noise band."),
    write_baseline: Path | None = typer.Option(None, "--write-baseline", help="Store this run as a baseline."),
    atlas: Path | None = typer.Option(None, "--atlas", help="Write the coverage atlas picture (SVG)."),
    html: Path | None = typer.Option(None, "--html", help="Write a viewer page (OUT.html): each failure's worst "
                                     "scenario, openable with its timeline."),
) -> None:
    """Judge how good the motion is: corpora of paths planned and played, measured, held to thresholds."""
    _out_targets(html)
    code = _guarded(ctx, lambda: _evaluate(animsets or [], corpus or [], level or [], scenarios, seed, jobs,
                                           scheduler, fmt, output, baseline, write_baseline, atlas, html))
    raise typer.Exit(code)


def main() -> Any:
    """Console entry point. Standard output that cannot be written (full, closed, a device error) is
    exit 2 with a message, in every command, --help and --version included; never a traceback."""
    from toolkit.errors import LocomoError
    from toolkit.io import guard_stdout

    guard_stdout()
    try:
        try:
            return app()
        finally:
            sys.stdout.flush()
    except LocomoError as exc:
        typer.echo(f"locomo: {exc}", err=True)
        sys.exit(exc.exit_code)
    except BrokenPipeError:
        typer.echo("locomo: cannot write: the reader closed the pipe", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
