"""The package's layers (docs/architecture.md): every import runs downward or within a layer."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "hexagait"

LAYERS = (
    (
        "hexagait",
        "hexagait.atomic",
        "hexagait.checkpoint",
        "hexagait.tomlfile",
        "hexagait.memory",
        "hexagait.provenance",
        "hexagait.fields",
        "hexagait.outputs",
        "hexagait.terrain",
    ),
    ("hexagait.robot",),
    ("hexagait.states", "hexagait.scenario", "hexagait.gaits"),
    ("hexagait.sim",),
    ("hexagait.reward",),
    ("hexagait.env",),
    ("hexagait.walk", "hexagait.sb3"),
    ("hexagait.learning",),
    ("hexagait.analysis", "hexagait.hardware", "hexagait.steering", "hexagait.recovery"),
    ("hexagait.experiments",),
    ("hexagait.viz",),
    ("hexagait.cli", "hexagait.cli_io", "hexagait.__main__"),
)
"""Lowest first; a module is in the layer of the longest prefix that names it."""

RUN_FILES = (
    "config.toml",
    "agent.npz",
    "metrics.csv",
    "evaluation.json",
    "report.html",
    "walk.mp4",
)


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer(module: str) -> int:
    best, depth = -1, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > depth:
                best, depth = index, len(prefix)
    assert best >= 0, f"{module} is in no layer: add it to LAYERS and docs/architecture.md"
    return best


def imported(tree: ast.AST) -> set[str]:
    """Every hexagait module a file imports, at the top or inside a function."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("hexagait")}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hexagait"):
            for alias in node.names:  # ``from hexagait import states`` imports a module
                candidate = f"{node.module}.{alias.name}"
                is_module = (PACKAGE.parent / Path(*candidate.split("."))).with_suffix(".py")
                out.add(candidate if is_module.is_file() else node.module)
    return out


SOURCES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_import_runs_upward(path):
    module = module_name(path)
    upward = [name for name in imported(ast.parse(path.read_text())) if layer(name) > layer(module)]
    assert not upward, f"{module} (layer {layer(module)}) imports {upward} from above"


def test_the_run_layout_is_named_in_one_module():
    naming = set()
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value in RUN_FILES:
                naming.add(module_name(path))
    assert naming == {"hexagait.learning.rundir"}


def test_fault_strings_are_parsed_in_one_module():
    # A fault string is split at its colons: only the scenario does that (the terrain's
    # own text, KIND:DIFFICULTY:SEED, only its module).
    splitting = set()
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("partition", "split")
                and any(isinstance(a, ast.Constant) and a.value == ":" for a in node.args)
            ):
                splitting.add(module_name(path))
    assert splitting == {"hexagait.scenario", "hexagait.terrain"}
