"""The package's import arrows point down: orchestrator -> sila_core; within sila_core the hand model
(data and kinematics) sits below the simulator, which sits below the env; no import circles."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CORE = REPO / "sila_core"


def _module(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


FILES = {_module(p): p for p in CORE.rglob("*.py")}


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at any depth (function-level imports count). `from pkg import
    sub` is an import of `pkg.sub` where that is a module, else of `pkg`."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.update(f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in FILES else node.module
                       for a in node.names)
    return out


MODULES = {m: _imports(p) for m, p in FILES.items()}


def _forbidden(package: str, banned: tuple[str, ...]) -> list[str]:
    return [f"{m} imports {i}" for m, imps in sorted(MODULES.items()) if m == package or m.startswith(package + ".")
            for i in sorted(imps) if any(i == b or i.startswith(b + ".") for b in banned)]


def test_sila_core_never_imports_orchestrator() -> None:
    assert _forbidden("sila_core", ("orchestrator",)) == []


@pytest.mark.parametrize("package, banned", [
    ("sila_core.model", ("sila_core.sim", "sila_core.env", "sila_core.learning", "sila_core.control", "pybullet")),
    ("sila_core.sim", ("sila_core.env", "sila_core.learning", "sila_core.control", "sila_core.motion")),
    ("sila_core.env", ("sila_core.learning", "sila_core.control")),
])
def test_lower_layers_do_not_import_upper_ones(package: str, banned: tuple[str, ...]) -> None:
    assert _forbidden(package, banned) == []


def test_no_import_circles_within_sila_core() -> None:
    # Module-level graph between sila_core modules; a package's __init__ re-exports are edges too.
    graph = {m: {i for i in imps if i in MODULES and i != m} for m, imps in MODULES.items()}
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycle = stack[stack.index(n):] + [n]
                # A package importing its own submodule (and back) is Python's normal re-export.
                if not all(a.startswith(b + ".") or b.startswith(a + ".") for a, b in zip(cycle, cycle[1:], strict=False)):
                    cycles.append(cycle)
            elif n not in state:
                visit(n, stack + [n])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []
