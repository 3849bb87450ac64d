"""The scene: what is simulated, read from TOML and validated field by field.

* `description` — the frozen dataclasses (Scene, bodies, contacts, solver options);
* `loading` — `load_scene`: built-in names or files, `--set` overrides, every field checked;
* `text` — the TOML text and its overrides; `fields` — one validator per kind of field;
* `law_fields` — a contact law's fields; `theories` — which theory models a flexible body;
* `schema` — the field reference the documentation is generated from;
* `builtin/` — the built-in scene files.

Nothing here imports the model, the solvers or the results.
"""
