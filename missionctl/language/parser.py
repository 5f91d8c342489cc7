"""Mission text -> typed AST (``parse``), or a syntax error a person can act on.

Lark's LALR parser runs with the Transformer embedded, so no parse tree is
built: each rule becomes its AST node as soon as it is reduced. Lark cannot
give rule positions to an embedded Transformer, so the grammar keeps every
token and the spans are built here from the tokens' own positions. Syntax
errors are translated from Lark's terminal names into words ("expected ';'
or '{'", "expected a state name") with file:line:col; the first is raised as
``BadInput``. So is the first input beyond the language's limits
(``language.limits``): an expression nested too deeply or too long, a string
too long, a number beyond the range of a float.
"""

from __future__ import annotations

import math
import re
import threading
from bisect import bisect_left
from functools import cache, lru_cache
from typing import Any, NamedTuple, cast

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean
from missionctl.language import ast
from missionctl.language.limits import LIMITS_HINT, MAX_NAME, MAX_STRING, TooComplex
from missionctl.resources import data_dir
from missionctl.units import UNITS

#: the reserved words of the language (mission-language.md)
KEYWORDS = frozenset(
    "import motivation range process every during trigger assemblage planned mission start terminal state on"
    " enter exit when any previous exception recover replan say outcome and or not true false".split())

#: escapes inside strings: the spec's two, plus newline and tab so that every string can be printed
ESCAPES = {'"': '"', "\\": "\\", "n": "\n", "t": "\t"}

# Tokens that carry meaning; the others (punctuation, most keywords) only shape the parse.
_MEANINGFUL = frozenset({"NAME", "NUMBER", "STRING", "START", "TERMINAL", "PLANNED", "ANY", "PREVIOUS",
                         "RECOVER", "REPLAN", "COMPARE_OP"})
_NUMBER = re.compile(r"([0-9.eE+-]+)[ \t]*(\S*)")
_ESCAPE = re.compile(r"\\(.)")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
# Where a string or a comment may start: the scan for an unterminated one jumps from one to the next.
_STRING_OR_COMMENT = re.compile(r'["/]')
_current = threading.local()  # the path being parsed, for the spans the embedded Transformer builds


#: syntax errors reported for one file at the most (after that the rest is noise)
MAX_SYNTAX_ERRORS = 10


def parse(text: str, path: str = "<string>") -> ast.Module:
    """Parse one mission file; raises BadInput with its syntax errors.

    After an unexpected token the parser drops it and goes on (Lark's LALR
    ``on_error``), so one run reports the mistakes of several statements. A
    further error is reported only once the parser has passed a ``;`` or ``}``
    since the last one: the tokens dropped while it finds its feet again are one
    mistake, not many.
    """
    _current.path = path
    found: list[Diagnostic] = []
    last = [-1]  # where the last error was, as an offset

    def fresh(at: int) -> bool:
        return last[0] < 0 or any(c in text[last[0]:at] for c in ";}")

    def recover(e: UnexpectedInput) -> bool:
        if not isinstance(e, UnexpectedToken) or e.token.type == "$END" or len(found) >= MAX_SYNTAX_ERRORS:
            return False
        at = e.token.start_pos or 0
        if fresh(at):
            found.append(_syntax_diagnostic(e, text, path))
        last[0] = at + 1
        return True

    try:
        # the embedded _AstBuilder turns the tree into the module's items as it parses
        items = cast("tuple[ast.Item, ...]", _parser().parse(text, on_error=recover))
    except TooComplex as e:
        raise BadInput.at(f"expression {e.message}", e.node.span, hint=LIMITS_HINT) from None
    except UnexpectedInput as e:
        at = len(text) if isinstance(e, UnexpectedToken) and e.token.type == "$END" else _error_offset(e, text)
        if not found or (fresh(at) and len(found) < MAX_SYNTAX_ERRORS):
            found.append(_syntax_diagnostic(e, text, path))
    if found:
        raise BadInput(found)
    return ast.Module(path, items)


def _error_offset(e: UnexpectedInput, text: str) -> int:
    if isinstance(e, UnexpectedToken):
        return e.token.start_pos or 0
    return getattr(e, "pos_in_stream", len(text)) or 0


