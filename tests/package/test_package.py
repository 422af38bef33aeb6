"""The package's shape: one import name, no import cycles, kernels that import only their
leaves (the layers: tests/package/test_layers.py; what belongs in a module:
docs/architecture.md)."""

import ast
import subprocess
import sys
from importlib.metadata import distribution
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "model" / "railslosh"


def test_import_name_is_railslosh_from_anywhere(tmp_path):
    code = (
        "import railslosh, importlib.util; print(railslosh.__version__); "
        "print(importlib.util.find_spec('model'))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    version, spec = proc.stdout.split()
    assert version == distribution("railslosh").version
    assert spec == "None"  # nothing named `model` is importable


def test_distribution_installs_only_railslosh():
    top = (distribution("railslosh").read_text("top_level.txt") or "").split()
    assert top == ["railslosh"]
    # the source root (what an editable install puts on sys.path) holds only the package
    assert {p.name for p in (ROOT / "model").iterdir() if not p.name.endswith(".egg-info")} == {
        "railslosh"
    }


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(parts), path


def _module_level_imports(name, path):
    """railslosh modules imported at import time (not inside functions)."""
    tree = ast.parse(path.read_text())
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("railslosh")}
        elif isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:
                base = pkg.split(".")
                mod = ".".join(base[: len(base) - node.level + 1] + ([mod] if mod else []))
            if mod.startswith("railslosh"):
                out.add(mod)
                out |= {f"{mod}.{a.name}" for a in node.names}
    return out


def test_no_import_cycles():
    mods = dict(_modules())
    graph = {
        m: {d for d in _module_level_imports(m, p) if d in mods and d != m} for m, p in mods.items()
    }
    # a package's __init__ importing its own submodules is not a cycle of concern;
    # a submodule importing its package's __init__ that imports it back is
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = 1
        stack.append(m)
        for d in graph[m]:
            if d.startswith(m + "."):  # package -> own submodule
                continue
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d) :] + [d])
            elif d not in state:
                visit(d, stack)
        stack.pop()
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])
    assert not cycles, cycles


def test_kernels_import_only_leaves():
    """The compiled kernels' numba cache keys on kernels.py alone: what it imports of the
    package (the constants, the LLVM intrinsics, the per-lane recursion, the target's
    instruction set and the source hash of its ``DEPENDS``) imports nothing of it."""
    leaves = (
        "railslosh.engine.constants",
        "railslosh.engine.llvm",
        "railslosh.engine.lanes",
        "railslosh.engine.isa",
        "railslosh.engine.sources",
    )
    deps = _module_level_imports("railslosh.engine.kernels", PKG / "engine" / "kernels.py")
    assert {d for d in deps if not d.startswith(leaves)} == set()
    for leaf in leaves:
        path = PKG / "engine" / (leaf.rsplit(".", 1)[1] + ".py")
        assert _module_level_imports(leaf, path) == set()
