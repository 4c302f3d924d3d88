"""Parse a Parasolid XT text file (``.x_t``) into its node graph; pure Python, no kernel.

Layout (XT Format Reference, "Logical layout" and "Physical layout"): a text header ending in
``**END_OF_HEADER``, then the part data as 80-column lines that break tokens anywhere (so line
breaks are dropped before reading). The data opens with the banner
``T<n> : TRANSMIT FILE created by modeller version <v>`` and the schema key
``SCH_<version>_<schema>[_<base>]``, then the user-field size, then the nodes, then the
terminator (node type 1, index 0).

A node is its type, its length when its last field is of variable length, its index, then its
fields. Numbers are followed by a space; characters and logicals are single characters with no
separator; an unset real is ``?``. When the key names a base schema, the first node of each
type carries its layout: ``255`` for the base layout, or the field count and a list of edits
against the base layout: ``C`` copy the next base field, ``D`` drop it, ``I`` insert and ``A``
append a new field (name, pointer class, element count and, for non-pointers, a type string),
``Z`` the end.
"""

from __future__ import annotations

from typing import Any, NoReturn

import re
from dataclasses import dataclass, field

from brepmatch.loading.xt.schema import BASE, BASE_SCHEMA, CHARS, NUMBERS, Field, Layout

MAX_NODES = 5_000_000


class XtFormatError(ValueError):
    """The text is not a well-formed XT part; the message says where and why, in one line."""


