"""The MissionLab formats' grammars and their one error path (overlays, command files, cfgedit CDL).

Each format (overlay, command file, and later cfgedit's CDL) is a Lark
grammar under ``grammar/``, loaded as data and parsed LALR with the
contextual lexer (a file name is only a token where MissionLab expects one).
A syntax error becomes one ``Diagnostic`` at ``file:line:col`` saying, in
words, what was expected; the CLI shows the line and a caret. The words come
from a per-format table: a terminal's own text for keywords, a phrase for the
rest, and a phrase for a whole group of keywords (every control measure).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cache

from lark import Lark, ParseTree, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean
from missionctl.resources import data_dir


@dataclass(frozen=True)
class Format:
    """A MissionLab file format: its grammar's file and how to say its terminals in an error."""

    grammar: str  # the file under grammar/, without .lark
    title: str  # "overlay", "command file": for messages
    words: dict[str, str] = field(default_factory=dict)  # terminal -> "a number", "a name"
    groups: tuple[tuple[str, frozenset[str]], ...] = ()  # a phrase for a set of keyword terminals


@cache
def _parser(grammar: str) -> Lark:
    text = (data_dir("grammar") / f"{grammar}.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", keep_all_tokens=True, cache=True)


def parse(fmt: Format, text: str, path: str) -> ParseTree:
    """The parse tree of ``text``; BadInput at the first syntax error, in words."""
    try:
        return _parser(fmt.grammar).parse(text)
    except UnexpectedInput as e:
        raise BadInput(_diagnostic(fmt, e, text, path)) from None


def tokens(tree: ParseTree) -> list[Token]:
    """The tokens directly under ``tree``."""
    return [c for c in tree.children if isinstance(c, Token)]


def subtrees(tree: ParseTree, rule: str | None = None) -> list[ParseTree]:
    """The subtrees directly under ``tree`` (of one rule, if given)."""
    return [c for c in tree.children if isinstance(c, Tree) and (rule is None or c.data == rule)]


def span(tok: Token, path: str) -> Span:
    return Span(path, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def unquote(tok: Token) -> str:
    """A name as MissionLab keeps it: quotes removed."""
    v = str(tok)
    return v[1:-1] if v.startswith('"') else v


def _diagnostic(fmt: Format, e: UnexpectedInput, text: str, path: str) -> Diagnostic:
    if isinstance(e, UnexpectedCharacters):
        pos: int = e.pos_in_stream  # type: ignore[assignment]  # lark types it None; this error sets the offset
        char = text[pos] if pos < len(text) else ""
        at = Span(path, e.line, e.column, e.line, e.column + 1)
        if char == '"':
            return Diagnostic("unterminated name in quotes", at, hint='a quoted name ends with \'"\' on its line')
        if text.startswith("/*", pos):
            return Diagnostic("unterminated comment: this /* has no */", Span(path, e.line, e.column, e.line,
                                                                               e.column + 2))
        accepts = _accepts(fmt, text, pos) or set(e.allowed or ())
        expected = _expected(fmt, accepts)
        word = _word_at(text, pos)
        hint = did_you_mean(word.upper(), _keywords(fmt, accepts)) if word else None
        found = f"'{word}'" if word else f"the character {char!r}"
        return Diagnostic(f"expected {expected}, found {found}", at, hint=hint)
    if isinstance(e, UnexpectedEOF) or (isinstance(e, UnexpectedToken) and e.token.type == "$END"):
        expected = _expected(fmt, set(getattr(e, "expected", None) or getattr(e, "accepts", None) or ()))
        lines = text.rstrip().splitlines() or [""]
        line = len(lines)
        return Diagnostic(f"the {fmt.title} ends too early: expected {expected}",
                          Span(path, line, len(lines[-1]) + 1))
    assert isinstance(e, UnexpectedToken)
    tok = e.token
    accepts = set(e.accepts or e.expected)
    found = _describe(fmt, tok)
    hint = None
    if tok.type == "ID":
        hint = did_you_mean(str(tok).upper(), _keywords(fmt, accepts))
    return Diagnostic(f"expected {_expected(fmt, accepts)}, found {found}", span(tok, path), hint=hint)


def _accepts(fmt: Format, text: str, pos: int) -> set[str] | None:
    """The terminals the parser takes after ``text[:pos]``: exactly, not the lexer state's (LALR) superset."""
    try:
        parser = _parser(fmt.grammar).parse_interactive(text[:pos])
        parser.exhaust_lexer()
        return set(parser.accepts())
    except UnexpectedInput:
        return None


def _word_at(text: str, pos: int) -> str:
    end = pos
    while end < len(text) and not text[end].isspace():
        end += 1
    return text[pos:end]


def _keywords(fmt: Format, terminals: set[str]) -> list[str]:
    """The keywords among ``terminals``, as written."""
    table = _keyword_table(fmt.grammar)
    return [table[t] for t in terminals if t in table]


@cache
def _keyword_table(grammar: str) -> dict[str, str]:
    """Keyword terminals of a grammar -> their text (``WALL``): a case-insensitive word, as Lark wrote it."""
    table = {}
    for t in _parser(grammar).terminals:
        words = re.findall(r"\(\?i:((?:[A-Za-z0-9_/]|\\.)+)\)", t.pattern.value)
        if words:
            table[t.name] = words[0].replace("\\", "").upper()
    return table


def _describe(fmt: Format, tok: Token) -> str:
    text = str(tok)
    if tok.type in fmt.words and tok.type not in ("ID", "QSTRING"):
        return f"{fmt.words[tok.type]} '{text}'"
    if tok.type == "ID":
        return f"the name '{text}'"
    if tok.type == "QSTRING":
        return f"the name {text}"
    return f"'{text}'"


def _expected(fmt: Format, accepts: set[str]) -> str:
    rest = set(accepts)
    words: list[str] = []
    for phrase, group in fmt.groups:
        if group <= rest:
            rest -= group
            words.append(phrase)
    for t in sorted(rest):
        if t in fmt.words:
            word = fmt.words[t]
        else:
            word = f"'{_keyword_table(fmt.grammar).get(t, t)}'"
        if word not in words:
            words.append(word)
    if not words:
        return "nothing more"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]
