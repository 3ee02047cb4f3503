"""How to fix the syntax errors new users meet most, said in the message: a comma
between members, `m/s` for a unit, a number without its unit."""
from __future__ import annotations

import re

_NUMBER_BEFORE = re.compile(r"(?:^|[\s(,:])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?\s*$")
_UNIT_BEFORE = re.compile(r"\d\s*[A-Za-z_]\w*(?:\^-?\d+)?(?:\.[A-Za-z_]\w*(?:\^-?\d+)?)*\s*$")


def syntax_hint(text: str, offset: int, start: int = 0) -> str:
    """A sentence saying how to fix the syntax error at `offset` (text[start:] is the
    declaration), or ''."""
    before = text[max(start, offset - 80):offset]
    at = text[offset:offset + 1]
    if at == "/" and _UNIT_BEFORE.search(before):
        return "; units are multiplied with '.' and divided with negative powers: write m.s^-1 for m/s"
    if at in (",", ")") and _NUMBER_BEFORE.search(before) and "(" in text[start:offset]:
        return "; a quantity needs its unit after the number, e.g. 0 m or 0 rad"
    if at == "," and _inside_braces(text, start, offset):
        return "; members are separated by new lines or spaces, not commas"
    return ""


def _inside_braces(text: str, start: int, offset: int) -> bool:
    """True when `offset` is inside `{ }` and not inside `( )` of the declaration."""
    braces = parens = 0
    for ch in text[start:offset]:
        if ch == "{":
            braces += 1
        elif ch == "}":
            braces -= 1
        elif ch == "(":
            parens += 1
        elif ch == ")":
            parens -= 1
    return braces > 0 and parens <= 0
