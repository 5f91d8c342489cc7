"""AST -> canonical mission text, the inverse of ``parse``.

One printer serves three readers: people (``compile --format text`` shows
conditions and actions as they would write them), the compiler's messages,
and the round-trip property ``parse(format_module(m)) == m``. Parentheses are
printed only where precedence needs them.
"""

from __future__ import annotations

from missionctl.language import ast

INDENT = "    "

# Binding strength, loosest first; comparisons do not chain.
_PRECEDENCE = {"or": 1, "and": 2, "not": 3, "<": 4, "<=": 4, ">": 4, ">=": 4, "==": 4, "!=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6}
_UNARY = 7
_ATOM = 8
_COMPARISON = 4


def format_module(module: ast.Module) -> str:
    """The whole file, one item after another, a blank line where the kind of item changes."""
    out: list[str] = []
    previous: type | None = None
    for item in module.items:
        lines = _item(item)
        if out and (type(item) is not previous or len(lines) > 1 or _is_multiline(out)):
            out.append("")
        out.extend(lines)
        previous = type(item)
    return "\n".join(out) + "\n" if out else ""


def format_expr(expr: ast.Expr) -> str:
    """An expression as a person would write it (``sound_level > 3 and curiosity > 0.4``)."""
    return _expr(expr, 0)


def format_action(action: ast.Action) -> str:
    """One action, with its ``;``."""
    if isinstance(action, ast.Assign):
        return f"{action.target} {action.op} {format_expr(action.value)};"
    if isinstance(action, ast.Say):
        return f"say {format_expr(action.text)};"
    if isinstance(action, ast.Outcome):
        return f"outcome {action.name};"
    raise TypeError(f"not an action: {action!r}")


def format_number(value: float) -> str:
    """``12`` for 12.0, otherwise the shortest text that reads back as the same float."""
    value = float(value)  # ints are welcome too
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def format_string(value: str) -> str:
    """A string literal with the language's escapes."""
    escaped = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{escaped}"'


# ------------------------------------------------------------------ expressions
def _expr(e: ast.Expr, context: int) -> str:
    """``e`` where an operand binding at least ``context`` is needed; parenthesised if looser."""
    text, strength = _bare(e)
    return f"({text})" if strength < context else text


def _bare(e: ast.Expr) -> tuple[str, int]:
    if isinstance(e, ast.Number):
        text = format_number(e.value) + (f" {e.unit}" if e.unit else "")
        return text, (_UNARY if e.value < 0 else _ATOM)
    if isinstance(e, ast.String):
        return format_string(e.value), _ATOM
    if isinstance(e, ast.Bool):
        return ("true" if e.value else "false"), _ATOM
    if isinstance(e, ast.Name):
        return e.id, _ATOM
    if isinstance(e, ast.Waypoint):
        return "<waypoint>", _ATOM
    if isinstance(e, ast.PointLit):
        return f"({_expr(e.x, 0)}, {_expr(e.y, 0)})", _ATOM
    if isinstance(e, ast.Call):
        return _call(e), _ATOM
    if isinstance(e, ast.Unary):
        if e.op == "not":
            return f"not {_expr(e.operand, _PRECEDENCE['not'])}", _PRECEDENCE["not"]
        return f"-{_expr(e.operand, _UNARY)}", _UNARY
    if isinstance(e, ast.Binary):
        p = _PRECEDENCE[e.op]
        left = _COMPARISON + 1 if p == _COMPARISON else p  # left-associative, except comparisons
        return f"{_expr(e.left, left)} {e.op} {_expr(e.right, p + 1)}", p
    raise TypeError(f"not an expression: {e!r}")


def _call(c: ast.Call) -> str:
    args = [_expr(a, 0) for a in c.args] + [f"{k} = {_expr(v, 0)}" for k, v in c.kwargs]
    return f"{c.func}({', '.join(args)})"


# ------------------------------------------------------------------ declarations
def _item(item: ast.Item) -> list[str]:
    if isinstance(item, ast.Import):
        return [f"import {format_string(item.path)};"]
    if isinstance(item, ast.MotivationDecl):
        bounds = f" range {_expr(item.range[0], 0)} .. {_expr(item.range[1], 0)}" if item.range else ""
        return [f"motivation {item.name} = {_expr(item.initial, 0)}{bounds};"]
    if isinstance(item, ast.ProcessDecl):
        during = f" during {', '.join(item.during)}" if item.during else ""
        return _block(f"process {item.name} every {_expr(item.period, 0)}{during}", item.effects)
    if isinstance(item, ast.Reaction):
        return _block(f"on {_expr(item.condition, 0)}", item.actions)
    if isinstance(item, ast.TriggerDecl):
        head = f"trigger {item.name}{_params(item.params, item.has_params)} = {_expr(item.condition, 0)}"
        return _block(head, item.effects) if item.effects else [head + ";"]
    if isinstance(item, ast.AssemblageDecl):
        head = f"assemblage {item.name}{_params(item.params, item.has_params)}"
        return _lines(head, [[_member(m)] for m in item.members])
    if isinstance(item, ast.MissionDecl):
        return _mission(item)
    raise TypeError(f"not a declaration: {item!r}")


def _params(params: tuple[ast.Param, ...], has_params: bool) -> str:
    if not has_params:
        return ""
    return "(" + ", ".join(
        ("planned " if p.planned else "") + p.name + (f" = {_expr(p.default, 0)}" if p.default else "")
        for p in params) + ")"


def _member(m: ast.Member) -> str:
    weight = f" * {_expr(m.weight, _PRECEDENCE['*'])}" if m.weight else ""  # the grammar's weight is a product
    return f"{_call(m.call)}{weight};"


def _mission(m: ast.MissionDecl) -> list[str]:
    body: list[list[str]] = []
    previous: type | None = None
    for item in m.items:
        lines = _mission_item(item)
        if body and (type(item) is not previous or len(lines) > 1 or len(body[-1]) > 1):
            body.append([""])
        body.append(lines)
        previous = type(item)
    return _lines(f"mission {m.name}", body)


def _mission_item(item: ast.MissionItem) -> list[str]:
    if isinstance(item, ast.StateDecl):
        head = ("start " if item.start else "") + ("terminal " if item.terminal else "") + f"state {item.name}"
        if item.assemblage is not None:
            head += f": {_call(item.assemblage)}"
        if not item.has_body:
            return [head + ";"]
        return _lines(head, [_state_item(i) for i in item.items])
    if isinstance(item, ast.Transition):
        head = f"{', '.join(item.sources)} -> {item.target} when {_expr(item.condition, 0)}"
        return _block(head, item.actions) if item.has_body else [head + ";"]
    if isinstance(item, ast.ExceptionDecl):
        during = f" during {', '.join(item.during)}" if item.during else ""
        chain = ", ".join(str(x) for x in item.strategies)
        return [f"exception {item.name} when {_expr(item.condition, 0)}{during} -> {chain};"]
    if isinstance(item, ast.Reaction):
        return _block(f"on {_expr(item.condition, 0)}", item.actions)
    if isinstance(item, ast.Setting):
        return [f"{item.name} = {_expr(item.value, 0)};"]
    raise TypeError(f"not a mission item: {item!r}")


def _state_item(item: ast.StateItem) -> list[str]:
    if isinstance(item, ast.OnEnter):
        return _block("on enter", item.actions)
    if isinstance(item, ast.OnExit):
        return _block("on exit", item.actions)
    if isinstance(item, ast.Every):
        return _block(f"every {_expr(item.period, 0)}", item.actions)
    return _block(f"on {_expr(item.condition, 0)}", item.actions)


def _block(head: str, actions: tuple[ast.Action, ...]) -> list[str]:
    return _lines(head, [[format_action(a)] for a in actions])


def _lines(head: str, body: list[list[str]]) -> list[str]:
    """``head { ... }`` with the body indented; ``head { }`` when empty."""
    if not body:
        return [head + " { }"]
    return [head + " {"] + [INDENT + line if line else "" for part in body for line in part] + ["}"]


def _is_multiline(out: list[str]) -> bool:
    return bool(out) and out[-1] == "}"