@cache
def _parser() -> Lark:
    """The grammar, analysed once per process (and cached on disk by Lark across processes)."""
    grammar = (data_dir("grammar") / "mission.lark").read_text(encoding="utf-8") + _unit_terminal()
    return Lark(grammar, parser="lalr", lexer="basic", keep_all_tokens=True, maybe_placeholders=True,
                cache=True, transformer=_AstBuilder())


def _unit_terminal() -> str:
    """The grammar's UNIT terminal from ``units.UNITS``: longest first (``m/s`` before ``m``, ``min`` before
    ``m``), and never the start of a name (``3 sec`` is 3 then the name ``sec``)."""
    units = "|".join(re.escape(u).replace("/", "\\/") for u in sorted(UNITS, key=len, reverse=True))
    return f"\n%override UNIT: /({units})(?![A-Za-z0-9_])/\n"


# ------------------------------------------------------------------ AST building
class _Seq(NamedTuple):
    """An intermediate list (names, actions, params) with its spans; ``kind`` is its rule."""

    kind: str
    items: tuple[Any, ...]
    spans: tuple[Span | None, ...]
    span: Span | None


_EMPTY = _Seq("", (), (), None)


def _span(children: list[Any]) -> Span | None:
    """From the first child's start to the last child's end (the hot path of parsing: kept plain)."""
    first = last = None
    for x in children:
        if x is not None and (isinstance(x, Token) or getattr(x, "span", None) is not None):
            first = x
            break
    for x in reversed(children):
        if x is not None and (isinstance(x, Token) or getattr(x, "span", None) is not None):
            last = x
            break
    if first is None or last is None:
        return None
    if isinstance(first, Token):  # the lexer's tokens all have positions
        line, col = first.line or 1, first.column or 1
    else:
        line, col = first.span.line, first.span.col
    if isinstance(last, Token):
        end_line, end_col = last.end_line, last.end_column
    else:
        end_line, end_col = last.span.end_line, last.span.end_col
    return Span(_current.path, line, col, end_line, end_col)


