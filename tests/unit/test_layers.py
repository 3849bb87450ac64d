"""The package's rooms import only the rooms below them (docs/layout.md).

Read from the source with `ast` (lazy imports inside functions count too), so a module that
reaches up a floor — the model importing a result, a result importing a solver — fails
here, not as an import cycle some day later.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# bottom to top: a room may import itself and the rooms before it, never one after it
FLOORS = ["errors", "outputs", "contact", "scene", "model", "results", "solvers",
          "simulation", "paper", "sweeps", "cli"]
TOP = "fem_impact"          # __init__ and __main__: the public names, lazily
SIBLINGS = ("modal", "compare", "meshes")


def _room(module: str) -> str:
    """The room of a dotted name inside fem_impact (its first component below it)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else TOP


def _imports(path: Path):
    """(lineno, dotted target) of every fem_impact import in a file, functions' included."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from ((node.lineno, a.name) for a in node.names if a.name.startswith("fem_impact"))
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.startswith("fem_impact"):
            if node.module == "fem_impact":       # from fem_impact import X: a room or a public name
                yield from ((node.lineno, f"fem_impact.{a.name}") for a in node.names)
            else:
                yield node.lineno, node.module


def _upward_imports(package: Path):
    found = []
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package.parent).with_suffix("")
        me = _room(".".join(rel.parts))
        if me == TOP or me not in FLOORS:
            continue
        for lineno, target in _imports(path):
            room = _room(target)
            if room in SIBLINGS or room not in FLOORS or room == me:
                continue
            if FLOORS.index(room) > FLOORS.index(me):
                found.append(f"{path.relative_to(package.parent)}:{lineno}: {me} imports {target} ({room} is above it)")
    return found


def test_every_room_is_on_a_floor():
    rooms = {p.stem if p.is_file() else p.name for p in (ROOT / "fem_impact").iterdir()
             if (p.suffix == ".py" or (p / "__init__.py").is_file()) and not p.name.startswith("__")}
    assert rooms == set(FLOORS), "a new module or subpackage of fem_impact/ needs a floor in " \
        f"FLOORS and docs/layout.md: {sorted(rooms ^ set(FLOORS))}"


def test_no_room_imports_a_room_above_it():
    assert _upward_imports(ROOT / "fem_impact") == []


def test_the_check_sees_an_upward_import(tmp_path):
    """The checker itself: a model module that imports a result is reported."""
    package = tmp_path / "fem_impact"
    (package / "model").mkdir(parents=True)
    (package / "model" / "bodies.py").write_text("def f():\n    from fem_impact.results import trust\n")
    (package / "results").mkdir()
    (package / "results" / "trust.py").write_text("from fem_impact.model import bodies\n")
    found = _upward_imports(package)
    assert len(found) == 1 and "model imports fem_impact.results" in found[0]


def test_only_result_assembles_a_result():
    """The pieces of a result never import the module that assembles them."""
    offenders = [f"{p.name}:{n}" for p in sorted((ROOT / "fem_impact" / "results").glob("*.py"))
                 if p.stem != "result" for n, target in _imports(p)
                 if target == "fem_impact.results.result"]
    assert offenders == []
