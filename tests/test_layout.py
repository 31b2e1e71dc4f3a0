"""Package layout: the pipeline deck -> model -> analyses -> results -> plots -> cli.

Every module's imports are read with ``ast`` (top level and inside functions, so
lazy imports count): no import cycle between the packages, numerics never import
plotting, matplotlib or the CLI, and the deck loader does not pull in the heavy
libraries (checked in a fresh interpreter).
"""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "rotordrop_cli"
PACKAGES = ("deck", "model", "analyses", "kernels", "results", "plots")
NUMERICS = ("deck", "model", "analyses", "kernels", "results", "sweep", "runner")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text(), str(path))
    here = _module_name(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package[: len(package) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names}
    return out


def _graph() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in ROOT.rglob("*.py")}


def _stage(module: str) -> str | None:
    """The pipeline stage (sub-package or top-level module) of a rotordrop_cli module."""
    parts = module.split(".")
    if parts[0] != "rotordrop_cli" or len(parts) < 2:
        return None
    return parts[1]


def _package_edges(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {p: set() for p in PACKAGES}
    for mod, names in graph.items():
        src = _stage(mod)
        if src not in PACKAGES:
            continue
        for name in names:
            dst = _stage(name)
            if dst in PACKAGES and dst != src:
                edges[src].add(dst)
    return edges


def _cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle in ``edges`` as a path [a, b, ..., a], or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(edges.get(n, ())):
            if state.get(m) == 1:
                return [*stack[stack.index(m) :], m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(edges):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_the_walker_sees_lazy_and_relative_imports(tmp_path: Path) -> None:
    src = ROOT / "analyses" / "unbalance.py"
    names = _imports(src)
    assert "rotordrop_cli.model.amb_linear" in names
    assert "scipy.optimize" in names
    # a cycle is found when there is one
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_between_the_packages() -> None:
    edges = _package_edges(_graph())
    assert _cycle(edges) is None, f"import cycle between packages: {_cycle(edges)}"


def test_numerics_never_import_plots_cli_or_matplotlib() -> None:
    bad = []
    for mod, names in _graph().items():
        if _stage(mod) not in NUMERICS:
            continue
        for name in names:
            top = name.split(".")
            if top[0] == "matplotlib" or (
                top[0] == "rotordrop_cli" and len(top) > 1 and top[1] in ("plots", "cli", "report")
            ):
                bad.append(f"{mod} imports {name}")
    assert not bad, bad


@pytest.mark.parametrize(
    ("module", "heavy"),
    [
        # pint: the unit registry is built on first use
        ("rotordrop_cli.deck.loader", ["matplotlib", "dask", "scipy.signal", "pint", "scipy"]),
        # numba: the transient (kernels) is imported only when a deck asks for it
        ("rotordrop_cli.runner", ["matplotlib", "dask", "distributed", "scipy.signal", "numba"]),
        ("rotordrop_cli.cli", ["matplotlib", "dask", "scipy.signal", "numba", "h5py"]),
        # the console script: typer and pydantic only once it knows it needs them
        ("rotordrop_cli.entry", ["typer", "pydantic", "numpy", "rich", "rotordrop_cli.deck"]),
    ],
)
def test_importing_does_not_pull_in_heavy_libraries(module: str, heavy: list[str]) -> None:
    """Start-up: what a module costs at import (checked in a fresh interpreter)."""
    code = (
        f"import json, sys; import {module}; "
        f"print(json.dumps([m for m in {heavy!r} if m in sys.modules]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []


def test_the_unit_registry_is_built_on_first_use_without_dask() -> None:
    code = (
        "import json, sys\n"
        "from rotordrop_cli.deck.units import to_si\n"
        "before = 'pint' in sys.modules\n"
        "v = [to_si('3.527 in', 'm'), to_si('30000 rpm', 'rad/s'), to_si('60 cpm', 'rad/s')]\n"
        "print(json.dumps([before, 'pint' in sys.modules, 'dask' in sys.modules, v]))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    before, after, dask, v = json.loads(out.stdout.strip().splitlines()[-1])
    assert (before, after, dask) == (False, True, False)
    assert v == pytest.approx([3.527 * 0.0254, 30000 * math.pi / 30, 2 * math.pi], rel=1e-12)
