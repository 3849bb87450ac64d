"""Scene text: built-in names or TOML files read and parsed, `--set` overrides applied.

Everything that can go wrong before validation (a missing or unreadable file, bytes that
are not UTF-8, TOML that is invalid or nested too deeply, a malformed --set) raises a
SceneError naming the field ("scene" or "--set ...") with a bounded echo of the value.

Sizes are capped before parsing: a scene is a few tables of numbers and short lists (the
built-ins are about 1 kB; meshes are files of their own), so a scene file of more than
MAX_SCENE_BYTES or a --set of more than MAX_OVERRIDE_CHARS is a mistake (a data file
given as the scene, an array pasted in), and parsing it would take seconds to minutes
only to refuse it.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from fem_impact.scene import fields as f
from fem_impact.errors import SceneError

MAX_SCENE_BYTES = 1_000_000       # 1000 times the largest built-in scene
MAX_OVERRIDE_CHARS = 100_000      # one PATH=VALUE; a shell argument holds at most 128 kB


def builtin_scenes() -> dict:
    """Built-in scene names -> one-line descriptions."""
    out = {}
    for item in sorted(resources.files("fem_impact.scene.builtin").iterdir(), key=lambda p: p.name):
        if item.name.endswith(".toml"):
            data = tomllib.loads(item.read_text(encoding="utf-8"))
            out[item.name[:-5]] = data.get("description", "")
    return out


def builtin_scene_text(name: str) -> str:
    """The TOML text of a built-in scene, comments included (`fem-impact scenes --show`)."""
    item = resources.files("fem_impact.scene.builtin") / f"{name}.toml"
    if not item.is_file():
        raise unknown_scene(name)
    return item.read_text(encoding="utf-8")


def unknown_scene(name) -> SceneError:
    """The error of a scene name that is no built-in (and no file)."""
    scenes = builtin_scenes()
    return SceneError("scene", f"unknown built-in scene {f.shown(name)}{f.did_you_mean(name, scenes)}; "
                      f"built-ins: {', '.join(scenes)}, or give a .toml file")


def read_scene_table(name_or_path) -> tuple[dict, str]:
    path = Path(str(name_or_path))
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise SceneError("scene", f"no scene file {f.shown(str(path))}; give a built-in "
                             f"name ({', '.join(builtin_scenes())}) or a .toml file")
        source = f.clip(str(path))
        try:
            with path.open("rb") as file:        # at most one byte past the cap is read
                data = file.read(MAX_SCENE_BYTES + 1)
        except OSError as exc:
            raise SceneError("scene", f"cannot read {source}: {exc.strerror}") from None
        if len(data) > MAX_SCENE_BYTES:
            raise SceneError("scene", f"{source} is larger than {MAX_SCENE_BYTES // 1000} kB: a "
                             "scene is a few tables of numbers and short lists (the built-ins "
                             "are about 1 kB); is this the scene file? Meshes go in a file of "
                             "their own (modes.mesh)")
    else:
        data, source = _builtin_bytes(str(name_or_path)), f"built-in:{name_or_path}"
        if data is None:
            raise unknown_scene(name_or_path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError("scene", f"{source} is not UTF-8 text (byte {exc.start} is "
                         f"{data[exc.start]:#04x}); TOML files are UTF-8: save it as such") from None
    return parse_toml(text, source), source


@functools.lru_cache(maxsize=64)
def _builtin_bytes(name: str):
    """A built-in scene's file (None if there is none), read once per process: package
    data, which a run does not change (a loop over `simulate` reads it once)."""
    item = resources.files("fem_impact.scene.builtin") / f"{name}.toml"
    return item.read_bytes() if item.is_file() else None


def parse_toml(text: str, source: str, field: str = "scene") -> dict:
    """TOML text -> table; SceneError(field) naming `source` if it cannot be read. Each
    text is parsed once (the last PARSED_KEPT kept, keyed on the text itself, so an edited
    file is parsed anew); every caller gets a table of its own to change."""
    try:
        return _own_copy(_parsed(text))
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(field, f"{source} is not valid TOML: {exc}") from None
    except RecursionError:                 # tomllib parses nested arrays recursively
        raise SceneError(field, f"{source} nests arrays or tables too deeply to read; "
                         "scene values are numbers, short lists and tables") from None
    except ValueError as exc:              # e.g. an integer of more than 4300 digits
        raise SceneError(field, f"{source} has a value that cannot be read: "
                         f"{f.clip(str(exc))}") from None


PARSED_KEPT = 64


@functools.lru_cache(maxsize=PARSED_KEPT)
def _parsed(text: str) -> dict:
    return tomllib.loads(text)


def _own_copy(value):
    """A copy of a parsed table: its tables and arrays new, its values (numbers, strings,
    dates: immutable) shared."""
    kind = type(value)                     # tomllib's own: dict and list, never subclasses
    if kind is dict:
        return {k: _own_copy(v) for k, v in value.items()}
    if kind is list:
        return [_own_copy(v) for v in value]
    return value


def parse_override(assignment: str) -> tuple[str, object]:
    """'a.b.c=VALUE' -> ('a.b.c', value); VALUE is parsed as TOML, else taken as a string."""
    if "=" not in assignment:
        raise SceneError("--set", f"expected PATH=VALUE, got {f.shown(assignment)}")
    path, raw = (s.strip() for s in assignment.split("=", 1))
    check_path(path)
    if len(assignment) > MAX_OVERRIDE_CHARS:
        raise SceneError(f"--set {f.clip(path)}", f"has {len(assignment)} characters, more than "
                         f"{MAX_OVERRIDE_CHARS}: scene values are numbers, short lists and tables")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except RecursionError:
        raise SceneError(f"--set {f.clip(path)}", "the value nests arrays too deeply; "
                         "scene values are numbers, short lists and tables") from None
    except ValueError:                     # TOMLDecodeError, or an over-long integer
        value = raw
    return path, value


def check_path(path: str):
    """A --set field path: dot-separated names, none of them empty."""
    if not path:
        raise SceneError("--set", "the field path before '=' is empty; give PATH=VALUE, "
                         "e.g. bodies.rod.modes.count=60")
    if "" in (key.strip() for key in path.split(".")):
        raise SceneError("--set", f"the field path {f.shown(path)} has an empty name between "
                         "dots; give dot-separated names, e.g. bodies.rod.length")


def override_items(overrides) -> list[tuple[str, object]]:
    """(PATH, value) pairs from None, one 'PATH=VALUE' string (one override, not its
    characters), a mapping {PATH: value}, or an iterable of strings and pairs."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [parse_override(overrides)]
    if isinstance(overrides, Mapping):
        overrides = list(overrides.items())
    if isinstance(overrides, (bytes, bytearray)) or not hasattr(overrides, "__iter__"):
        raise SceneError("overrides", "expected 'PATH=VALUE' strings, (PATH, value) pairs or "
                         f"a mapping {{PATH: value}}, got {type(overrides).__name__}")
    items = []
    for item in overrides:
        if isinstance(item, str):
            items.append(parse_override(item))
        elif isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], str):
            items.append((item[0], item[1]))
        else:
            raise SceneError("overrides", f"each override is a 'PATH=VALUE' string or a "
                             f"(PATH, value) pair, got {f.shown(item)}")
    return items


