"""Contact laws: the force between two surfaces as a function of indentation and its rate.

* `hertz` — Hertz's law and its constants (defined once here);
* `laws` — the one interface every law offers (force, memory, branches, energies);
* `dispatch`, `viscous`, `thornton` — the laws behind it, as integer codes and arrays;
* `parameters` — a scene contact's law as (code, parameter array), closed forms.

Pure physics on numbers and arrays: nothing here imports the scene, model or solvers.
"""
