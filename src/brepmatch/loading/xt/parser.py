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

Binary ``.x_b`` (neutral binary) carries the same nodes with binary tokens instead of spaced
text: ``PS`` and two bytes, then big-endian values: strings as a 2-byte length and their bytes
(the banner, the schema key, field names, and any text header), ``d``/``p``/``t`` and lengths
as 4-byte integers, node types and ``n`` as 2-byte integers, ``w`` as an unsigned 2-byte
integer, ``u`` and layout field counts (255: the base layout) as one byte, reals as 8-byte
IEEE doubles (the null real -3.14158e13 is unset), characters and logicals as one byte. The
1-byte counts and 2-byte string lengths follow what has been published about real files (a
byte field count and "short strings" in binary embedded schemas; ``PS``, two zero bytes and
the banner's length 51 before ``: TRANSMIT FILE``), but no Parasolid-written ``.x_b`` was at
hand: this layout is checked only against files brepmatch's writer makes from the text
samples (see docs/xt.md); a file that disagrees with it fails on a type, length or pointer
check, in one line, rather than loading.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from typing import Any, NoReturn, Protocol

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

    def number(self, code: str) -> int:
        """An integer field of type ``code`` (text writes every width the same way)."""
        return self.integer()

    def short(self) -> int:
        return self.integer()

    def count(self) -> int:
        """A layout's field count (255: the base layout)."""
        return self.integer()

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


class Tokens(Protocol):
    """What the node reader asks of a token stream, text or binary."""

    i: int  # the position (character or byte), for messages

    def fail(self, why: str) -> NoReturn: ...
    def integer(self) -> int: ...
    def number(self, code: str) -> int: ...
    def short(self) -> int: ...
    def count(self) -> int: ...
    def real(self) -> float | None: ...
    def char(self) -> str: ...
    def chars(self, k: int) -> str: ...
    def text(self) -> str: ...


#: the binary form's null (unset) real
NULL_REAL = -3.14158e13
_INT_FORMATS = {"d": ">i", "p": ">i", "t": ">i", "n": ">h", "w": ">H", "u": ">B"}


class _BinaryCursor:
    """Big-endian binary tokens (neutral binary), from ``start`` in ``data``."""

    def __init__(self, data: bytes, start: int) -> None:
        self.b = data
        self.i = start

    def fail(self, why: str) -> NoReturn:
        raise XtFormatError(f"{why} at byte {self.i} of the binary part data")

    def _take(self, k: int) -> bytes:
        if k < 0 or self.i + k > len(self.b):
            self.fail("unexpected end of data (the file is truncated)")
        out = self.b[self.i : self.i + k]
        self.i += k
        return out

    def _unpack(self, fmt: str) -> Any:
        return struct.unpack(fmt, self._take(struct.calcsize(fmt)))[0]

    def integer(self) -> int:
        return int(self._unpack(">i"))

    def number(self, code: str) -> int:
        return int(self._unpack(_INT_FORMATS[code]))

    def short(self) -> int:
        return int(self._unpack(">h"))

    def count(self) -> int:
        return int(self._unpack(">B"))

    def real(self) -> float | None:
        v = float(self._unpack(">d"))
        return None if v == NULL_REAL else v

    def char(self) -> str:
        return self._take(1).decode("latin-1")

    def chars(self, k: int) -> str:
        return self._take(k).decode("latin-1")

    def text(self) -> str:
        k = int(self._unpack(">H"))
        if k > len(self.b):
            self.fail(f"string of {k} bytes in a {len(self.b)}-byte file")
        return self.chars(k)


def _read_value(cur: Tokens, code: str) -> Any:
    if code in CHARS:
        c = cur.char()
        if code == "l":
            c = {"\x00": "F", "\x01": "T"}.get(c, c)  # binary writes 0/1 or T/F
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
    return cur.number(code)


def _read_field(cur: Tokens, f: Field, length: int | None) -> Any:
    count = length if f.count == -1 else f.count
    if f.type == "c" and f.count == -1:
        return cur.chars(count or 0)
    if f.count == 1:
        return _read_value(cur, f.type)
    return [_read_value(cur, f.type) for _ in range(count or 0)]


def _read_field_spec(cur: Tokens) -> tuple[str, str, int]:
    name = cur.text()
    ptr_class = cur.short()
    n_elts = cur.short()
    code = "p" if ptr_class else cur.text()
    if len(code) != 1 or (code not in NUMBERS and code not in CHARS):
        cur.fail(f"new field {name!r} of unknown type {code!r}")
    return name, code, n_elts


def _read_new_type(cur: Tokens, ntype: int, n: int) -> Layout:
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


def _read_layout(cur: Tokens, ntype: int, embedded: bool) -> Layout:
    base = BASE.get(ntype)
    if not embedded:
        if base is None:
            cur.fail(f"unknown node type {ntype}")
        return base
    n = cur.count()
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
    header.update(_header_fields(text[:end]))
    nl = text.find("\n", end)
    return header, (nl + 1 if nl >= 0 else len(text))


def _header_fields(text: str) -> dict[str, str]:
    return {m.group(1): m.group(2).strip() for m in re.finditer(r"([A-Z_]+)=([^;]*);", text)}


def is_xt_text(head: bytes) -> bool:
    """Whether these first bytes open a Parasolid text part (the header preamble or the banner)."""
    h = head.lstrip(b"\xef\xbb\xbf").lstrip()
    return h.startswith(b"**ABCDEFGHIJKLMNOPQRSTUVWXYZ") or h.startswith(b"T51 : TRANSMIT FILE")


_SCHEMA_KEY = re.compile(r"SCH_(\d+)_(\d+)(?:_(\d+))?$")


def _schema(key: str) -> tuple[str, bool]:
    """The schema key without its base, and whether it names the base schema (embedded layouts)."""
    m = _SCHEMA_KEY.match(key)
    if m is None:
        raise XtFormatError(f"bad schema key {key[:40]!r}")
    if m.group(3) is None:
        return key, False
    if m.group(3) != BASE_SCHEMA:
        raise XtFormatError(f"embedded schema on base {m.group(3)!r} is not supported")
    return key, True


def _read_nodes(cur: Tokens, embedded: bool) -> tuple[dict[int, Layout], dict[int, Node]]:
    """The nodes up to the terminator, after the user-field size (and schema size)."""
    if embedded:
        cur.integer()  # the writer's schema size (not needed to read)
    cur.integer()  # user field size
    layouts: dict[int, Layout] = {}
    nodes: dict[int, Node] = {}
    while True:
        ntype = cur.short()
        if ntype == 1:
            cur.number("p")
            break
        if ntype <= 0:
            cur.fail(f"bad node type {ntype}")
        layout = layouts.get(ntype)
        if layout is None:
            layout = layouts[ntype] = _read_layout(cur, ntype, embedded)
        length = cur.integer() if layout.variable else None
        if length is not None and length < 0:
            cur.fail(f"negative length {length}")
        index = cur.number("p")
        if index in nodes:
            cur.fail(f"node index {index} appears twice")
        values = {f.name: _read_field(cur, f, length) for f in layout.fields}
        nodes[index] = Node(ntype, layout.name, index, values)
        if len(nodes) > MAX_NODES:
            cur.fail(f"more than {MAX_NODES} nodes")
    if 1 not in nodes:
        raise XtFormatError("no root node (index 1)")
    return layouts, nodes


def parse(text: str) -> XtFile:
    """Parse the whole text of an XT part file; raises :class:`XtFormatError` when malformed."""
    header, start = _header(text)
    if header.get("FORMAT", "text") not in ("text", ""):
        raise XtFormatError(f"the header says FORMAT={header['FORMAT']}, but the part data is text")
    data = text[start:].replace("\r", "").replace("\n", "")
    pos = len(data) - len(data.lstrip())
    if not data.startswith("T", pos):
        raise XtFormatError("no transmit banner (T51 : TRANSMIT FILE ...) after the header")
    cur = _Cursor(data, pos + 1)
    m = re.match(r": TRANSMIT FILE created by modeller version (\d+)$", cur.text())
    if m is None:
        raise XtFormatError("no transmit banner (T51 : TRANSMIT FILE ...) after the header")
    schema, embedded = _schema(cur.text())
    layouts, nodes = _read_nodes(cur, embedded)
    return XtFile(header, m.group(1), schema, nodes, layouts)


def is_xt_binary(head: bytes) -> bool:
    """Whether these first bytes open a Parasolid neutral binary part (``PS``, after any text header)."""
    if head.startswith(b"PS"):
        return True
    end = head.find(b"**END_OF_HEADER")
    if end < 0 or not head.lstrip().startswith(b"**ABCDEFGHIJKLMNOPQRSTUVWXYZ"):
        return False
    nl = head.find(b"\n", end)
    return nl >= 0 and head[nl + 1 : nl + 3] == b"PS"


def parse_binary(data: bytes) -> XtFile:
    """Parse a neutral binary part (``.x_b``): an optional text header, then ``PS`` and the
    binary tokens (see the module docstring); raises :class:`XtFormatError` when malformed."""
    header: dict[str, str] = {}
    start = 0
    end = data.find(b"**END_OF_HEADER")
    if not data.startswith(b"PS") and end >= 0:
        header = _header_fields(data[:end].decode("latin-1"))
        nl = data.find(b"\n", end)
        start = nl + 1 if nl >= 0 else len(data)
    if data[start : start + 2] != b"PS":
        raise XtFormatError("not a Parasolid neutral binary part (no PS after the header)")
    cur = _BinaryCursor(data, start + 2)
    cur.short()  # two bytes before the banner, zero in the files seen described (not used)
    banner = cur.text()
    while banner.startswith("**"):  # a header written as strings inside the binary data
        header.update(_header_fields(banner))
        banner = cur.text()
    m = re.match(r": TRANSMIT FILE created by modeller version (\d+)", banner)
    if m is None:
        raise XtFormatError(f"no transmit banner in the binary part data (found {banner[:30]!r})")
    schema, embedded = _schema(cur.text())
    layouts, nodes = _read_nodes(cur, embedded)
    return XtFile(header, m.group(1), schema, nodes, layouts)


def parse_bytes(data: bytes) -> XtFile:
    """Parse an XT part, text or neutral binary, from the file's bytes."""
    if is_xt_binary(data[:4096]):
        return parse_binary(data)
    return parse(data.decode("latin-1"))
