"""Names are compared as written (issue 20 item 3).

Python's parser folds identifiers to Unicode NFKC (fullwidth 'ｃ' reads as 'c'), and two names
from different scripts can look the same (Latin 'c', Cyrillic 'с'). So an identifier must be
NFKC-stable, and no two names of one netlist may share a *skeleton*: NFKC, then the Unicode
TR 39 confusable mapping restricted to the scripts that carry look-alikes of Latin letters
(Greek, Cyrillic; fullwidth forms go through NFKC). ASCII names are never confusable with one
another here (`k1` and `kl` are both fine). ``check_label`` is the rule of names that are not
identifiers (design parts, record columns): printable, no control or bidirectional characters.
"""
from __future__ import annotations

import unicodedata
from typing import Iterable

from .errors import RegshockError

__all__ = ["skeleton", "nfkc_stable", "check_identifier", "check_distinct", "check_label", "shown", "CONFUSABLES"]

# TR 39 confusables.txt (prototype: a Latin letter or digit) for Greek and Cyrillic letters
CONFUSABLES = {
    # Cyrillic small
    "а": "a", "е": "e", "ё": "ë", "һ": "h", "і": "i", "ї": "ï", "ј": "j",
    "о": "o", "п": "n", "р": "p", "с": "c", "у": "y",
    "х": "x", "ѕ": "s", "ԁ": "d", "ԛ": "q", "ԝ": "w", "ɡ": "g", "ӏ": "l", "ү": "y",
    # Cyrillic capital
    "А": "A", "В": "B", "Е": "E", "Ё": "Ë", "З": "3", "І": "I", "Ї": "Ï", "Ј": "J", "К": "K",
    "М": "M", "Н": "H", "О": "O", "Р": "P", "С": "C", "Т": "T", "У": "Y", "Х": "X", "Ѕ": "S",
    "Ԁ": "D", "Ԛ": "Q", "Ԝ": "W", "Ӏ": "I", "Ү": "Y",
    # Greek small
    "α": "a", "ο": "o", "ν": "v", "ι": "i", "ρ": "p", "υ": "u", "χ": "x",
    "γ": "y", "ς": "c", "ϲ": "c", "ϳ": "j",
    # Greek capital
    "Α": "A", "Β": "B", "Ε": "E", "Ζ": "Z", "Η": "H", "Ι": "I", "Κ": "K", "Μ": "M", "Ν": "N",
    "Ο": "O", "Ρ": "P", "Τ": "T", "Υ": "Y", "Χ": "X", "Ϲ": "C", "Ϳ": "J",
    # Latin look-alikes outside ASCII
    "ı": "i", "ȷ": "j", "ℓ": "l", "ſ": "f",
}
_BIDI = {"LRE", "RLE", "PDF", "LRO", "RLO", "LRI", "RLI", "FSI", "PDI"}


def nfkc_stable(name: str) -> bool:
    """True if NFKC leaves `name` as it is (so Python's parser reads it as written)."""
    return unicodedata.normalize("NFKC", name) == name


def skeleton(name: str) -> str:
    """The TR 39 skeleton of `name` for Latin, Greek, Cyrillic and fullwidth letters: NFD,
    the confusable prototypes, NFD again (what two look-alike names share)."""
    text = unicodedata.normalize("NFKD", name)
    text = "".join(CONFUSABLES.get(ch, ch) for ch in unicodedata.normalize("NFC", text))
    return unicodedata.normalize("NFD", text)


def shown(name: str) -> str:
    """The name with every non-ASCII character followed by its code point (U+0441 ...)."""
    return "".join(ch if ch.isascii() else f"{ch}(U+{ord(ch):04X})" for ch in name)


def check_identifier(name: str, what: str) -> str:
    """A parameter name (or any identifier an expression uses) that Python's parser reads as
    written: NFKC-stable. RegshockError otherwise."""
    if not nfkc_stable(name):
        folded = unicodedata.normalize("NFKC", name)
        raise RegshockError(f"{what} '{shown(name)}' is not in Unicode normal form NFKC: it would be read as "
                            f"'{shown(folded)}'; write the name as '{folded}' or choose another")
    return name


def check_distinct(names: Iterable[tuple[str, object]], what: str) -> None:
    """Refuse two different names of one namespace with the same skeleton. `names` are
    (name, where) pairs; the error carries the `where` (a line) of the second name as
    ``exc.where`` for the caller to locate."""
    seen: dict[str, str] = {}
    for name, where in names:
        key = skeleton(name)
        other = seen.setdefault(key, name)
        if other != name:
            exc = RegshockError(f"{what} '{shown(name)}' looks like '{shown(other)}' (confusable Unicode "
                                f"characters, TR 39); names must differ visibly: rename one of them")
            exc.where = where
            raise exc


def check_label(value: object, what: str, limit: int = 200) -> str:
    """A name that is not an identifier (a catalogue part, a spec, a record column): a
    printable string of at most `limit` characters with no control, format (bidi) or
    line-breaking characters. RegshockError otherwise."""
    text = str(value)
    if not text.strip():
        raise RegshockError(f"{what}: empty name")
    if len(text) > limit:
        raise RegshockError(f"{what} '{text[:40]}...': longer than {limit} characters")
    for ch in text:
        if not ch.isprintable() or unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp") \
                or unicodedata.bidirectional(ch) in _BIDI:
            safe = "".join(c if c.isprintable() and unicodedata.category(c) != "Cf" else f"\\u{ord(c):04x}"
                           for c in text[:80])
            raise RegshockError(f"{what} '{safe}' contains the control or bidirectional character "
                                f"U+{ord(ch):04X}; names are printable text")
    return text
