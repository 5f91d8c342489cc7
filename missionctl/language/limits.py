"""The limits of the language: how big a mission may grow before it is refused, with a reason.

Each limit is far beyond any mission a person writes or ``missionctl import``
makes (docs/language.md, "Limits", gives the largest shipped values), and each
stands where something downstream would otherwise recurse past Python's stack,
grow quadratically or exponentially, or leave the range of a float. A mission
that crosses one is refused at ``file:line:col`` like any other mistake.
"""

from __future__ import annotations

from typing import Any

#: what a message about a limit adds
LIMITS_HINT = "the language's limits keep every mission quick to check and to run (docs/language.md, Limits)"

#: the deepest an expression may nest, counting operators, calls and the triggers and assemblages it uses
#: written out: every walker of expressions (analysis, lowering, printer, code generation) recurses once a
#: level, and Python's compiler refuses source nested 200 brackets deep
MAX_DEPTH = 100
#: the most nodes an expression may have, triggers written out: a trigger used twice in a trigger used twice...
#: doubles at each level, and the executive evaluates the whole of it every tick
MAX_SIZE = 10_000
#: the longest name, in characters: Linux's longest file name (a name is shown in messages, and "did you mean"
#: compares it with every name known there)
MAX_NAME = 255
#: the longest string literal, in characters as written: an import path (Linux's own limit is 4,096) or a
#: `say` text (4,096 characters take about five minutes to speak)
MAX_STRING = 4096
#: the most edges of the FSA: transitions once `any` is expanded (one per other non-terminal state) and the
#: states each exception guards (without `during`, every non-terminal one), so states x `any` transitions or
#: x exceptions, which grow with the square of the file; the executive compiles a condition for each
MAX_EDGES = 50_000
#: the most exceptions of a mission: `check` compares every pair of them
MAX_EXCEPTIONS = 200
#: the most primitive motor schemas one state's behavior flattens to: an assemblage of two copies of an
#: assemblage of two copies... doubles at each level, and every schema runs every tick
MAX_SCHEMAS = 1000


class TooComplex(ValueError):
    """An expression would nest deeper than MAX_DEPTH or grow larger than MAX_SIZE; ``node`` is where."""

    def __init__(self, node: Any, depth: int, size: int) -> None:
        self.node, self.depth, self.size = node, depth, size
        super().__init__(self.message)

    @property
    def message(self) -> str:
        if self.depth > MAX_DEPTH:
            return f"nested too deeply: more than {MAX_DEPTH} levels of operators and calls"
        return f"too long: more than {MAX_SIZE:,} operators and operands"
