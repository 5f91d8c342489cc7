"""Token mutation for the "never a traceback" properties: delete, duplicate or swap tokens."""

from __future__ import annotations

import re

from hypothesis import strategies as st

#: tokens of the mission language, close enough for mutating: strings, comments, numbers with units, names, operators
TOKEN = re.compile(r'"(?:\\.|[^"\\\n])*"|/\*.*?\*/|//[^\n]*|\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?:[ \t]*(?:m/s|[a-z]+))?'
                   r"|[A-Za-z_]\w*|->|\+=|-=|<=|>=|==|!=|\.\.|\S", re.S)


def tokens(text: str) -> list[str]:
    return [m.group(0) for m in TOKEN.finditer(text)]


def mutate(draw: st.DrawFn, toks: list[str], most: int, repeat: int = 0) -> list[str]:
    """``toks`` with 1 to ``most`` tokens deleted, duplicated or swapped; with ``repeat``, also a token
    repeated up to that many times (``not not not ...``, ``- - -``, ``((((``: the language's limits)."""
    toks = list(toks)
    for _ in range(draw(st.integers(1, most))):
        i = draw(st.integers(0, len(toks) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", *(["repeat"] if repeat else [])]))
        if kind == "delete":
            del toks[i]
        elif kind == "duplicate":
            toks.insert(i, toks[i])
        elif kind == "repeat":
            toks[i:i] = [toks[i]] * draw(st.integers(2, repeat))
        else:
            j = draw(st.integers(0, len(toks) - 1))
            toks[i], toks[j] = toks[j], toks[i]
    return toks
