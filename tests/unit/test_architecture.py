"""The layering of docs/architecture.md, checked from the code's own imports (AST, no imports run)."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MAX_LINES = 1000
MAX_FUNCTION_LINES = 120

#: Layer of each top-level part; a module may import only from its own layer or lower ones.
LAYERS = {
    "synthgen.errors": 0, "synthgen._version": 0,
    "synthgen.core": 1,
    "synthgen.dataset": 2, "synthgen.assets": 2,
    "synthgen.scene": 3, "synthgen.scenes": 3,
    "synthgen.backends": 4,
    "synthgen.render": 5, "synthgen.tools": 5, "synthgen.torch": 5,
    "synthgen.testing": 6,
    "synthgen.cli": 7, "synthgen.__main__": 8,
    "synthgen": 2,    # the package face re-exports the dataset reader
    # training/ sits above all of synthgen, in layers of its own (docs/architecture.md)
    "training.config": 9, "training.encoding": 9, "training.camera": 9, "training.viz": 9,
    "training": 9,    # the package face re-exports config and encoding
    "training.data": 10, "training.model": 10,
    "training.eval": 11,
    "training.train": 12, "training.localize": 12,
    "training.experiment": 13,
    "training.cli": 14, "training.__main__": 15,
    "training.testing": 16,   # test support (fake datasets): imported by tests and benchmarks only
}
#: Parts of one layer that must not import each other either (data and model are independent).
PEERS = ("training.data", "training.model")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    files = list((REPO / "synthgen").rglob("*.py")) + list((REPO / "training").rglob("*.py"))
    return {_module_name(p): p for p in files}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """Project modules that ``name`` imports anywhere in its body (inside functions too)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{a.name}" for a in node.names] + [base]
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def _layer(name: str) -> int:
    while name not in LAYERS:
        name = name.rpartition(".")[0]
    return LAYERS[name]


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    graph = {}
    for name, path in modules.items():
        deps = _imports(name, path, known)
        # importing a package's own submodule through the package face is not a dependency on the face
        graph[name] = {d for d in deps if not (name.startswith(d + ".") and modules[d].name == "__init__.py")}
    return graph


def test_no_import_cycles():
    graph = _graph()
    cycles, state = [], {}

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if state.get(dep) == 1:
                cycles.append(stack[stack.index(dep):] + [dep])
            elif dep not in state:
                visit(dep, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)


def test_imports_point_down_the_layers():
    wrong = [f"{a} (layer {_layer(a)}) imports {b} (layer {_layer(b)})"
             for a, deps in _graph().items() for b in deps if _layer(b) > _layer(a)]
    assert not wrong, "\n".join(wrong)


def test_training_data_and_model_are_independent():
    wrong = [f"{a} imports {b}" for a, deps in _graph().items() for b in deps
             for pa in PEERS for pb in PEERS
             if pa != pb and (a == pa or a.startswith(pa + ".")) and (b == pb or b.startswith(pb + "."))]
    assert not wrong, "\n".join(wrong)


def test_every_training_module_has_a_layer():
    """A new module or subpackage of training/ must be placed in LAYERS, not fall back to the package face."""
    loose = [name for name in _modules() if name.startswith("training.")
             and not any(name == k or name.startswith(k + ".") for k in LAYERS if k != "training")]
    assert not loose, loose


def test_no_function_over_120_lines_in_training():
    long = {f"{name}.{node.name}": n for name, p in _modules().items() if name.startswith("training")
            for node in ast.walk(ast.parse(p.read_text()))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and (n := node.end_lineno - node.lineno + 1) > MAX_FUNCTION_LINES}
    assert not long, long


def test_no_module_over_1000_lines():
    long = {name: n for name, p in _modules().items() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_only_the_backends_import_bpy_and_pyrender():
    for name, path in _modules().items():
        tree = ast.parse(path.read_text())
        roots = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        roots |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module
                  and not n.level}
        if "bpy" in roots or "mathutils" in roots:
            assert name in ("synthgen.backends.cycles", "synthgen.backends.cycles_materials"), name
        if "pyrender" in roots or "OpenGL" in roots:
            assert name == "synthgen.backends.raster", name
        if "torch" in roots:
            # the anny body model (--people anny) runs on torch, imported only when chosen
            assert name == "synthgen.torch" or name.startswith(("training", "synthgen.assets.bodies.anny")), name
