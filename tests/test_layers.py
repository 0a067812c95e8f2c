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
        "hexagait.glbackend",
        "hexagait.facts",
        "hexagait.provenance",
        "hexagait.fields",
        "hexagait.outputs",
        "hexagait.pool",
        "hexagait.terrain",
    ),
    ("hexagait.robot",),
    ("hexagait.states", "hexagait.scenario", "hexagait.gaits"),
    ("hexagait.sim",),
    ("hexagait.reward",),
    ("hexagait.env",),
    ("hexagait.walk", "hexagait.sb3"),
    ("hexagait.learning",),
    (
        "hexagait.analysis",
        "hexagait.pipeline",
        "hexagait.hardware",
        "hexagait.steering",
        "hexagait.recovery",
    ),
    ("hexagait.experiments",),
    ("hexagait.viz",),
    (
        "hexagait.cli",
        "hexagait.cli_io",
        "hexagait.cli_options",
        "hexagait.cli_robot",
        "hexagait.cli_studies",
        "hexagait.__main__",
    ),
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


def layer_of(module: str) -> int | None:
    """The module's layer, or None where no entry names it (``hexagait`` names the package's
    own ``__init__`` only, not every module under it)."""
    best, depth = None, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            names_it = module == prefix or (
                prefix != "hexagait" and module.startswith(prefix + ".")
            )
            if names_it and len(prefix) > depth:
                best, depth = index, len(prefix)
    return best


def layer(module: str) -> int:
    found = layer_of(module)
    assert found is not None, f"{module} is in no layer: add it to LAYERS and docs/architecture.md"
    return found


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


def test_every_module_is_in_a_layer_and_the_rule_can_tell():
    assert [m for m in map(module_name, SOURCES) if layer_of(m) is None] == []
    assert layer_of("hexagait.unlisted") is None  # a new module must be placed
    assert layer_of("hexagait") == 0 and layer_of("hexagait.sim.sensing") == 3


def top_level_imports(tree: ast.Module) -> set[str]:
    """The hexagait modules a file imports when it is imported (not inside a function, nor
    under ``if TYPE_CHECKING``)."""
    module_level = ast.Module(
        body=[
            node
            for node in tree.body
            if not (isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test))
        ],
        type_ignores=[],
    )
    return {
        name
        for node in module_level.body
        if isinstance(node, ast.Import | ast.ImportFrom)
        for name in imported(ast.Module(body=[node], type_ignores=[]))
    }


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (module -> modules it imports), or None."""
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(node: str, path: list[str]) -> list[str] | None:
        state[node] = 1
        for child in sorted(graph.get(node, ())):
            if state.get(child) == 1:
                return [*path[path.index(child) :], child]  # on the path: a cycle
            if child not in state and (found := visit(child, [*path, child])):
                return found
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (found := visit(start, [start])):
            return found
    return None


def test_no_module_imports_itself_through_others_when_imported():
    graph = {module_name(p): top_level_imports(ast.parse(p.read_text())) for p in SOURCES}
    for imports in graph.values():
        imports.discard("hexagait")  # the package's __init__ runs first, always
    assert find_cycle(graph) is None, f"an import cycle: {' -> '.join(find_cycle(graph))}"
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def imports_mujoco(tree: ast.Module) -> bool:
    """Whether a file imports MuJoCo at run time (anywhere, but under ``if TYPE_CHECKING``)."""
    checked = {
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for inner in ast.walk(node)
    }
    for node in ast.walk(tree):
        if id(node) in checked:
            continue
        if isinstance(node, ast.Import) and any(
            a.name.split(".")[0] == "mujoco" for a in node.names
        ):
            return True
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "mujoco":
            return True
    return False


def test_below_the_simulator_only_the_model_builder_imports_mujoco():
    # docs/architecture.md: robot and states do not import MuJoCo except robot.mjcf, so
    # that the robot's description, its states and the scenario stay plain Python.
    below = [p for p in SOURCES if layer(module_name(p)) < layer("hexagait.sim")]
    importing = {module_name(p) for p in below if imports_mujoco(ast.parse(p.read_text()))}
    assert importing == {"hexagait.robot.mjcf"}
    assert imports_mujoco(ast.parse("import mujoco.viewer"))
    assert not imports_mujoco(ast.parse("if TYPE_CHECKING:\n    from mujoco import MjModel"))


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
