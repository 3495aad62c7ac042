"""The layout's promises (README, "How the code is laid out"): no import cycle anywhere in
the package, no private name imported from another module, and no function in
stringsplice/ or cli/ longer than about a screen."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_FUNCTION_LINES = 60


def _modules() -> dict[str, tuple[Path, list[str]]]:
    """module name -> (file, package parts) for stringsplice/ and cli/ (as stringsplice.cli)."""
    out = {}
    for p in sorted([*(ROOT / "stringsplice").rglob("*.py"), *(ROOT / "cli").glob("*.py")]):
        parts = list(p.relative_to(ROOT).with_suffix("").parts)
        if parts[0] == "cli":
            parts = ["stringsplice", *parts]
        if parts[-1] == "__init__":
            parts, pkg = parts[:-1], parts[:-1]
        else:
            pkg = parts[:-1]
        out[".".join(parts)] = (p, pkg)
    return out


MODULES = _modules()


@functools.cache
def _tree(path: Path) -> ast.Module:
    """Each file parsed once for all the checks here (each parse of the package: 0.3 s)."""
    return ast.parse(path.read_text())


def _imports(path: Path, pkg: list[str]) -> list[tuple[str, str]]:
    """(module, name) for every `from X import name` of ours, function-level ones too;
    `from . import sub` gives (package.sub, "")."""
    found = []
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.ImportFrom):
            base = pkg[:len(pkg) - node.level + 1] if node.level else []
            mod = ".".join([*base, *([node.module] if node.module else [])])
            for a in node.names:
                if f"{mod}.{a.name}" in MODULES:
                    found.append((f"{mod}.{a.name}", ""))
                elif mod.startswith("stringsplice"):
                    found.append((mod, a.name))
        elif isinstance(node, ast.Import):
            found += [(a.name, "") for a in node.names if a.name.startswith("stringsplice")]
    return found


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for name, (path, pkg) in MODULES.items():
        deps = {m for m, _ in _imports(path, pkg) if m in MODULES and m != name}
        # importing a.b.c runs a and a.b first
        graph[name] = deps | {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 1)}
        graph[name].discard(name)
    return graph


def test_no_import_cycle() -> None:
    graph = _graph()
    done: set[str] = set()
    cycles = []

    def visit(m: str, stack: list[str]) -> None:
        if m in stack:
            cycles.append(" -> ".join([*stack[stack.index(m):], m]))
            return
        if m in done:
            return
        for d in sorted(graph.get(m, ())):
            if not (m.startswith(d + ".")):  # a module's own parent package is no cycle
                visit(d, [*stack, m])
        done.add(m)

    for m in sorted(graph):
        visit(m, [])
    assert not cycles, cycles


def test_no_private_name_imported_across_modules() -> None:
    leaks = [(name, f"{mod}.{n}") for name, (path, pkg) in MODULES.items()
             for mod, n in _imports(path, pkg)
             if n.startswith("_") and n != "__version__"]
    assert not leaks, leaks


def test_the_checker_sees_the_package() -> None:
    # the tests above would pass vacuously on an empty or misread tree
    assert {"stringsplice.io.hdf5", "stringsplice.plot.solve",
            "stringsplice.cli.main"} <= set(MODULES)
    assert "stringsplice.io.atomic" in _graph()["stringsplice.io.hdf5"]


def test_the_names_table_covers_the_engine() -> None:
    # the engine says which fields and constants exist; the table only what they mean
    from stringsplice.fields import FIELD_NAMES
    from stringsplice.io.names import INFO
    from stringsplice.splice import SPLICE_VALUES

    missing = [n for n in (*FIELD_NAMES, *SPLICE_VALUES, "t", "s", "s_m") if n not in INFO]
    assert not missing
    assert all(isinstance(u, str) and u for _, u in INFO.values())


def _function_lengths() -> list[tuple[int, str]]:
    """(lines from `def` to the last line, "path:name") for every function and method in
    stringsplice/ and cli/ (docstrings included, decorators not)."""
    out = []
    for path, _ in MODULES.values():
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                assert node.end_lineno is not None
                out.append((node.end_lineno - node.lineno + 1, f"{rel}:{node.name}"))
    return out


def test_no_function_longer_than_a_screen() -> None:
    lengths = _function_lengths()
    assert len(lengths) > 100  # the walk found the package's functions
    long = sorted((n, f) for n, f in lengths if n > MAX_FUNCTION_LINES)
    assert not long, long


def test_the_length_check_measures_what_it_says() -> None:
    # a 61-line function is caught, a 60-line one is not (the bound is inclusive)
    body = "".join(f"    x{i} = {i}\n" for i in range(59))
    for extra, caught in ((0, False), (1, True)):
        src = "def f():\n" + body + "    y = 0\n" * extra
        (node,) = ast.parse(src).body
        assert isinstance(node, ast.FunctionDef) and node.end_lineno is not None
        assert (node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES) is caught


def test_the_cli_lists_are_the_engines() -> None:
    # copies kept for start-up speed (cli/types.py, cli/options.py say why): equal, in order
    from stringsplice.cli import options, types
    from stringsplice.fields import FIELD_NAMES
    from stringsplice.params import MU_TILDE_PAPER
    from stringsplice.pseudosolution import SCENES

    assert types.FIELD_NAMES == FIELD_NAMES
    assert options.SCENES == SCENES
    assert float(types.POSITIVE.convert(options.MU_TILDE_TEXT, None, None)) == MU_TILDE_PAPER
    assert set(types.FIELD_ALIASES).isdisjoint(FIELD_NAMES)
    assert all(set(v) <= set(FIELD_NAMES) for v in types.FIELD_ALIASES.values())


def test_commands_take_explicit_parameters() -> None:
    # typed signatures, no **kwargs: a misspelt option name is an error mypy sees; the
    # chain's options arrive as one typed object (cli/chainopts.py's ChainArgs)
    import inspect

    from stringsplice.cli.chainopts import ChainArgs
    from stringsplice.cli.main import COMMANDS, cli

    ctx = cli.make_context("stringsplice", ["--help"], resilient_parsing=True)
    for name in COMMANDS:
        command = cli.get_command(ctx, name)
        assert command is not None and command.callback is not None
        sig = inspect.signature(inspect.unwrap(command.callback))
        kinds = {p.kind for p in sig.parameters.values()}
        assert inspect.Parameter.VAR_KEYWORD not in kinds, name
        chain = set(getattr(command.callback, "chain_params", ()))
        # options.collected: a frozen dataclass of the named parameters, one argument
        own = set(getattr(command.callback, "collected_params", ()))
        hints = inspect.get_annotations(inspect.unwrap(command.callback))
        if own:
            into, cls = command.callback.collected_into  # type: ignore[attr-defined]
            assert hints[into] == cls and not own & set(sig.parameters), name
        fitting = set(getattr(command.callback, "fit_params", ()))  # cli/fitopts.FitArgs
        exposed = ({p.name for p in command.params if p.expose_value} - chain - own
                   - fitting)
        assert exposed <= set(sig.parameters), (name, exposed - set(sig.parameters))
        if chain:
            assert hints["settings"] == ChainArgs.__name__, name  # postponed annotations
            assert not chain & set(sig.parameters), name


def test_the_chain_options_are_the_declarations() -> None:
    """The command line's --integrator choices, each integrator's settings with their
    defaults and the chain's settings are made from the declarations (issue 26): no copy.
    Every registered integrator's declared setting is an option, with its default."""
    import click

    from stringsplice.cli.main import cli
    from stringsplice.integrators import DEFAULT_INTEGRATOR, INTEGRATORS, integrator_settings
    from stringsplice.integrators.registry import default_of
    from stringsplice.options import chain_settings
    from stringsplice.settings import declared

    ctx = cli.make_context("stringsplice", ["--help"], resilient_parsing=True)
    command = cli.get_command(ctx, "simulate")
    assert command is not None
    params = {p.name: p for p in command.params if isinstance(p, click.Option)}
    integrator = params["integrator"]
    assert isinstance(integrator.type, click.Choice)
    assert tuple(integrator.type.choices) == tuple(INTEGRATORS)
    assert tuple(INTEGRATORS)[:2] == ("rattle", "dop853")  # the built-ins first
    assert integrator.default == DEFAULT_INTEGRATOR.name == "rattle"
    shared = integrator_settings()
    for name, cls in INTEGRATORS.items():
        assert cls.name == name
        for s in declared(cls):
            assert s.default == getattr(cls(), s.name)
            # a name several integrators share with different defaults: no click default
            # (the chosen integrator's own applies); else that default
            owners = shared[s.name].owners
            one = len({repr(default_of(o, s.name)) for o in owners}) == 1
            assert params[s.name].default == (s.default if one else None), s.name
    for s in chain_settings():
        assert params[s.name].default == s.default
    assert [s.name for s in chain_settings()][:4] == ["n", "grading", "start", "end_mass"]
