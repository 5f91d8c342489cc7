"""What the semantic checks share as they walk a program: the analysis being filled in, and how they report.

The checks are split by job (names, expressions, bodies, statements, the
mission's structure) but are one walk: a trigger used in a condition is
checked where it is first used, so the walk of expressions reaches bodies and
bodies reach expressions. They pass one ``Checker`` along, which holds where
the walk is (the chain of bodies being checked, how deep it is), the constants
folded so far, and the diagnostics.

It keeps to the language's limits (``language.limits``) as it goes: it counts
the levels it is inside, the triggers and assemblages it checks on their first
use included, and knows how deep each one goes written out, so no use nests
deeper than MAX_DEPTH (nor does the walk).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from missionctl.compiler.types import UNKNOWN, Type
from missionctl.diagnostics import Diagnostic, Span
from missionctl.language import ast
from missionctl.language.limits import LIMITS_HINT, MAX_DEPTH


@dataclass
class ParamInfo:
    """A trigger or assemblage parameter and the type inferred for it so far."""

    param: ast.Param
    type: Type = UNKNOWN
    symbol: str | None = None  # SYMBOL, ROOM or CLASS when the body passes it on as a bare name


#: a trigger's or assemblage's parameters, by name, while its body is checked (None outside any body)
Scope = dict[str, ParamInfo] | None


@dataclass
class Analysis:
    """What the lowering needs: the resolved namespace, and every diagnostic found."""

    program: Any
    floor_map: Any = None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    motivations: dict[str, tuple[ast.MotivationDecl, float, float, float]] = field(default_factory=dict)
    triggers: dict[str, ast.TriggerDecl] = field(default_factory=dict)
    assemblages: dict[str, ast.AssemblageDecl] = field(default_factory=dict)
    processes: list[ast.ProcessDecl] = field(default_factory=list)
    reactions: list[ast.Reaction] = field(default_factory=list)
    mission: ast.MissionDecl | None = None
    states: dict[str, ast.StateDecl] = field(default_factory=dict)
    places: dict[str, None] = field(default_factory=dict)  # map places used, in order of first use
    params: dict[str, dict[str, ParamInfo]] = field(default_factory=dict)  # decl name -> its parameters

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]


class Checker:
    """The walk's state. ``check_body(name, used_at)`` checks a trigger's or assemblage's body on its first
    use (``bodies.ensure_checked``): given by the caller, so the expressions module stays below the bodies."""

    def __init__(self, a: Analysis, check_body: Callable[[Checker, str, Span | None], bool]):
        self.a = a
        self._check_body = check_body
        self.sources: dict[str, str] = getattr(a.program, "sources", {}) or {}
        self.main_path: str = a.program.main.path
        self.checked: set[str] = set()  # triggers / assemblages whose bodies were checked
        self.checking: list[str] = []  # the chain being checked, for cycles
        self.level = 0  # how many expressions, triggers and assemblages the walk is inside
        self.deepest = 0  # the deepest level reached since the trigger or assemblage being checked began
        self.heights: dict[str, int] = {}  # trigger or assemblage -> the levels it adds where it is used
        self.consts: dict[int, tuple[ast.Expr, float]] = {}  # id -> (node, its value): constant arithmetic
        self.entered: set[str | None] | None = None  # states something enters (for `previous`), when asked
        self.decl_at: dict[str, Span | None] = {}
        self.lines: dict[str, list[str]] = {}  # path -> its lines, for the source line of a diagnostic

    def check_body(self, name: str, used_at: Span | None) -> bool:
        """Check trigger or assemblage ``name`` once; False while it is being checked (a cycle)."""
        return self._check_body(self, name, used_at)

    def reach(self, name: str, where: Span | None) -> bool:
        """A use of trigger or assemblage ``name`` here, written out: within MAX_DEPTH? (an error if not)."""
        level = self.level + self.heights.get(name, 0)
        if level > MAX_DEPTH:
            self.error(f"nested too deeply: '{name}' written out here would nest {level} levels deep, more than "
                       f"{MAX_DEPTH}", where, LIMITS_HINT)
            return False
        self.deepest = max(self.deepest, level)
        return True

    def too_deep(self, span: Span | None) -> None:
        """The walk reached MAX_DEPTH inside the triggers and assemblages being checked."""
        chain = self.checking if len(self.checking) <= 6 else [*self.checking[:3], "...", *self.checking[-2:]]
        self.error(f"nested too deeply: written out, {' -> '.join(chain) or 'this'} nest more than {MAX_DEPTH} "
                   "levels of operators, calls, triggers and assemblages", span, LIMITS_HINT)

    def error(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self._add(message, span, hint, "error")

    def warn(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self._add(message, span, hint, "warning")

    def _add(self, message: str, span: Span | None, hint: str | None, severity: Literal["error", "warning"]) -> None:
        line = None
        if span is not None and span.path in self.sources:
            if span.path not in self.lines:
                self.lines[span.path] = self.sources[span.path].splitlines()
            lines = self.lines[span.path]
            line = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        if span is None:
            span = Span(self.main_path, 1, 1)
        self.a.diagnostics.append(Diagnostic(message, span, severity, hint, line))


def fmt(v: float) -> str:
    """A number as messages show it."""
    return f"{v:g}"
