"""Imports run one way: backend uses sim_worker, sim_worker imports nothing of backend."""

from __future__ import annotations

import ast
from pathlib import Path

SIM_WORKER = Path(__file__).resolve().parents[2] / "sim_worker"


def imported_modules(source: Path) -> set[str]:
    tree = ast.parse(source.read_text(), filename=str(source))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
            found.add(node.module)
    return found


def test_sim_worker_imports_nothing_of_backend() -> None:
    sources = sorted(SIM_WORKER.rglob("*.py"))
    assert len(sources) > 10
    offending = {
        str(source.relative_to(SIM_WORKER)): sorted(
            name for name in imported_modules(source) if name.split(".")[0] == "backend"
        )
        for source in sources
    }
    assert {path: names for path, names in offending.items() if names} == {}
