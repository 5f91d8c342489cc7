"""The exception manager: the deliberative subsystem's answer to a failing plan.

When the process monitor or a motivated trigger raises a mission exception,
the executive hands it here, and the manager returns the repair
(the paper's section 3.2): switch to another state planned afresh from the
current believed pose (e.g. wait in the corridor outside the fax room),
localize and then restart the interrupted plan from the corrected pose, or
simply plan the current goal again. It also owns the planner, so GoTo states
get their waypoints from the same place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from missionctl.compiler.fsa import ExceptionRule
from missionctl.diagnostics import BadInput

Point = tuple[float, float]


@dataclass(frozen=True)
class Repair:
    """What to do about an exception: go to ``state``, and/or ``localize`` and ``replan``."""

    state: str | None = None
    localize: bool = False
    replan: bool = False

    @property
    def target(self) -> str:
        """How the repair reads in the event stream."""
        return self.state or ("recover localize" if self.localize else "replan")


class ExceptionManager:
    """Plans legs for planned states, and repairs plans when exceptions arise."""

    def __init__(self, planner: Any | None = None) -> None:
        self.planner = planner
        self._free: Any = None

    def repair(self, rule: ExceptionRule) -> Repair:
        """The repair an exception's strategy asks for (the executive records it on the event stream)."""
        if rule.strategy == "localize":
            return Repair(localize=True, replan=True)
        if rule.strategy == "replan":
            return Repair(replan=True)
        return Repair(state=rule.target)

    def sees(self, a: Point, b: Point) -> bool:
        """Whether the straight line from ``a`` to ``b`` stays in free configuration space."""
        if self.planner is None:
            return True
        if self._free is None:
            import shapely

            self._free = self.planner.free_space
            shapely.prepare(self._free)
        from shapely import LineString

        return bool(self._free.covers(LineString([a, b])))

    def plan(self, start: Point, goal: Point) -> tuple[list[Point], str | None]:
        """Waypoints from ``start`` to ``goal`` (start excluded), and why planning failed if it did.

        Without a planner, or when the goal cannot be planned to, the reactive
        layer is left to go straight for the goal, as a purely reactive robot would.
        """
        if self.planner is None:
            return [goal], None
        try:
            plan = self.planner.plan(start, goal)
        except BadInput as e:
            return [goal], "; ".join(d.message for d in e.diagnostics)
        return [tuple(p) for p in plan.waypoints[1:]] or [goal], None
