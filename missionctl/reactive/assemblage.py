"""Assemblages: weighted motor schemas under cooperative coordination.

An instantiated assemblage evaluates each member's arguments and weight every
tick (so motivations modulate behavior, e.g. ``Noise(10) * (0.1 + 0.5 *
curiosity)``) and returns the weighted vector sum, not normalised.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping
from typing import Any

from missionctl.compiler.fsa import Behavior
from missionctl.deliberative.exception_manager import Avoidance
from missionctl.reactive import schemas

_PRIMITIVES: dict[str, Callable[[random.Random], Callable[..., schemas.Vector]]] = {
    "MoveToGoal": lambda rng: schemas.move_to_goal,
    "AvoidStaticObstacles": lambda rng: schemas.avoid_static_obstacles,
    "Noise": lambda rng: schemas.Noise(rng),
    "Stop": lambda rng: schemas.stop,
    "Localize": lambda rng: schemas.stop,  # the exception manager does the localizing
    "SetPose": lambda rng: schemas.stop,  # the executive sets the belief when the state is entered
    "MoveToObject": lambda rng: schemas.move_to_object,
    "AvoidObjects": lambda rng: schemas.avoid_objects,
    "MoveToFreeSpace": lambda rng: schemas.move_to_free_space,
}
#: the avoidance schemas and the index of their safety margin among their arguments
_MARGINS = {"AvoidStaticObstacles": 1, "AvoidObjects": 2}


class Assemblage:
    """One behavior of the FSA, ready to run: its schemas with compiled arguments and weights."""

    def __init__(self, behavior: Behavior, compile_expr: Callable[[Any], Callable[..., Any]], rng: random.Random):
        self.behavior = behavior
        self._members = [
            (_PRIMITIVES[s.name](rng), tuple(compile_expr(e) for _, e in s.args), compile_expr(s.weight))
            for s in behavior.schemas
        ]
        self.localizes = any(s.name == "Localize" for s in behavior.schemas)
        self._avoiding = [(tuple(compile_expr(e) for _, e in s.args), compile_expr(s.weight))
                          for s in behavior.schemas if s.name == "AvoidStaticObstacles"]
        self._pulling = [compile_expr(s.weight) for s in behavior.schemas if s.name == "MoveToGoal"]
        self._margins = [(s.name, tuple(compile_expr(e) for _, e in s.args), compile_expr(s.weight))
                         for s in behavior.schemas if s.name in _MARGINS]
        poses = [s for s in behavior.schemas if s.name == "SetPose"]
        #: (location, heading) of the pose the state declares on entry (MissionLab's Localize), if any
        self.sets_pose = (tuple(compile_expr(e) for _, e in poses[0].args)) if poses else None

    def avoidance(self, C: Any, M: Mapping[str, int], P: Any) -> Avoidance | None:
        """The avoidance this tick (the widest margin if several) and the MoveToGoal pull it must let through;
        None if none.

        The planner asks it, so that the plan leaves the room the avoidance needs.
        """
        found = [Avoidance(float(sphere(C, M, P)), float(margin(C, M, P)), float(weight(C, M, P)))
                 for (sphere, margin), weight in self._avoiding if weight(C, M, P) != 0]
        if not found:
            return None
        pull = sum(float(w(C, M, P)) for w in self._pulling)
        return max(found, key=lambda f: f.safety_margin)._replace(pull=pull)

    def within_margin(self, C: Any, M: Mapping[str, int], P: Any) -> bool:
        """Whether a sensed point is inside the safety margin of one of its (weighted) avoidance schemas."""
        for name, args, weight in self._margins:
            if weight(C, M, P) == 0:
                continue
            margin = float(args[_MARGINS[name]](C, M, P))
            points = C.obstacles if name == "AvoidStaticObstacles" else [
                o for o in C.objects if o.cls == args[0](C, M, P)]
            if schemas.inside_margin(points, margin):
                return True
        return False

    def velocity(self, C: Any, M: Mapping[str, int], P: Any) -> schemas.Vector:
        """The weighted sum of the members' vectors for this tick."""
        vx = vy = 0.0
        for schema, args, weight in self._members:
            w = weight(C, M, P)
            if w == 0:
                continue
            x, y = schema(C, *[a(C, M, P) for a in args])
            vx += w * x
            vy += w * y
        return vx, vy