@dataclass
class Node:
    """One node: its type number and name, its index in the file, its field values by name."""

    type: int
    name: str
    index: int
    fields: dict[str, object]

    def __getitem__(self, key: str) -> Any:
        return self.fields[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.fields.get(key, default)


@dataclass
class XtFile:
    """A parsed transmit file: the header's key=value pairs, the schema key and the nodes."""

    header: dict[str, str]
    modeller_version: str
    schema: str
    nodes: dict[int, Node]
    layouts: dict[int, Layout] = field(default_factory=dict)

    def of_type(self, name: str) -> list[Node]:
        return [n for n in self.nodes.values() if n.name == name]

    def node(self, index: int, *, expect: str | tuple[str, ...] | None = None) -> Node:
        """The node at ``index``; raises :class:`XtFormatError` for a dangling pointer."""
        n = self.nodes.get(index)
        if n is None:
            raise XtFormatError(f"dangling pointer to node {index}")
        if expect is not None:
            names = (expect,) if isinstance(expect, str) else expect
            if n.name not in names:
                raise XtFormatError(f"node {index} is a {n.name}, expected {' or '.join(names)}")
        return n


_BANNER = re.compile(r"T(\d+) : TRANSMIT FILE created by modeller version (\d+) (SCH_\d+_\d+)")


class _Cursor:
    def __init__(self, text: str, start: int) -> None:
        self.s = text
        self.i = start
        self.n = len(text)

    def where(self) -> str:
        return f"at character {self.i} of the part data"

    def fail(self, why: str) -> NoReturn:
        raise XtFormatError(f"{why} {self.where()}")

    def _skip(self) -> None:
        s, i, n = self.s, self.i, self.n
        while i < n and s[i] == " ":
            i += 1
        self.i = i

    def word(self) -> str:
        self._skip()
        s, i, n = self.s, self.i, self.n
        if i >= n:
            self.fail("unexpected end of data (the file is truncated)")
        j = s.find(" ", i)
        if j < 0:
            j = n
        self.i = j
        return s[i:j]

    def integer(self) -> int:
        w = self.word()
        try:
            return int(w)
        except ValueError:
            self.i -= len(w)
            self.fail(f"expected an integer, found {w[:20]!r}")

    def real(self) -> float | None:
        self._skip()
        if self.i < self.n and self.s[self.i] == "?":
            self.i += 1
            return None
        w = self.word()
        try:
            return float(w)
        except ValueError:
            self.i -= len(w)
            self.fail(f"expected a real number, found {w[:20]!r}")

    def char(self) -> str:
        self._skip()
        if self.i >= self.n:
            self.fail("unexpected end of data (the file is truncated)")
        c = self.s[self.i]
        self.i += 1
        return c

    def chars(self, k: int) -> str:
        if self.i < self.n and self.s[self.i] == " ":
            self.i += 1
        if self.i + k > self.n:
            self.fail("unexpected end of data (the file is truncated)")
        out = self.s[self.i : self.i + k]
        self.i += k
        return out

    def text(self) -> str:
        k = self.integer()
        return self.chars(k)


def _read_value(cur: _Cursor, code: str) -> Any:
    if code in CHARS:
        c = cur.char()
        if code == "l":
            if c not in "TF":
                cur.i -= 1
                cur.fail(f"expected a logical (T or F), found {c!r}")
            return c == "T"
        return c
    k = NUMBERS.get(code)
    if k is None:
        cur.fail(f"field of unknown type {code!r}")
    if code in "fvhib":
        vals = [cur.real() for _ in range(k)]
        return vals[0] if k == 1 else tuple(vals)
    return cur.integer()


def _read_field(cur: _Cursor, f: Field, length: int | None) -> Any:
    count = length if f.count == -1 else f.count
    if f.type == "c" and f.count == -1:
        return cur.chars(count or 0)
    if f.count == 1:
        return _read_value(cur, f.type)
    return [_read_value(cur, f.type) for _ in range(count or 0)]


def _read_field_spec(cur: _Cursor) -> tuple[str, str, int]:
    name = cur.text()
    ptr_class = cur.integer()
    n_elts = cur.integer()
    code = "p" if ptr_class else cur.text()
    if len(code) != 1 or (code not in NUMBERS and code not in CHARS):
        cur.fail(f"new field {name!r} of unknown type {code!r}")
    return name, code, n_elts


def _read_new_type(cur: _Cursor, ntype: int, n: int) -> Layout:
    """A node type the base schema lacks: its name, description, fields and variable flag."""
    name = cur.text()
    cur.text()  # description
    specs = [_read_field_spec(cur) for _ in range(n)]
    variable = _read_value(cur, "l")
    fields = [Field(nm, code, k if k > 1 else 1) for nm, code, k in specs]
    if variable and fields:
        last = fields[-1]
        fields[-1] = Field(last.name, last.type, -1)
    return Layout(ntype, name, tuple(fields))


def _read_layout(cur: _Cursor, ntype: int, embedded: bool) -> Layout:
    base = BASE.get(ntype)
    if not embedded:
        if base is None:
            cur.fail(f"unknown node type {ntype}")
        return base
    n = cur.integer()
    if n == 255:
        if base is None:
            cur.fail(f"unknown node type {ntype}")
        return base
    fields: list[Field] = []
    if base is None:
        return _read_new_type(cur, ntype, n)
    k = 0  # next base field
    base_fields = base.fields
    while True:
        op = cur.char()
        if op == "Z":
            break
        if op in "CD":
            if k >= len(base_fields):
                cur.fail(f"schema edit {op!r} past the end of node type {ntype}'s base layout")
            if op == "C":
                if base_fields[k].type == "?":
                    cur.fail(
                        f"node type {ntype} keeps base field {base_fields[k].name!r}, "
                        "whose type this reader does not know"
                    )
                fields.append(base_fields[k])
            k += 1
        elif op in "IA":
            name, code, n_elts = _read_field_spec(cur)
            fields.append(Field(name, code, n_elts if n_elts > 1 else 1))
        else:
            cur.i -= 1
            cur.fail(f"bad schema edit {op!r} for node type {ntype}")
    if len(fields) != n:
        cur.fail(f"node type {ntype}'s embedded layout has {len(fields)} fields, not {n}")
    return Layout(ntype, base.name, tuple(fields))


def _header(text: str) -> tuple[dict[str, str], int]:
    header: dict[str, str] = {}
    end = text.find("**END_OF_HEADER")
    if end < 0:
        if text.lstrip().startswith("T"):
            return header, len(text) - len(text.lstrip())
        raise XtFormatError("not a Parasolid XT text file (no **END_OF_HEADER and no transmit banner)")
    for m in re.finditer(r"([A-Z_]+)=([^;]*);", text[:end]):
        header[m.group(1)] = m.group(2).strip()
    nl = text.find("\n", end)
    return header, (nl + 1 if nl >= 0 else len(text))


def is_xt_text(head: bytes) -> bool:
    """Whether these first bytes open a Parasolid text part (the header preamble or the banner)."""
    h = head.lstrip(b"\xef\xbb\xbf").lstrip()
    return h.startswith(b"**ABCDEFGHIJKLMNOPQRSTUVWXYZ") or h.startswith(b"T51 : TRANSMIT FILE")


def parse(text: str) -> XtFile:
    """Parse the whole text of an XT part file; raises :class:`XtFormatError` when malformed."""
    header, start = _header(text)
    if header.get("FORMAT", "text") not in ("text", ""):
        raise XtFormatError(f"XT format {header['FORMAT']!r} is not supported (only text .x_t)")
    data = text[start:].replace("\r", "").replace("\n", "")
    m = _BANNER.match(data.lstrip())
    if m is None:
        raise XtFormatError("no transmit banner (T51 : TRANSMIT FILE ...) after the header")
    pos = len(data) - len(data.lstrip()) + m.end()
    schema = m.group(3)
    embedded = data.startswith("_" + BASE_SCHEMA, pos)
    if embedded:
        pos += 1 + len(BASE_SCHEMA)
        schema += "_" + BASE_SCHEMA
    elif data.startswith("_", pos):
        raise XtFormatError(f"embedded schema on base {data[pos + 1 : pos + 6]!r} is not supported")
    cur = _Cursor(data, pos)
    if embedded:
        cur.integer()  # the writer's schema size (not needed to read)
    cur.integer()  # user field size
    layouts: dict[int, Layout] = {}
    nodes: dict[int, Node] = {}
    while True:
        ntype = cur.integer()
        if ntype == 1:
            cur.integer()
            break
        if ntype <= 0:
            cur.fail(f"bad node type {ntype}")
        layout = layouts.get(ntype)
        if layout is None:
            layout = layouts[ntype] = _read_layout(cur, ntype, embedded)
        length = cur.integer() if layout.variable else None
        if length is not None and length < 0:
            cur.fail(f"negative length {length}")
        index = cur.integer()
        if index in nodes:
            cur.fail(f"node index {index} appears twice")
        values = {f.name: _read_field(cur, f, length) for f in layout.fields}
        nodes[index] = Node(ntype, layout.name, index, values)
        if len(nodes) > MAX_NODES:
            cur.fail(f"more than {MAX_NODES} nodes")
    if 1 not in nodes:
        raise XtFormatError("no root node (index 1)")
    return XtFile(header, m.group(2), schema, nodes, layouts)