def _tok_span(tok: Token) -> Span:
    return Span(_current.path, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def _meaning(children: list[Any]) -> list[Any]:
    """Children without absent optionals and the tokens that only shape the parse."""
    return [c for c in children if c is not None and (not isinstance(c, Token) or c.type in _MEANINGFUL)]


def _pick(children: list[Any], kind: str) -> _Seq:
    """The optional list ``kind`` (``during``, ``params``, ``block``...), empty if absent."""
    return next((c for c in children if isinstance(c, _Seq) and c.kind == kind), _EMPTY)


def _has(children: list[Any], kind: str) -> bool:
    return any(isinstance(c, _Seq) and c.kind == kind for c in children)


def _token(children: list[Any], kind: str) -> Token | None:
    return next((c for c in children if isinstance(c, Token) and c.type == kind), None)


def _name(children: list[Any]) -> Token:
    """The NAME token of a rule whose grammar requires one."""
    return next(c for c in children if isinstance(c, Token) and c.type == "NAME")


def _exprs(children: list[Any]) -> list[Any]:
    return [c for c in children if isinstance(c, ast.Node)]


def _unescape(tok: Token) -> str:
    if len(tok.value) - 2 > MAX_STRING:
        raise BadInput.at(f"string too long: {len(tok.value) - 2:,} characters, at most {MAX_STRING:,}",
                          _tok_span(tok), hint=LIMITS_HINT)

    def one(m: re.Match[str]) -> str:
        if m.group(1) not in ESCAPES:
            at = _tok_span(tok)
            col = at.col + m.start()
            raise BadInput.at(f"unknown escape '\\{m.group(1)}' in a string (escapes: \\\" \\\\ \\n \\t)",
                              Span(at.path, at.line, col, at.line, col + 2))
        return ESCAPES[m.group(1)]

    return _ESCAPE.sub(one, tok.value[1:-1])


def _binary(op: str) -> Any:
    def build(self: _AstBuilder, c: list[Any]) -> ast.Binary:
        left, right = _meaning(c)
        return ast.Binary(op, left, right, span=_span(c))

    return build


def _assign(op: ast.AssignOp) -> Any:
    def build(self: _AstBuilder, c: list[Any]) -> ast.Assign:
        target, value = _meaning(c)
        return ast.Assign(str(target), op, value, span=_span(c), parts={"target": _tok_span(target)})

    return build


def _seq(kind: str, items: list[Any], spans: list[Span | None], children: list[Any]) -> _Seq:
    return _Seq(kind, tuple(items), tuple(spans), _span(children))


class _AstBuilder(Transformer[Token, tuple[ast.Item, ...]]):
    """One method per grammar rule (or alias); each returns its AST node."""

    def start(self, c: list[Any]) -> tuple[ast.Item, ...]:
        return tuple(c)

    def import_(self, c: list[Any]) -> ast.Import:
        (path,) = _meaning(c)
        return ast.Import(_unescape(path), span=_span(c), parts={"path": _tok_span(path)})

    def motivation(self, c: list[Any]) -> ast.MotivationDecl:
        name = _name(c)
        initial = _exprs(c)[0]
        range_ = _pick(c, "range").items
        return ast.MotivationDecl(str(name), initial, (range_[0], range_[1]) if range_ else None, span=_span(c),
                                  parts={"name": _tok_span(name)})

    def range_(self, c: list[Any]) -> _Seq:
        bounds = _exprs(c)
        return _seq("range", bounds, [b.span for b in bounds], c)

    def process(self, c: list[Any]) -> ast.ProcessDecl:
        name = _name(c)
        period, *effects = _exprs(c)
        during = _pick(c, "during")
        return ast.ProcessDecl(str(name), period, during.items, tuple(effects), span=_span(c),
                               parts={"name": _tok_span(name), "during": during.spans})

    def during(self, c: list[Any]) -> _Seq:
        names = _meaning(c)
        return _seq("during", [str(n) for n in names], [_tok_span(n) for n in names], c)

    def reaction(self, c: list[Any]) -> ast.Reaction:
        (condition,) = _exprs(c)
        return ast.Reaction(condition, _pick(c, "block").items, span=_span(c))

    def trigger(self, c: list[Any]) -> ast.TriggerDecl:
        name = _name(c)
        (condition,) = _exprs(c)
        return ast.TriggerDecl(str(name), _pick(c, "params").items, condition, _pick(c, "block").items,
                               has_params=_has(c, "params"), span=_span(c), parts={"name": _tok_span(name)})

    def params(self, c: list[Any]) -> _Seq:
        params = _exprs(c)
        return _seq("params", params, [p.span for p in params], c)

    def param(self, c: list[Any]) -> ast.Param:
        name = _name(c)
        default = next(iter(_exprs(c)), None)
        return ast.Param(str(name), default, _token(c, "PLANNED") is not None, span=_span(c),
                         parts={"name": _tok_span(name)})

    def assemblage(self, c: list[Any]) -> ast.AssemblageDecl:
        name = _name(c)
        return ast.AssemblageDecl(str(name), _pick(c, "params").items, tuple(_exprs(c)),
                                  has_params=_has(c, "params"), span=_span(c), parts={"name": _tok_span(name)})

    def member(self, c: list[Any]) -> ast.Member:
        call, *weight = _exprs(c)
        return ast.Member(call, weight[0] if weight else None, span=_span(c))

    def bare_call(self, c: list[Any]) -> ast.Call:
        (name,) = c
        return ast.Call(str(name), span=_span(c))

    def mission(self, c: list[Any]) -> ast.MissionDecl:
        name = _name(c)
        return ast.MissionDecl(str(name), tuple(_exprs(c)), span=_span(c), parts={"name": _tok_span(name)})

    def state(self, c: list[Any]) -> ast.StateDecl:
        name = _name(c)
        call = next(iter(_exprs(c)), None)
        return ast.StateDecl(str(name), _token(c, "START") is not None, _token(c, "TERMINAL") is not None, call,
                             _pick(c, "body").items, has_body=_has(c, "body"),
                             span=_span(c), parts={"name": _tok_span(name)})

    def state_body(self, c: list[Any]) -> _Seq:
        items = _exprs(c)
        return _seq("body", items, [i.span for i in items], c)

    def on_enter(self, c: list[Any]) -> ast.OnEnter:
        return ast.OnEnter(_pick(c, "block").items, span=_span(c))

    def on_exit(self, c: list[Any]) -> ast.OnExit:
        return ast.OnExit(_pick(c, "block").items, span=_span(c))

    def every(self, c: list[Any]) -> ast.Every:
        (period,) = _exprs(c)
        return ast.Every(period, _pick(c, "block").items, span=_span(c))

    def transition(self, c: list[Any]) -> ast.Transition:
        sources = _pick(c, "sources")
        target = next(x for x in c if isinstance(x, Token) and x.type in ("NAME", "PREVIOUS"))
        (condition,) = _exprs(c)
        return ast.Transition(sources.items, str(target), condition, _pick(c, "block").items,
                              has_body=_has(c, "block"), span=_span(c),
                              parts={"sources": sources.spans, "target": _tok_span(target)})

    def setting(self, c: list[Any]) -> ast.Setting:
        name = _name(c)
        (value,) = _exprs(c)
        return ast.Setting(str(name), value, span=_span(c), parts={"name": _tok_span(name)})

    def sources(self, c: list[Any]) -> _Seq:
        names = _meaning(c)
        return _seq("sources", [str(n) for n in names], [_tok_span(n) for n in names], c)

    def target(self, c: list[Token]) -> Token:
        (name,) = c
        return name

    def exception(self, c: list[Any]) -> ast.ExceptionDecl:
        name = _name(c)
        (condition,) = _exprs(c)
        during = _pick(c, "during")
        strategies = _pick(c, "strategies")
        parts: dict[str, Any] = {"name": _tok_span(name), "during": during.spans, "strategies": strategies.spans}
        return ast.ExceptionDecl(str(name), condition, during.items, strategies.items, span=_span(c), parts=parts)

    def strategies(self, c: list[Any]) -> _Seq:
        chain = [x for x in c if isinstance(x, ast.Strategy)]
        return _seq("strategies", chain, [x.span for x in chain], c)

    def strategy(self, c: list[Any]) -> ast.Strategy:
        """A state, ``recover localize`` or ``replan``."""
        if c[0].type == "REPLAN":
            return ast.Strategy("replan", span=_span(c))
        if c[0].type == "RECOVER":
            if c[1] != "localize":
                hint = did_you_mean(str(c[1]), ["localize"])
                raise BadInput.at(f"expected 'localize' after 'recover', found '{c[1]}'", _tok_span(c[1]),
                                  hint=hint)
            return ast.Strategy("localize", span=_span(c))
        return ast.Strategy("state", str(c[0]), span=_span(c))

    def block(self, c: list[Any]) -> _Seq:
        actions = _exprs(c)
        return _seq("block", actions, [a.span for a in actions], c)

    add_assign = _assign("+=")
    sub_assign = _assign("-=")
    set_assign = _assign("=")

    def say(self, c: list[Any]) -> ast.Say:
        (text,) = _meaning(c)
        return ast.Say(text, span=_span(c))

    def outcome(self, c: list[Any]) -> ast.Outcome:
        (name,) = _meaning(c)
        return ast.Outcome(str(name), span=_span(c), parts={"name": _tok_span(name)})

    # ------------------------------------------------------------ expressions
    or_ = _binary("or")
    and_ = _binary("and")
    add = _binary("+")
    sub = _binary("-")
    mul = _binary("*")
    div = _binary("/")

    def compare(self, c: list[Any]) -> ast.Binary:
        left, op, right = _meaning(c)
        return ast.Binary(str(op), left, right, span=_span(c))

    def not_(self, c: list[Any]) -> ast.Unary:
        (operand,) = _meaning(c)
        return ast.Unary("not", operand, span=_span(c))

    def neg(self, c: list[Any]) -> ast.Expr:
        """``-3`` is the number -3 (so literals stay literals); ``-x`` is a negation."""
        (operand,) = _meaning(c)
        if isinstance(operand, ast.Number):
            return ast.Number(-operand.value, operand.unit, span=_span(c))
        return ast.Unary("-", operand, span=_span(c))

    def number(self, c: list[Any]) -> ast.Number:
        (tok,) = c
        m = _NUMBER.fullmatch(tok.value)
        assert m is not None  # the NUMBER terminal guarantees the shape
        number = ast.Number(float(m.group(1)), m.group(2) or None, span=_span(c))
        if number.value > 1e300 and not math.isfinite(number.si):  # units scale by 3,600 at most
            shown = tok.value if len(tok.value) <= 24 else f"{tok.value[:12]}...{tok.value[-8:]}"
            raise BadInput.at(f"number too large: {shown} is beyond the range of numbers (about 1.8e308 in "
                              "SI units)", _tok_span(tok), hint=LIMITS_HINT)
        return number

    def string(self, c: list[Any]) -> ast.String:
        (tok,) = c
        return ast.String(_unescape(tok), span=_span(c))

    def true(self, c: list[Any]) -> ast.Bool:
        return ast.Bool(True, span=_span(c))

    def false(self, c: list[Any]) -> ast.Bool:
        return ast.Bool(False, span=_span(c))

    def name(self, c: list[Any]) -> ast.Name:
        (tok,) = c
        return ast.Name(str(tok), span=_span(c))

    def atom(self, c: list[Any]) -> ast.Expr:
        """``( expr )``: the parentheses only group."""
        inner: ast.Expr
        (inner,) = _meaning(c)
        return inner

    def point(self, c: list[Any]) -> ast.PointLit:
        x, y = _meaning(c)
        return ast.PointLit(x, y, span=_span(c))

    def call(self, c: list[Any]) -> ast.Call:
        name, *args = _meaning(c)
        positional = tuple(a for a in args if isinstance(a, ast.Expr))
        keywords = tuple(a for a in args if isinstance(a, tuple))
        return ast.Call(str(name), positional, tuple((k, v) for k, v, _ in keywords), span=_span(c),
                        parts={"kwargs": tuple(s for _, _, s in keywords)})

    def arg(self, c: list[ast.Expr]) -> ast.Expr:
        (value,) = c
        return value

    def kwarg(self, c: list[Any]) -> tuple[str, ast.Expr, Span]:
        name, value = _meaning(c)
        return (str(name), value, _tok_span(name))


# ------------------------------------------------------------------ syntax errors
# Lark's terminal names in words.
_WORDS = {
    "NAME": "a name", "NUMBER": "a number", "STRING": "a string", "SEMICOLON": "';'", "LBRACE": "'{'",
    "RBRACE": "'}'", "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "COLON": "':'", "EQUAL": "'='",
    "COMPARE_OP": "a comparison", "$END": "the end of the file",
}
# Whole groups of alternatives, said in one phrase.
_GROUPS = (
    ({"import", "motivation", "process", "on", "trigger", "assemblage", "mission"},
     "a declaration (import, motivation, process, on, trigger, assemblage or mission)"),
    ({"start", "terminal", "state", "exception", "on", "any"},
     "a state, transition, exception or reaction"),
    ({"on", "every"}, "a state item (on enter, on exit, on CONDITION, every)"),
)
_OPERATORS = {"PLUS", "MINUS", "STAR", "SLASH", "COMPARE_OP", "AND", "OR"}
_EXPRESSION_START = {"NUMBER", "STRING", "NAME", "LPAR", "MINUS", "NOT", "TRUE", "FALSE"}
# What a name is after these tokens.
_NAME_AFTER = {
    "STATE": "a state name", "MOTIVATION": "a motivation name", "PROCESS": "a process name",
    "TRIGGER": "a trigger name", "ASSEMBLAGE": "an assemblage name", "MISSION": "a mission name",
    "EXCEPTION": "an exception name", "DURING": "a state name", "__ARROW": "a state name",
    "OUTCOME": "an outcome name", "PLANNED": "a parameter name", "COLON": "an assemblage or motor schema",
}


def _syntax_diagnostic(e: UnexpectedInput, text: str, path: str) -> Diagnostic:
    """The first syntax error in words, at its line and column."""
    unterminated = _unterminated(text)
    offset = _offset(text, e.line, e.column) if e.line > 0 else len(text)
    if unterminated is not None and unterminated[1] <= offset:
        kind, at = unterminated
        line, col = _line_col(text, at)
        end = col + 2 if kind == "comment" else col + 1
        return Diagnostic(f"unterminated {kind}", Span(path, line, col, line, end),
                          hint="a string ends with '\"' on the same line" if kind == "string" else
                          "a comment that starts with '/*' ends with '*/'")
    if isinstance(e, UnexpectedCharacters):
        name = _NAME.match(text, offset)
        if name is not None and len(name.group()) > MAX_NAME:  # the NAME terminal matches MAX_NAME at most
            return Diagnostic(f"name too long: {len(name.group()):,} characters, at most {MAX_NAME}",
                              Span(path, e.line, e.column, e.line, e.column + len(name.group())), hint=LIMITS_HINT)
        char = text[offset] if offset < len(text) else ""
        return Diagnostic(f"unexpected character {char!r}", Span(path, e.line, e.column, e.line, e.column + 1))
    assert isinstance(e, UnexpectedToken)
    return _token_diagnostic(e, text, path)


def _token_diagnostic(e: UnexpectedToken, text: str, path: str) -> Diagnostic:
    tok = e.token
    accepts = set(e.accepts or e.expected)
    previous = _previous_token(text, tok)
    if tok.type == "$END":
        line, col = (previous.end_line or 1, previous.end_column or 1) if previous else (1, 1)
        span = Span(path, line, col, line, col + 1)
        found = "the end of the file"
    else:
        span = Span(path, tok.line, tok.column, tok.end_line, tok.end_column)
        found = _describe(tok)
    expected = _expected(accepts, previous)
    hint = None
    other_keywords = [k for k in _keywords_in(accepts) if k not in ("previous", "any")]
    if tok.type not in ("NAME", "$END") and tok.value in KEYWORDS and "NAME" in accepts and not other_keywords:
        what = _NAME_AFTER.get(previous.type if previous else "", "a name")
        return Diagnostic(f"expected {what}, found the reserved keyword '{tok.value}'", span,
                          hint="keywords cannot be used as names; choose another name")
    if tok.type == "COMPARE_OP" and previous is not None and _is_comparison_context(e):
        return Diagnostic("comparisons cannot be chained", span, hint="join two comparisons with 'and'")
    if tok.type == "EQUAL" and "COMPARE_OP" in accepts:
        hint = "use '==' to compare"
    elif tok.type in _OPERATORS and "STAR" in accepts and "PLUS" not in accepts:
        hint = "a weight is a product: put a sum in parentheses, as in '* (a + b)'"
    elif tok.type == "NAME" and accepts == {"STRING"}:
        hint = f'write the path in quotes: "{tok.value}.cdl"'
    elif tok.value in ("state", "start", "terminal", "exception") and "MISSION" in accepts:
        hint = "states, transitions and exceptions go inside 'mission NAME { ... }'"
    elif tok.value in ("import", "motivation", "process", "trigger", "assemblage", "mission") and "STATE" in accepts:
        hint = f"'{tok.value}' declarations go outside the mission"
    if (tok.type == "NAME" and previous is not None and previous.type == "NUMBER" and "NAME" not in accepts
            and previous.end_line == tok.line):  # a unit follows its number on the same line
        near_unit = did_you_mean(tok.value, UNITS)
        near_keyword = did_you_mean(tok.value, _keywords_in(accepts))
        if near_unit or (len(tok.value) <= 3 and not near_keyword):
            return Diagnostic(f"unknown unit '{tok.value}'", span,
                              hint=near_unit or f"units: {' '.join(UNITS)}")
        hint = near_keyword
    elif tok.type == "NAME" and hint is None:
        hint = did_you_mean(tok.value, _keywords_in(accepts))
    return Diagnostic(f"expected {expected}, found {found}", span, hint=hint)


def _is_comparison_context(e: UnexpectedToken) -> bool:
    return "COMPARE_OP" not in set(e.accepts or e.expected) and bool({"AND", "OR"} & set(e.accepts or e.expected))


def _expected(accepts: set[str], previous: Token | None) -> str:
    """``';' or '{'``, ``a state name``, ``an expression``..."""
    words: list[str] = []
    rest = set(accepts)
    keywords = {t: _terminal_text(t) for t in rest}
    for group, word in _GROUPS:
        found = ({t for t, text in keywords.items() if text in group}
                 | ({"NAME", "ANY"} & rest if "any" in group else set()))
        if len(found) == len(group) + ("any" in group):
            rest -= found
            words.append(word)
    if _EXPRESSION_START <= rest:
        rest -= _EXPRESSION_START
        words.append("an expression")
    if "NAME" in rest:
        rest.discard("NAME")
        name = _NAME_AFTER.get(previous.type if previous else "", "a name")
        words.append(name)
    operators = bool(rest & _OPERATORS)
    rest -= _OPERATORS
    for term in sorted(rest, key=_order):
        words.append(_word(term))
    if operators:
        words.append("an operator")
    if not words:
        return "something else"
    return ", ".join(words[:-1]) + " or " + words[-1] if len(words) > 1 else words[0]


def _order(term: str) -> tuple[int, str]:
    first = ("SEMICOLON", "LBRACE", "COLON", "COMMA", "LPAR", "RPAR", "RBRACE")
    return (first.index(term) if term in first else len(first), term)


def _word(term: str) -> str:
    if term in _WORDS:
        return _WORDS[term]
    pattern = _terminal_text(term)
    return f"'{pattern}'" if pattern else term.lower()


@cache
def _terminal_text(term: str) -> str | None:
    """The literal text of a terminal (``'->'`` for ``__ANON_1``), if it is a plain string."""
    for t in _parser().terminals:
        if t.name == term and t.pattern.type == "str":
            return str(t.pattern.value)
    return None


def _keywords_in(accepts: set[str]) -> list[str]:
    return [w for w in (_terminal_text(t) for t in accepts) if w in KEYWORDS]


def _describe(tok: Token) -> str:
    if tok.type == "NAME":
        return f"'{tok.value}'"
    if tok.type == "NUMBER":
        return f"the number {tok.value}"
    if tok.type == "STRING":
        return f"the string {tok.value}"
    if tok.value in KEYWORDS:
        return f"the keyword '{tok.value}'"
    return f"'{tok.value}'"


def _previous_token(text: str, tok: Token) -> Token | None:
    """The token before ``tok`` (Lark's LALR errors do not say)."""
    end = len(text) if tok.type == "$END" or tok.start_pos is None else tok.start_pos
    starts, tokens = _lexed(text)
    before = bisect_left(starts, end)
    previous = tokens[before - 1] if before else None
    if previous is not None and previous.type.startswith("__ANON") and _terminal_text(previous.type) == "->":
        return Token.new_borrow_pos("__ARROW", "->", previous)
    return previous


@lru_cache(maxsize=1)
def _lexed(text: str) -> tuple[list[int], list[Token]]:
    """A file's tokens, up to any the lexer cannot read, and their offsets: lexed again only on the error path,
    once for all of a file's syntax errors (once per error, a broken file took 8 ms an error to report)."""
    tokens: list[Token] = []
    try:
        for t in _parser().lex(text):
            if t.start_pos is None:
                break
            tokens.append(t)
    except UnexpectedInput:
        pass
    return [t.start_pos or 0 for t in tokens], tokens


def _unterminated(text: str) -> tuple[str, int] | None:
    """The first unterminated string or ``/*`` comment: (kind, offset of its start)."""
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"':
            j = i + 1
            while j < n and text[j] not in '"\n':
                j += 2 if text[j] == "\\" else 1
            if j >= n or text[j] == "\n":
                return ("string", i)
            i = j + 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                return ("comment", i)
            i = j + 2
        else:  # not a string or a comment: on to the next '"' or '/' (one regex step, not a loop per character)
            m = _STRING_OR_COMMENT.search(text, i + 1)
            i = n if m is None else m.start()
    return None


def _offset(text: str, line: int, col: int) -> int:
    starts = [0] + [m.end() for m in re.finditer("\n", text)]
    return starts[min(line, len(starts)) - 1] + col - 1


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1
