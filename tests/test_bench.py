"""Every benchmark script under bench/ loads: what it imports from hexagait still exists.

docs/results.md and docs/performance.md quote these scripts, so a change that breaks
one (a renamed or removed function) fails here, not when someone next measures. Each
script's work runs under ``if __name__ == "__main__"``; loading it under another name
runs its imports and definitions only.
"""

import ast
import importlib.util
import runpy
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "bench"
SCRIPTS = sorted(BENCH.glob("*.py"))
OPTIONAL = {"stable_baselines3": "sb3", "torch": "sb3", "ray": "ray"}
"""Third-party packages an extra brings, and the extra."""


def test_there_are_scripts_and_each_guards_its_work():
    assert len(SCRIPTS) >= 20
    for path in SCRIPTS:
        text = path.read_text()
        assert '__name__ == "__main__"' in text, f"{path.name} runs its work when loaded"
        assert "\ndef main(" in text, f"{path.name} has no main()"


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_a_bench_script_loads(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            for name in names:
                top = (name or "").split(".")[0]
                if top in OPTIONAL and importlib.util.find_spec(top) is None:
                    pytest.skip(f"needs the {OPTIONAL[top]} extra")
    namespace = runpy.run_path(str(path), run_name="bench_smoke")
    assert callable(namespace["main"])  # every script's entry point
