"""A scene's TOML text is parsed once (`scene.text.parse_toml`, keyed on the text itself):
an edited file is read anew, and a caller that changes its table changes no one else's."""

import fem_impact
from fem_impact.scene.text import builtin_scene_text, parse_toml

TEXT = 'a = 1\n[b]\nc = [1.0, 2.0]\n'


def test_each_caller_gets_a_table_of_its_own():
    first = parse_toml(TEXT, "test")
    first["b"]["c"].append(3.0)
    first["a"] = 2
    assert parse_toml(TEXT, "test") == {"a": 1, "b": {"c": [1.0, 2.0]}}


def test_an_edited_scene_file_is_read_anew(tmp_path):
    path = tmp_path / "rod.toml"
    text = builtin_scene_text("axial-free")
    path.write_text(text, encoding="utf-8")
    assert fem_impact.load_scene(path).bodies["striker"].mass == 0.2
    path.write_text(text.replace("mass = 0.2 ", "mass = 0.3 "), encoding="utf-8")
    assert fem_impact.load_scene(path).bodies["striker"].mass == 0.3
