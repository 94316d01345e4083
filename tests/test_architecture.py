"""The package's import structure: layers point down, and no import cycle."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "mtshapelets"
#: the layers above the core; the core never imports them, not even lazily
UPPER = ("io", "evaluation", "plotting", "cli", "report", "ros2", "sweep", "__main__")


def _modules():
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _resolve(name):
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name


def _is_type_checking(node):
    test = node.test
    return isinstance(test, ast.Name | ast.Attribute) and "TYPE_CHECKING" in ast.unparse(test)


def _imports(module, top_level_only):
    """The package modules that ``module`` imports (at module level, or anywhere)."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    if top_level_only:
        nodes, todo = [], list(tree.body)
        while todo:  # module level, including try/if blocks, but not TYPE_CHECKING
            node = todo.pop()
            if isinstance(node, ast.If) and _is_type_checking(node):
                continue
            if isinstance(node, ast.Try | ast.If):
                todo.extend(node.body + node.orelse + getattr(node, "finalbody", []))
                for h in getattr(node, "handlers", []):
                    todo.extend(h.body)
            nodes.append(node)
    else:
        nodes = list(ast.walk(tree))
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                if path.name != "__init__.py":
                    base = base[:-1]
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            names = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            if name.split(".")[0] == "mtshapelets":
                target = _resolve(name)
                # a submodule's import of its own package is no cycle: the
                # package is initialised first
                if target and target != module and not module.startswith(target + "."):
                    found.add(target)
    return found


def _layer(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _cycles(graph):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


@pytest.mark.parametrize("top_level_only", [True, False])
def test_no_import_cycle(top_level_only):
    # not even through an import inside a function (detector <-> model_io was one)
    graph = {m: _imports(m, top_level_only=top_level_only) for m in MODULES}
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _layer(m) not in UPPER))
def test_the_core_never_imports_an_upper_layer(module):
    upper = sorted(t for t in _imports(module, top_level_only=False) if _layer(t) in UPPER)
    assert upper == [], f"{module} imports {upper}"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _layer(m) == "_kernels"))
def test_kernels_import_only_kernels_and_flags(module):
    allowed = {"_kernels", "_config"}
    assert {_layer(t) for t in _imports(module, top_level_only=False)} <= allowed
