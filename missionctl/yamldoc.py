"""YAML documents with where every value was written: the one reader of map and scenario files.

A user's file becomes a ``Document``: plain data (dicts, lists, strings,
numbers, booleans, None) and the span of every key and value, by path. The
reader is YAML's safe subset made smaller, so that no file can make it hang,
grow or surprise: no anchors, aliases or merge keys (an alias bomb is refused
at its first ``&``), no tags beyond YAML's own, no duplicate keys, no
``nan``/``inf`` or numbers beyond float range, and limits on size, nesting and
the length of a value (docs/formats.md, "Limits"). A document is then checked
against a typed model (``validate``): each error of the model becomes a
``Diagnostic`` at the key or value it is about, with the source line and a
caret, and "did you mean" for an unknown key.

Overrides (``duration=10 min,robot.start=home``) are set into the document
before it is validated (``Document.override``), so they obey the file's rules.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, TypeVar, Union, get_args, get_origin

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean, utf8_text

if TYPE_CHECKING:
    from pydantic import BaseModel, ValidationError

    M = TypeVar("M", bound=BaseModel)

#: the largest file read (bytes): fifty times the biggest map made here (a 160-room office with pillars, 77 kB)
MAX_BYTES = 4 * 1024 * 1024
#: the longest value (characters): names, paths and quantities are short; a longer one is a mistake
MAX_TEXT = 4096
#: the deepest nesting: a map's deepest value (a coordinate of a point of a wall) is 5 levels down
MAX_DEPTH = 32
#: a number with more digits than this (about a double's 17, and room for zeros) is no measurement
MAX_DIGITS = 40
#: whole numbers beyond this are refused by the reader (seeds are the only large ones)
MAX_INT = 2**63 - 1

Loc = tuple[str | int, ...]
_STANDARD_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map")}
#: the path of the spans of an override's text
OVERRIDE = "override"


class Spanned(NamedTuple):
    """A value of a document built in code, with where its source wrote it (an overlay's line)."""

    value: Any
    span: Span | None


@dataclass
class Document:
    """A document's plain data and where each part was written.

    ``spans[loc]`` is where the value at ``loc`` (keys and list indices from
    the top) was written, ``key_spans[loc]`` where its key was; ``sources`` the
    lines of each source by its path (the file, an override's text).
    """

    path: str
    data: Any
    spans: dict[Loc, Span] = field(default_factory=dict)
    key_spans: dict[Loc, Span] = field(default_factory=dict)
    sources: dict[str, list[str]] = field(default_factory=dict)

    def span(self, loc: Loc, key: bool = False) -> Span | None:
        """Where ``loc`` (its key, with ``key``) was written: that of the nearest written part above it else."""
        if key and loc in self.key_spans:
            return self.key_spans[loc]
        for n in range(len(loc), -1, -1):
            if loc[:n] in self.spans:
                return self.spans[loc[:n]]
        return None

    def diagnostic(self, message: str, loc: Loc, key: bool = False, hint: str | None = None,
                   severity: Literal["error", "warning"] = "error") -> Diagnostic:
        span = self.span(loc, key)
        line = None
        if span is not None and span.path in self.sources:
            lines = self.sources[span.path]
            line = lines[span.line - 1] if 0 < span.line <= len(lines) else ""
        return Diagnostic(message, span, severity=severity, hint=hint, source_line=line)

    def get(self, loc: Loc) -> Any:
        """The value at ``loc``, or None where there is none."""
        value = self.data
        for part in loc:
            if isinstance(value, dict) and part in value:
                value = value[part]
            elif isinstance(value, list) and isinstance(part, int) and 0 <= part < len(value):
                value = value[part]
            else:
                return None
        return value

    @classmethod
    def of_data(cls, data: Any, path: str | None = None) -> Document:
        """A document built in code (a generated map, a converted overlay); ``Spanned`` parts give their spans."""
        doc = cls(path or "<generated>", None)

        def plain(value: Any, loc: Loc) -> Any:
            if isinstance(value, Spanned):
                if value.span is not None:
                    doc.spans[loc] = value.span
                value = value.value
            if isinstance(value, Mapping):
                out = {}
                for k, v in value.items():
                    if isinstance(k, Spanned):
                        if k.span is not None:
                            doc.key_spans[(*loc, str(k.value))] = k.span
                        k = k.value
                    out[str(k)] = plain(v, (*loc, str(k)))
                return out
            if isinstance(value, (list, tuple)):
                return [plain(v, (*loc, i)) for i, v in enumerate(value)]
            return value

        doc.data = plain(data, ())
        return doc

    def override(self, overrides: str) -> None:
        """Set ``KEY=VALUE[,KEY=VALUE...]`` into the document (KEY a dotted path: ``robot.start``, ``people.2.at``).

        VALUE is read as a value of the file (``10 min``, ``[1, 2, 90]``); its
        errors, and those of validation, point into the override's text.
        """
        self.sources[OVERRIDE] = [overrides]
        given: set[str] = set()
        for col, key, value_col, value in _split_overrides(overrides):
            def refuse(message: str, col: int = col, item: str = key) -> BadInput:
                return BadInput(Diagnostic(f"cannot override '{item}': {message}", Span(OVERRIDE, 1, col + 1),
                                           source_line=overrides))

            if not key:
                raise refuse("expected KEY=VALUE, KEY a dotted name such as robot.start or people.1.at",
                             item=overrides[col:].split(",")[0].strip())
            if not value.strip():
                raise refuse("expected a value after the '='", col=value_col)
            if key in given:
                raise refuse("it is given twice", item=key)
            given.add(key)
            try:
                parsed = read(value, OVERRIDE, what="override", column=value_col)
            except BadInput as e:  # the whole override as the source line, not the value alone
                raise BadInput([dataclasses.replace(d, source_line=overrides) for d in e.diagnostics]) from None
            loc: Loc = tuple(int(p) - 1 if p.isdigit() else p for p in key.split("."))  # items count from 1
            key_span = Span(OVERRIDE, 1, col + 1, 1, col + 1 + len(key))
            if not isinstance(self.data, dict):
                self.data = {}
            parent = self.data
            for n, part in enumerate(loc[:-1], start=1):  # down to the parent, making the mappings missing
                if isinstance(parent, list) and isinstance(part, int) and 0 <= part < len(parent):
                    child = parent[part]
                elif isinstance(parent, dict) and isinstance(part, str):
                    child = parent.setdefault(part, {})
                    if loc[:n] not in self.spans:
                        self.spans[loc[:n]] = self.key_spans[loc[:n]] = key_span
                else:
                    raise refuse(f"{'.'.join(key.split('.')[:n])} is not in the scenario"
                                 + (" (items count from 1)" if part == -1 else ""))
                if child is None:
                    child = parent[part] = {}  # type: ignore[index]
                elif not isinstance(child, (dict, list)):
                    path = ".".join(key.split(".")[:n])
                    raise refuse(f"{path} is {describe(child)}, not a mapping: set it whole, as {path}=VALUE")
                parent = child
            last = loc[-1]
            if isinstance(parent, dict) and isinstance(last, str):
                parent[last] = parsed.data
            elif isinstance(parent, list) and isinstance(last, int) and 0 <= last < len(parent):
                parent[last] = parsed.data
            else:
                raise refuse(f"there is no item {key.split('.')[-1]}")
            for old in [k for k in (*self.spans, *self.key_spans) if k[:len(loc)] == loc]:
                self.spans.pop(old, None)
                self.key_spans.pop(old, None)
            self.key_spans[loc] = key_span
            self.spans.update({loc + sub: span for sub, span in parsed.spans.items()})
            self.key_spans.update({loc + sub: span for sub, span in parsed.key_spans.items()})


_ITEM = re.compile(r"\s*([A-Za-z_][\w.]*)?\s*=")


def _split_overrides(text: str) -> Iterator[tuple[int, str, int, str]]:
    """(column of the item, key, column of the value, value) of each comma-separated ``KEY=VALUE``.

    A comma starts a new item only outside brackets and quotes, and before ``NAME=``.
    """
    starts = [0]
    depth, quote = 0, ""
    for i, ch in enumerate(text):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth <= 0 and _ITEM.match(text, i + 1):
            starts.append(i + 1)
    for a, b in zip(starts, starts[1:] + [len(text) + 1]):
        item = text[a:b - 1] if b <= len(text) else text[a:]
        if not item.strip():
            continue
        m = _ITEM.match(item)
        if m is None:
            yield (a + len(item) - len(item.lstrip()), "", a + len(item), "")
            continue
        col = a + m.start(1) if m.group(1) else a
        yield (col, m.group(1) or "", a + m.end(), item[m.end():])


def read_file(path: Path, what: str) -> Document:
    """The document in the file at ``path`` (``what``: "map", "scenario", for messages); BadInput if unusable."""
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise BadInput.at(f"the {what} file {path} is {size / 2**20:.1f} MB: more than any {what} needs "
                              f"(the limit is {MAX_BYTES // 2**20} MB)")
        data = path.read_bytes()
    except OSError as e:
        raise BadInput.at(f"cannot read {what} file {path}: {e.strerror or e}") from None
    return read(utf8_text(data, str(path), f"the {what} file"), str(path), what)


def read(text: str, path: str, what: str = "document", column: int = 0) -> Document:
    """The document in ``text`` (from ``path``); ``column`` offsets the spans of a one-line text (an override)."""
    import yaml

    text = text.replace("\r\n", "\n").replace("\r", "\n")  # CR-only files: lines as YAML and the caret count them
    lines = text.split("\n")
    doc = Document(path, None, sources={path: lines})
    if len(text) > MAX_BYTES:
        raise BadInput.at(f"the {what} is {len(text) / 2**20:.1f} MB: more than any {what} needs", Span(path, 1, 1))

    def span(ev: Any) -> Span:
        s, e = ev.start_mark, ev.end_mark
        return Span(path, s.line + 1, s.column + 1 + column, e.line + 1, e.column + 1 + column)

    def refuse(message: str, at: Span, hint: str | None = None) -> BadInput:
        return BadInput(Diagnostic(message, at, hint=hint,
                                   source_line=lines[at.line - 1] if at.line <= len(lines) else ""))

    # frames of the containers being read: [container, loc, key waiting for its value (name, span) or None]
    stack: list[list[Any]] = []
    documents = 0
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    ends = (yaml.MappingEndEvent, yaml.SequenceEndEvent)
    nodes = (yaml.ScalarEvent, yaml.MappingStartEvent, yaml.SequenceStartEvent, yaml.AliasEvent)
    ev: Any  # an event of the kind ``kind`` says (identity, not isinstance, so the checker is told here)
    try:
        for ev in yaml.parse(text, Loader=loader):
            kind = type(ev)  # the parser's own event classes: compared by identity, the reader's inner loop
            if kind is yaml.DocumentStartEvent:
                documents += 1
                if documents > 1:
                    raise refuse(f"a {what} holds one YAML document, this is a second", span(ev))
                continue
            if kind not in nodes and kind not in ends:
                continue
            if kind is yaml.AliasEvent:
                raise refuse(f"aliases (*{ev.anchor}) are not read here: write the value out", span(ev))
            if kind in nodes and ev.anchor is not None:
                raise refuse(f"anchors (&{ev.anchor}) are not read here: write each value out", span(ev),
                             hint="aliases can make a small file expand without end (a 'billion laughs')")
            tag = getattr(ev, "tag", None)
            if tag is not None and tag not in _STANDARD_TAGS and tag != "!":
                shown = tag.replace("tag:yaml.org,2002:", "!!")
                raise refuse(f"the tag {shown} is not read here: write a plain value", span(ev))
            if kind in ends:
                _, ended, _ = stack.pop()
                start, end = doc.spans[ended], span(ev)
                doc.spans[ended] = Span(path, start.line, start.col, end.end_line, end.end_col)
                continue
            # a key, or a value (scalar or a new container)
            parent = stack[-1] if stack else None
            if parent is not None and isinstance(parent[0], dict) and parent[2] is None:
                if kind is not yaml.ScalarEvent:
                    raise refuse("a key must be a name, not a list or a mapping", span(ev))
                key = ev.value
                if key == "<<" and ev.implicit[0]:
                    raise refuse("merge keys (<<) are not read here: write the keys out", span(ev))
                if len(key) > MAX_TEXT:
                    raise refuse(f"a key of {len(key)} characters: the limit is {MAX_TEXT}", span(ev))
                if key in parent[0]:
                    first = doc.key_spans[(*parent[1], key)]
                    raise refuse(f"the key '{key}' is given twice (first at line {first.line})", span(ev))
                parent[2] = (key, span(ev))
                continue
            if parent is None:
                loc: Loc = ()
            elif isinstance(parent[0], dict):
                key, kspan = parent[2]
                loc = (*parent[1], key)
                doc.key_spans[loc] = kspan
            else:
                loc = (*parent[1], len(parent[0]))
            if len(loc) > MAX_DEPTH:
                raise refuse(f"nested more than {MAX_DEPTH} levels deep", span(ev))
            doc.spans[loc] = at = span(ev)
            if kind is yaml.ScalarEvent:
                value = _scalar(ev, tag, refuse, at)
            else:
                value = {} if kind is yaml.MappingStartEvent else []
            if parent is None:
                doc.data = value
            elif isinstance(parent[0], dict):
                parent[0][parent[2][0]] = value
                parent[2] = None
            else:
                parent[0].append(value)
            if kind is not yaml.ScalarEvent:
                stack.append([value, loc, None])
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        written = len(text.rstrip().split("\n"))
        if line > written:  # at the end of the text: point after its last character
            line, col = written, len(lines[written - 1]) + 1
        at = Span(path, line, col + column)
        problem = getattr(e, "problem", None) or str(e).split("\n")[0]  # not the reader's 'in "<unicode string>"'
        raise refuse(f"not valid YAML: {problem}", at) from None
    return doc


_RESOLVER: Any = None
_CONSTRUCTOR: Any = None
_FLOAT_12 = re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$")


def _scalar(ev: Any, tag: str | None, refuse: Callable[..., BadInput], at: Span) -> Any:
    """A scalar's value: None, a bool, an int or a float as YAML 1.1 reads it; any other is its text."""
    import yaml

    global _RESOLVER, _CONSTRUCTOR
    value: str = ev.value
    if len(value) > MAX_TEXT:
        raise refuse(f"a value of {len(value)} characters: the limit is {MAX_TEXT}", at)
    if tag is None or tag == "!":
        if _RESOLVER is None:
            _RESOLVER = yaml.resolver.Resolver()
        tag = _RESOLVER.resolve(yaml.ScalarNode, value, ev.implicit) if tag is None else "tag:yaml.org,2002:str"
    kind = tag.rsplit(":", 1)[-1]
    if kind == "str" and ev.implicit[0] and _FLOAT_12.match(value):
        kind, tag = "float", "tag:yaml.org,2002:float"  # YAML 1.2 reads 1e3 as a number, as people mean it
    if kind in ("int", "float") and ":" in value:
        return value  # YAML 1.1's base-60 numbers (9:00 is 540): a time of day is meant, keep the text
    if kind not in ("null", "bool", "int", "float"):
        return value
    if kind in ("int", "float") and len(value) > MAX_DIGITS and sum(c.isdigit() for c in value) > MAX_DIGITS:
        raise refuse(f"a number of {sum(c.isdigit() for c in value)} digits: no length, time or count needs more "
                     f"than {MAX_DIGITS}", at)
    try:
        node = yaml.ScalarNode(tag, value, ev.start_mark, ev.end_mark, ev.style)
        if _CONSTRUCTOR is None:
            _CONSTRUCTOR = yaml.constructor.SafeConstructor()
        result = _CONSTRUCTOR.yaml_constructors[tag](_CONSTRUCTOR, node)  # a scalar's: no state kept
    except (yaml.YAMLError, ValueError) as e:
        raise refuse(f"not a {kind}: {value!r} ({e})", at) from None
    if isinstance(result, float) and not math.isfinite(result):
        raise refuse(f"{value!r} is not a finite number", at)
    if isinstance(result, int) and not isinstance(result, bool) and abs(result) > MAX_INT:
        raise refuse(f"{value} is too large a whole number (the limit is 2^63 - 1)", at)
    return result


# -- checking a document against its model --------------------------------------------------------------------


class Invalid(ValueError):
    """What a validator found wrong: a message in which ``{what}`` is the value's name in the document.

    ``at`` is a path below the validated value to point at (a model's field),
    ``key`` points at its key rather than its value.
    """

    def __init__(self, message: str, hint: str | None = None, at: Loc = (), key: bool = False):
        super().__init__(message)
        self.message, self.hint, self.at, self.key = message, hint, at, key


Noun = str | tuple[str, ...]


class Nouns:
    """How a document names its parts in messages: ``("people", int)`` -> ``"person {n}"``.

    A pattern's ``int`` matches a list index (``{n}`` is it, from 1), ``str``
    any key (``{key}``); ``{name}`` is the part's own ``name`` when it has one
    (alternatives are tried in order). A path without a pattern of its own is
    named after its nearest named part and the keys below it.
    """

    def __init__(self, patterns: dict[tuple[Any, ...], Noun], shapes: dict[tuple[Any, ...], str] | None = None):
        self.patterns = patterns
        self.shapes = shapes or {}

    @staticmethod
    def _match(pattern: tuple[Any, ...], loc: Loc) -> bool:
        return len(pattern) == len(loc) and all(
            p == part if not isinstance(p, type) else isinstance(part, p) for p, part in zip(pattern, loc))

    def _lookup(self, table: dict[tuple[Any, ...], Any], loc: Loc) -> Any:
        for pattern, value in table.items():
            if self._match(pattern, loc):
                return value
        return None

    def name(self, loc: Loc, doc: Document) -> str:
        for n in range(len(loc), -1, -1):
            pattern = next((p for p in self.patterns if self._match(p, loc[:n])), None)
            if pattern is not None:
                base = self._fill(self.patterns[pattern], pattern, loc[:n], doc)
                rest = " ".join(str(p + 1 if isinstance(p, int) else p) for p in loc[n:])
                return base if not rest else (rest if n == 0 else f"{base} {rest}")
        return " ".join(map(str, loc))

    def shape(self, loc: Loc) -> str | None:
        shape = self._lookup(self.shapes, loc)
        return shape if isinstance(shape, str) else None

    @staticmethod
    def _fill(noun: Noun, pattern: tuple[Any, ...], loc: Loc, doc: Document) -> str:
        """The noun for ``loc``: ``{key}`` is the key its pattern's ``str`` matched (room 'r3' of its outline),
        never a fixed key after it (``polygon``)."""
        ints = [p for p in loc if isinstance(p, int)]
        keys = [p for p, kind in zip(loc, pattern) if kind is str]
        item = max((i + 1 for i, p in enumerate(loc) if isinstance(p, int)), default=len(loc))
        own = doc.get(loc[:item])  # the list item named (a person): its own name
        name = own.get("name") if isinstance(own, dict) else None
        values = {"n": ints[-1] + 1 if ints else "", "key": keys[-1] if keys else "",
                  "name": name if isinstance(name, str) and name.strip() and len(name) <= 80 else None}
        for option in (noun,) if isinstance(noun, str) else noun:
            needed = re.findall(r"{(\w+)}", option)
            if all(values.get(k) is not None for k in needed):
                return option.format(**values)
        return str(noun)


def describe(value: Any) -> str:
    """A value as a message shows it: its kind for containers, else its text (cut when long)."""
    if isinstance(value, dict):
        return "a mapping" if value else "an empty mapping"
    if isinstance(value, (list, tuple)):
        return "a list" if value else "an empty list"
    if isinstance(value, bool) or value is None:  # as the file writes them, not as Python does
        return {True: "true", False: "false", None: "null"}[value]
    text = repr(value)
    return text if len(text) <= 60 else text[:50] + "...'"


def validate(model: type[M], doc: Document, nouns: Nouns, context: dict[str, Any] | None = None) -> M:
    """``doc`` as an instance of ``model``; BadInput with every problem at its place in the document."""
    from pydantic import ValidationError

    try:
        return model.model_validate(doc.data, context=context)
    except ValidationError as e:
        raise BadInput(diagnostics(e, model, doc, nouns)) from None


def diagnostics(error: ValidationError, model: type, doc: Document, nouns: Nouns) -> list[Diagnostic]:
    """A model's errors as diagnostics, in the order of the document (then of the overrides)."""
    out: list[Diagnostic] = []
    for err in error.errors(include_url=False):
        loc: Loc = tuple(err["loc"])
        kind = err["type"]
        value = err.get("input")
        cause = (err.get("ctx") or {}).get("error")
        if isinstance(cause, Invalid):
            where = loc + cause.at
            message = cause.message.replace("{what}", nouns.name(loc, doc))  # no format(): user text has braces
            out.append(doc.diagnostic(message, where, key=cause.key, hint=cause.hint))
        elif kind == "extra_forbidden":
            fields = field_names(model, loc[:-1])
            key = str(loc[-1])
            hint = did_you_mean(key, fields)
            kspan = doc.span(loc, key=True)
            if hint is None and kspan is not None and kspan.path == OVERRIDE:  # a nested key given alone
                paths = dotted_fields(model)
                nested = [p for p in paths if p.endswith("." + key)]
                hint = f"did you mean '{nested[0]}'?" if nested else did_you_mean(key, paths)
            out.append(doc.diagnostic(f"unknown key '{key}' in {nouns.name(loc[:-1], doc)}", loc, key=True,
                                      hint=hint or f"expected one of: {', '.join(fields)}"))
        elif kind == "missing":
            out.append(doc.diagnostic(f"{nouns.name(loc[:-1], doc)} has no '{loc[-1]}'", loc[:-1]))
        elif kind in ("model_type", "dict_type", "model_attributes_type"):
            shape = nouns.shape(loc) or "a mapping"
            out.append(doc.diagnostic(f"{nouns.name(loc, doc)} must be {shape}, got {describe(value)}", loc))
        elif kind in ("list_type", "tuple_type"):
            shape = nouns.shape(loc) or "a list"
            out.append(doc.diagnostic(f"{nouns.name(loc, doc)} must be {shape}, got {describe(value)}", loc))
        else:  # a check of pydantic's own (a type we did not wrap): its words
            message = str(err["msg"]).removeprefix("Value error, ")
            out.append(doc.diagnostic(f"{nouns.name(loc, doc)}: {message}", loc))
    return sorted(out, key=lambda d: (d.span is not None and d.span.path != doc.path,
                                      (d.span.line, d.span.col) if d.span else (0, 0)))


def _strip(annotation: Any) -> Any:
    """``X`` of ``Annotated[X, ...]`` and ``X | None`` (the model, in a union with one)."""
    from typing import Annotated

    from pydantic import BaseModel

    while True:
        origin = get_origin(annotation)
        if origin is Annotated:
            annotation = get_args(annotation)[0]
        elif origin is Union or str(origin) == "<class 'types.UnionType'>":
            args = [a for a in get_args(annotation) if a is not type(None)]
            models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
            annotation = models[0] if models else args[0]
        else:
            return annotation


def _step(annotation: Any, part: str | int) -> Any:
    """The type of the part ``part`` of a value of type ``annotation`` (None when it has no such part)."""
    from pydantic import BaseModel

    annotation = _strip(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        info = next((f for n, f in annotation.model_fields.items() if (f.alias or n) == part), None)
        return None if info is None else info.annotation
    origin, args = get_origin(annotation), get_args(annotation)
    if origin in (list, tuple) and args:
        return args[0]
    if origin is dict and len(args) == 2:
        return args[1]
    return None


def _fields(annotation: Any) -> list[str]:
    from pydantic import BaseModel

    annotation = _strip(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [f.alias or n for n, f in annotation.model_fields.items()]
    return []


def field_names(model: Any, loc: Loc) -> list[str]:
    """The keys (aliases where given) of the model at ``loc`` of a document of ``model``."""
    current = model
    for part in loc:
        current = _step(current, part)
        if current is None:
            return []
    return _fields(current)


def dotted_fields(model: Any, prefix: str = "") -> list[str]:
    """Every key path of a model's documents through its sub-models (``robot.start``), for overrides' hints."""
    out = []
    for name in _fields(model):
        out.append(prefix + name)
        sub = _strip(_step(model, name))
        if _fields(sub):
            out += dotted_fields(sub, f"{prefix}{name}.")
    return out
