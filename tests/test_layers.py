"""The package's layering: no import cycle inside ``cdpr``, and one list of public names.

The module graph is read from the source with ``ast`` (every ``import`` and ``from ... import``
of a ``cdpr`` module, at module level or inside a function), so a cycle that only a late import
hides still fails here."""

import ast
import pathlib

import pytest

import cdpr
from cdpr import _core

PACKAGE = pathlib.Path(cdpr.__file__).parent
STUB = PACKAGE / "_core.pyi"


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules():
    return {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def imported(name: str, path: pathlib.Path, known) -> set:
    """The ``cdpr`` modules that module ``name`` (at ``path``) imports, anywhere in its body."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            # `from . import x` imports the module `x` when there is one, else a name of `stem`.
            targets = [f"{stem}.{alias.name}" if f"{stem}.{alias.name}" in known else stem for alias in node.names]
        else:
            continue
        for target in targets:
            # `import cdpr.a.b` depends on cdpr.a.b (and runs cdpr.a's __init__, an ancestor).
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


def graph():
    known = modules()
    return {name: imported(name, path, known) for name, path in known.items()}


def find_cycle(edges):
    """A cycle of the directed graph ``edges`` as a list of nodes, or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        state[node] = "done"
        stack.pop()
        return None

    for node in sorted(edges):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def package_edges(edges):
    """The graph without the edges from a package's ``__init__`` to its own submodules (it
    gathers them: those edges point down) and from a submodule to its ancestors' ``__init__``
    (importing ``cdpr.a.b`` runs ``cdpr.a`` first: not a dependency of ``b`` on ``a``'s contents
    unless ``b`` imports it by name, which ``imported`` records)."""
    return {name: {t for t in targets if not t.startswith(name + ".")} for name, targets in edges.items()}


def test_the_cycle_finder_finds_cycles():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"a"}}) == ["a", "a"]


def test_the_graph_sees_function_level_and_relative_imports():
    edges = graph()
    # cdpr.cli.common imports cdpr.plot inside a function; cdpr.cli.kinematics imports .common.
    assert "cdpr.plot" in edges["cdpr.cli.common"]
    assert "cdpr.cli.common" in edges["cdpr.cli.kinematics"]
    assert "cdpr.design.metrics" in edges["cdpr.bench.design"]


def test_no_import_cycle_in_the_package():
    cycle = find_cycle(package_edges(graph()))
    assert cycle is None, " -> ".join(cycle)


@pytest.mark.parametrize("lower, upper", [
    ("cdpr._scene", "cdpr.plot"), ("cdpr._scene", "cdpr.html"), ("cdpr.plot", "cdpr.html"),
    ("cdpr.interference", "cdpr.plot"), ("cdpr.design", "cdpr.bench"), ("cdpr.robot", "cdpr.cli"),
])
def test_dependencies_point_down(lower, upper):
    edges = package_edges(graph())
    below = {name for name in edges if name == lower or name.startswith(lower + ".")}
    seen, todo = set(), list(below)
    while todo:
        for target in edges[todo.pop()]:
            if target not in seen:
                seen.add(target)
                todo.append(target)
    assert not any(t == upper or t.startswith(upper + ".") for t in seen), f"{lower} reaches {upper}"


def stub_public_names():
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, ast.Assign) and [t.id for t in node.targets] == ["__all__"]:
            return {e.value for e in node.value.elts if not e.value.startswith("_")}
    raise AssertionError("the stub has no __all__")


def test_all_lists_the_stubs_public_names_and_the_python_ones():
    names = set(cdpr.__all__)
    assert len(names) == len(cdpr.__all__), "a name is listed twice"
    core = {name for name in names if getattr(cdpr, name) is getattr(_core, name, object())}
    assert core - {"__version__"} == stub_public_names(), "cdpr.__all__ against the stub's public names"
    for name in names - core:
        value = getattr(cdpr, name)
        where = getattr(value, "__module__", None) or getattr(value, "__name__", "")
        assert where.startswith("cdpr."), f"{name}: from {where}"
    assert not {name for name in names if name.startswith("_") and name != "__version__"}