def apply_overrides(table: dict, overrides) -> dict:
    """`table` with the overrides (see `override_items`) set. Only the tables and lists
    along each path are copied, the rest is shared with `table` (a sweep sets a few paths
    on the same table thousands of times): treat both as read-only. PATH.i sets element i
    of a list (e.g. bodies.striker.velocity.0)."""
    table = dict(table)
    for path, value in override_items(overrides):
        check_path(path)
        keys = path.split(".")
        if len(keys) > 2 and keys[0] in ("bodies", "contacts") and keys[1] not in table.get(keys[0], {}):
            kind = "body" if keys[0] == "bodies" else "contact"
            raise SceneError(f"--set {f.clip(path)}", f"no {kind} {f.shown(keys[1])} in this "
                             f"scene; {keys[0]}: {', '.join(table.get(keys[0], {})) or '(none)'}")
        node = table
        for depth, key in enumerate(keys[:-1]):
            child = node.get(key, {})
            vector = isinstance(child, list) and depth == len(keys) - 2
            if not isinstance(child, dict) and not vector:
                raise SceneError(f.clip(".".join(keys[:depth + 1])), "is not a table; cannot "
                                 f"set {f.clip(path)} inside it")
            node[key] = node = list(child) if vector else dict(child)
        if isinstance(node, list):
            _set_element(node, keys[-1], value, path)
        else:
            node[keys[-1]] = value
    return table


def _set_element(vector: list, index: str, value, path: str):
    if not index.isdigit() or int(index) >= len(vector):
        raise SceneError(f.clip(path), f"{f.shown(index)} is no element of this {len(vector)}-element "
                         f"list; use an index from 0 to {len(vector) - 1}")
    vector[int(index)] = value
