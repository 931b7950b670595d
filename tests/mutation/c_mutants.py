"""The C mutation operators: where each applies in a source file, and the mutated text.

Operator set (one textual change per mutant, on code only: comments, strings, character
constants and preprocessor lines are never touched):

- ``cmp``   flipped comparison: ``<`` -> ``>=``, ``<=`` -> ``>``, ``>`` -> ``<=``, ``>=`` -> ``<``,
  ``==`` -> ``!=``, ``!=`` -> ``==`` (the condition negated);
- ``const`` off-by-one constant: an integer literal ``n`` -> ``n + 1``, a float literal
  ``x`` -> ``x + 1`` (suffixes kept). Literals inside ``[...]`` are left alone: a changed array
  size or index is undefined behaviour (an out-of-bounds access), not a wrong law;
- ``drop``  dropped term: ``a + t`` / ``a - t`` -> ``a``, where ``t`` is the product term right of
  a binary ``+`` or ``-`` (``x * y``, ``f(x) / y``, ``(a - b)``, ``p->v[0]``);
- ``swap``  swapped arguments: the first two arguments of a call exchanged (when they differ).

A mutant that does not compile is counted apart (``build_error``), not as killed.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass

OPERATORS = ("cmp", "const", "drop", "swap")

_MASK_RE = re.compile(
    r"/\*.*?\*/|//[^\n]*|\"(?:\\.|[^\"\\\n])*\"|'(?:\\.|[^'\\\n])*'|^[ \t]*#[^\n]*(?:\\\n[^\n]*)*",
    re.S | re.M)
_TOKEN_RE = re.compile(
    r"(?P<num>(?:0[xX][0-9a-fA-F]+[uUlL]*)|(?:(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fFuUlL]*))"
    r"|(?P<id>[A-Za-z_]\w*)"
    r"|(?P<op><<=|>>=|->|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||[-+*/%&|^]=|[-+*/%<>=!~?:;,.()\[\]{}&|^])")
_KEYWORDS = {"if", "while", "for", "switch", "return", "sizeof", "case", "do", "else"}
_FLIP = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}
_OPERAND_END = {")", "]", "}", ";", ",", "+", "-", "<", ">", "<=", ">=", "==", "!=", "&&", "||",
                "?", ":", "=", "+=", "-=", "*=", "/=", "&", "|", "^", "<<", ">>"}


@dataclass(frozen=True)
class Token:
    kind: str  #: "num", "id" or "op"
    text: str
    start: int
    end: int


@dataclass(frozen=True)
class CMutant:
    """One mutant of one C file: replace ``source[start:end]`` by ``replacement``."""

    path: str  #: relative to the tree, e.g. "native/src/bf_brake.c"
    operator: str
    start: int
    end: int
    replacement: str
    line: int
    original: str

    @property
    def ident(self) -> str:
        return f"{self.path}:{self.line}:{self.operator}:{self.start}"

    def apply(self, source: str) -> str:
        if source[self.start:self.end] != self.original:
            raise ValueError(f"{self.ident}: the source changed under the mutant")
        return source[: self.start] + self.replacement + source[self.end:]

    def diff(self, source: str) -> str:
        """The mutated line, before and after (unified-diff style)."""
        ls = source.rfind("\n", 0, self.start) + 1
        le = source.find("\n", self.end)
        le = len(source) if le < 0 else le
        before = source[ls:le]
        after = source[ls:self.start] + self.replacement + source[self.end:le]
        return f"--- {self.path}:{self.line}\n-{before}\n+{after}"


def tokens(source: str) -> list[Token]:
    """Code tokens of a C source, comments/strings/preprocessor lines masked out."""
    masked = _MASK_RE.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), source)
    return [Token(m.lastgroup or "op", m.group(0), m.start(), m.end()) for m in _TOKEN_RE.finditer(masked)]


def _bump(literal: str) -> str:
    m = re.fullmatch(r"(0[xX][0-9a-fA-F]+|[0-9.]+(?:[eE][+-]?\d+)?)([fFuUlL]*)", literal)
    assert m is not None, literal
    body, suffix = m.groups()
    if body[:2] in ("0x", "0X"):
        return f"0x{int(body, 16) + 1:x}{suffix}"
    if re.fullmatch(r"\d+", body):
        return f"{int(body) + 1}{suffix}"
    value = float(body) + 1.0
    text = repr(value)
    if "e" not in text and "." not in text:
        text += ".0"
    return f"{text}{suffix}"


def _operand_end(toks: list[Token], i: int) -> int:
    """Index one past the product term that starts at toks[i] (or i if none parses)."""
    j = i
    while True:
        while j < len(toks) and toks[j].text in ("-", "+", "!", "~", "*", "&"):
            j += 1  # unary prefixes
        if j >= len(toks):
            return i
        t = toks[j]
        if t.text == "(":
            j = _match(toks, j) + 1
        elif t.kind in ("id", "num"):
            j += 1
        else:
            return i
        while j < len(toks) and toks[j].text in ("(", "[", ".", "->", "++", "--"):
            if toks[j].text in ("(", "["):
                j = _match(toks, j) + 1
            elif toks[j].text in (".", "->"):
                j += 2
            else:
                j += 1
        if j < len(toks) and toks[j].text in ("*", "/", "%"):
            j += 1
            continue
        return j if j < len(toks) and toks[j].text in _OPERAND_END else i


def _match(toks: list[Token], i: int) -> int:
    pairs = {"(": ")", "[": "]", "{": "}"}
    want, depth = pairs[toks[i].text], 0
    for k in range(i, len(toks)):
        if toks[k].text == toks[i].text:
            depth += 1
        elif toks[k].text == want:
            depth -= 1
            if depth == 0:
                return k
    return len(toks) - 1


def _line(source: str, pos: int) -> int:
    return source.count("\n", 0, pos) + 1


def sites(path: str, source: str) -> list[CMutant]:
    """Every mutant of every operator in one file, in source order."""
    toks = tokens(source)
    out: list[CMutant] = []
    bracket = 0
    for i, t in enumerate(toks):
        if t.text == "[":
            bracket += 1
        elif t.text == "]":
            bracket -= 1
        if t.kind == "op" and t.text in _FLIP:
            out.append(CMutant(path, "cmp", t.start, t.end, _FLIP[t.text], _line(source, t.start), t.text))
        elif t.kind == "num" and bracket == 0:
            out.append(CMutant(path, "const", t.start, t.end, _bump(t.text), _line(source, t.start), t.text))
        elif t.text in ("+", "-") and i > 0 and (toks[i - 1].kind in ("id", "num") or toks[i - 1].text in (")", "]")) \
                and toks[i - 1].text not in _KEYWORDS:
            end = _operand_end(toks, i + 1)
            if end > i + 1:
                s, e = toks[i].start, toks[end - 1].end
                out.append(CMutant(path, "drop", s, e, "", _line(source, s), source[s:e]))
        elif t.text == "(" and i > 0 and toks[i - 1].kind == "id" and toks[i - 1].text not in _KEYWORDS \
                and (i < 2 or toks[i - 2].kind != "id" or toks[i - 2].text in _KEYWORDS):
            # a call (not a declaration "type name(": two identifiers in a row)
            close = _match(toks, i)
            args, depth, start = [], 0, i + 1
            for k in range(i + 1, close + 1):
                if toks[k].text in ("(", "[", "{"):
                    depth += 1
                elif toks[k].text in (")", "]", "}"):
                    if depth == 0:
                        args.append((start, k))
                    depth -= 1
                elif toks[k].text == "," and depth == 0:
                    args.append((start, k))
                    start = k + 1
            if len(args) >= 2 and args[0][1] > args[0][0] and args[1][1] > args[1][0]:
                a0 = source[toks[args[0][0]].start:toks[args[0][1] - 1].end]
                a1 = source[toks[args[1][0]].start:toks[args[1][1] - 1].end]
                if a0 != a1:
                    s, e = toks[args[0][0]].start, toks[args[1][1] - 1].end
                    out.append(CMutant(path, "swap", s, e, f"{a1}, {a0}", _line(source, s), source[s:e]))
    return out


def sample(path: str, source: str, n: int | None, seed: int) -> list[CMutant]:
    """``n`` mutants of one file drawn without replacement (None: all), in source order."""
    every = sites(path, source)
    if n is None or n >= len(every):
        return every
    picked = random.Random(f"{seed}:{path}").sample(range(len(every)), n)
    return [every[k] for k in sorted(picked)]
