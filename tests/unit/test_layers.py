"""The package's layers: no import cycle, and no module importing from a layer above its own."""

import ast
from pathlib import Path

import simreg_drake

PACKAGE = Path(simreg_drake.__file__).resolve().parent

LAYERS = ["errors", "core", "config", "plants", "blocks", ("extensions", "baseline"), "sim", "viz", "models",
          "experiments", "cli"]
"""Lowest first; a module may import from its own layer and the layers before it."""

RANK = {name: i for i, layer in enumerate(LAYERS) for name in ((layer,) if isinstance(layer, str) else layer)}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield "simreg_drake" + "".join("." + p for p in parts), path


def _imports(module: str, path: Path) -> set[str]:
    """The simreg_drake modules that ``module`` imports (at the top or inside functions)."""
    is_package = path.name == "__init__.py"
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_package else base[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("simreg_drake"):
                out.add(target)
                for alias in node.names:  # `from . import mighty` names a module
                    out.add(f"{target}.{alias.name}")
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("simreg_drake"))
    known = {m for m, _ in _modules()}
    return {t for t in out if t in known and t != module}


def _layer(module: str):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def test_every_module_belongs_to_a_layer():
    """Each module of the package is in one of LAYERS (a new subpackage must be placed)."""
    missing = {m for m, _ in _modules() if _layer(m) is not None and _layer(m) not in RANK and _layer(m) != "__main__"}
    assert not missing


def test_no_module_imports_from_a_layer_above_its_own():
    """Imports only go down (or sideways within a layer): core < config < plants < blocks < ... < cli."""
    bad = []
    for module, path in _modules():
        layer = _layer(module)
        if layer not in RANK:
            continue
        for target in _imports(module, path):
            t_layer = _layer(target)
            if t_layer in RANK and RANK[t_layer] > RANK[layer]:
                bad.append(f"{module} -> {target}")
    assert not bad, bad


def test_no_import_cycle():
    """The module import graph (top-level and function-level imports) has no cycle."""
    graph = {m: _imports(m, p) for m, p in _modules()}
    # A package's __init__ importing its own submodules is not a cycle through them.
    for m in graph:
        graph[m] = {t for t in graph[m] if not (t.startswith(m + ".") and m.count(".") >= 1)}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = 1
        stack.append(m)
        for t in graph.get(m, ()):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t):] + [t])
            elif state.get(t) is None:
                visit(t, stack)
        stack.pop()
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])
    assert not cycles, cycles


def test_the_checker_sees_an_upward_import(tmp_path):
    """The layer check flags a core module that imports from models (the check itself can fail)."""
    fake = tmp_path / "fake.py"
    fake.write_text("from ..models.registry import MODELS\n")
    targets = _imports("simreg_drake.core.fake", fake)
    assert "simreg_drake.models.registry" in targets
    assert RANK[_layer("simreg_drake.models.registry")] > RANK["core"]
