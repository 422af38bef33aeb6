"""The package imports downward only (docs/architecture.md, "Layers"), at import time and
inside functions alike, and the layer that the DAG reads imports no numpy."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "model" / "railslosh"

#: low to high; a module may import its own layer and the layers below it
LAYERS = [
    {"errors", "constants", "memory"},
    {"io"},
    {"track"},
    {"quantities"},  # the output registry measures runs over a track (cant deficiency)
    {"vehicle"},
    {"dynamics"},
    {"engine", "excitation"},
    {"simulation"},
    {"damage"},
    {"study.methods"},
    {"study.config"},
    {"study.design"},
    {"study.analysis"},
    {"study.report", "study"},
    {"paper"},
    {"cli", "__main__", "railslosh"},
]
RANK = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}
#: the units that building the DAG imports (workflow/rules/common.smk)
DAG_UNITS = ("railslosh.errors", "railslosh.study.config", "railslosh.study.methods")


def unit(module: str) -> str:
    """The layer unit of a dotted module name: its subpackage, study's by subpackage."""
    parts = module.split(".")
    if len(parts) == 1:
        return "railslosh"
    if parts[1] == "study" and len(parts) > 2:
        return "study." + parts[2]
    return parts[1]


def modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(parts), path


def imports(path: Path) -> set[str]:
    """Every railslosh module that ``path`` imports, at module level or in a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("railslosh")}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            if node.module == "railslosh":  # from railslosh import dynamics
                out |= {f"railslosh.{a.name}" for a in node.names}
            elif node.module.startswith("railslosh"):
                out.add(node.module)
    return out


def test_every_unit_has_a_layer():
    units = {unit(name) for name, _ in modules()}
    assert units <= set(RANK), sorted(units - set(RANK))


def test_no_module_imports_upward():
    upward = []
    for name, path in modules():
        mine = RANK[unit(name)]
        for dep in imports(path):
            u = unit(dep)
            if u in RANK and RANK[u] > mine:
                upward.append(f"{name} imports {dep} ({unit(name)} < {u})")
    assert not upward, "\n".join(upward)


def test_the_dag_layer_imports_no_numpy():
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in DAG_UNITS)
        + "print(' '.join(m for m in ('numpy', 'xarray', 'pandas', 'scipy', 'SALib') "
        "if m in sys.modules))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert proc.stdout.strip() == ""
