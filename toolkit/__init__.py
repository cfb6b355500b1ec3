"""cortical: self-organized forward models (cortical maps) of URDF manipulators, and planning
by gradient descent in additive potential fields sampled on them.

The public API, imported on first use (``import cortical`` itself stays cheap)::

    import cortical
    result = cortical.plan_task("task.yaml")  # a task file, or a cortical.Task
    result.reached, result.summary["final_error"], result.trajectory

``plan_task`` and ``load_task`` (task files), ``Planner`` and ``PlannerSettings`` (the planner
itself), ``PlanResult`` (what it returns), ``Fallback`` (the fallbacks of the method it names),
``CorticalMap`` (the map) and ``Robot`` (the robot).
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# public name -> the module that defines it
_HOMES = {
    "plan_task": "assemble",
    "load_task": "task",
    "Planner": "planner",
    "PlannerSettings": "descent",
    "PlanResult": "record",
    "Fallback": "fallbacks",
    "CorticalMap": "map",
    "Robot": "robot",
}

__all__ = list(_HOMES)


def __getattr__(name: str):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'cortical' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value  # once: the next look-up is an ordinary attribute
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
