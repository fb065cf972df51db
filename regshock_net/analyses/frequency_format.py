"""Text, LaTeX and JSON forms of frequency responses: rational functions of s printed with
numerator and denominator in descending powers of s, or nested forms printed as they stand
(sympy-parsable as text)."""
from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np
import sympy as sp
from sympy.printing.str import StrPrinter

from ..symbolic.nodal import S


class _NestedPrinter(StrPrinter):
    """sympy's text, with every double-precision number printed by its shortest round-trip
    repr, so the text parses back to exactly the numbers it was printed from."""

    def _print_Float(self, expr):
        if expr._prec == 53:
            return repr(float(expr))
        return super()._print_Float(expr)


def nested_text(expr: sp.Expr) -> str:
    """A nested expression as sympy-parsable text, as it stands (nothing expanded), its
    numbers exact (53-bit floats by their round-trip repr)."""
    return _NestedPrinter().doprint(expr)


def nice_number(c: float) -> sp.Expr:
    if math.isfinite(c) and c == round(c) and abs(c) < 1e15:
        return sp.Integer(int(round(c)))
    return sp.Float(c)              # 53 bits: the double exactly


def collect_s(expr: sp.Expr) -> sp.Expr:
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    num = sp.collect(sp.expand(num), S)
    den = sp.collect(sp.expand(den), S)
    return num if den == 1 else num / den


def _s_terms(expr: sp.Expr) -> list[tuple[int, sp.Expr]]:
    """[(power of s, coefficient)] in descending powers."""
    expr = sp.expand(expr)
    if expr == 0:
        return []
    out = []
    for key, c in sp.collect(expr, S, evaluate=False).items():
        k = sp.degree(key, S) if key != 1 else 0
        out.append((int(k), sp.factor_terms(c)))
    return sorted(out, key=lambda t: -t[0])


def _format_poly(expr: sp.Expr, latex: bool) -> tuple[str, bool]:
    """A polynomial in s in descending powers, common power of s and sign taken out.
    Returns (text, is_single_factor)."""
    terms = _s_terms(expr)
    if not terms:
        return "0", True
    p = min(k for k, _ in terms)
    neg = terms[0][1].could_extract_minus_sign()
    if neg:
        terms = [(k, -c) for k, c in terms]
    def pr(e):                      # floats without trailing zeros: 0.5, not 0.500000000000000
        return sp.latex(e, full_prec=False) if latex else sp.sstr(e, full_prec=False)

    def spow(k):
        if k == 0:
            return ""
        if latex:
            return "s" if k == 1 else f"s^{{{k}}}"
        return "s" if k == 1 else f"s**{k}"

    parts = []
    for i, (k, c) in enumerate(terms):
        k -= p if len(terms) > 1 else 0
        sign = " + "
        if c.could_extract_minus_sign():
            sign, c = " - ", -c
        if c == 1:
            body = spow(k) or "1"
        else:
            cs = pr(c)
            if isinstance(c, sp.Add):
                cs = (r"\left(" + cs + r"\right)") if latex else f"({cs})"
            if k:
                body = f"{cs} {spow(k)}" if latex else f"{cs}*{spow(k)}"
            else:
                body = cs
        parts.append((sign if i else ("-" if sign == " - " else "")) + body)
    text = "".join(parts)
    single = len(terms) == 1
    if len(terms) > 1 and p:
        text = (f"{spow(p)} \\left({text}\\right)" if latex else f"{spow(p)}*({text})")
        single = True
    if neg:
        text = f"-{text}" if single else (r"-\left(" + text + r"\right)" if latex else f"-({text})")
        single = True
    return text, single


def format_rational(expr: sp.Expr, latex: bool = False) -> str:
    """A rational function of s printed with numerator and denominator in descending powers
    of s (sympy-parsable when latex is False)."""
    num, den = sp.fraction(sp.together(expr))
    n, n_single = _format_poly(num, latex)
    if sp.expand(den) == 1:
        return n
    d, d_single = _format_poly(den, latex)
    if latex:
        return rf"\frac{{{n}}}{{{d}}}"
    return f"{n if n_single else '(' + n + ')'}/{d if d_single and '*' not in d else '(' + d + ')'}"


def response_json(resp: Any, freqs_hz: Iterable[float] = (), symbolic: bool = False,
                  nested: bool | None = None) -> dict:
    """JSON form of a FrequencyResponse `resp`:
    {"expression": sympy-parsable text in s (numbers bound; with symbolic=True in the user's
    parameters), "values": [[f_Hz, re, im], ...]} (non-finite parts as null). The expression is
    the nested form where `nested` is True, or None and the response is large (``resp.large``),
    else the expanded rational function."""
    freqs = [float(f) for f in freqs_hz]
    text = resp.text("parameters" if symbolic else "numeric", nested=nested)
    vals = resp.evaluate(np.array(freqs)) if freqs else np.array([], dtype=complex)
    rows = [[f, float(h.real) if np.isfinite(h.real) else None, float(h.imag) if np.isfinite(h.imag) else None]
            for f, h in zip(freqs, vals)]
    return {"expression": text, "values": rows}


def pole_zero_table(resp: Any) -> list[dict]:
    """The poles and zeros of a response, one row per root in the upper half plane or on the
    real axis (a conjugate pair is one row): kind ('pole' or 'zero'), the root s/(2 pi) as
    re and im [Hz], the natural frequency f_n = |s|/(2 pi) [Hz] and the damping ratio
    zeta = -Re(s)/|s| (None for a root at s = 0)."""
    rows = []
    for kind, roots in (("pole", resp.poles_hz()), ("zero", resp.zeros_hz())):
        for r in np.asarray(roots, complex):
            if r.imag < 0:
                continue
            f_n = abs(r)
            rows.append({"kind": kind, "re_hz": float(r.real), "im_hz": float(r.imag), "f_n_hz": float(f_n),
                         "zeta": float(-r.real / f_n) if f_n > 0 else None})
    return rows


def format_pole_zero_table(rows: list[dict]) -> list[str]:
    """The pole and zero table as text lines (natural frequency [Hz], damping ratio)."""
    lines = [f"  {'':<5} {'re [Hz]':>13} {'im [Hz]':>13} {'f_n [Hz]':>13} {'zeta':>10}"]
    for r in rows:
        zeta = f"{r['zeta']:>10.4g}" if r["zeta"] is not None else f"{'-':>10}"
        lines.append(f"  {r['kind']:<5} {r['re_hz']:>13.6g} {r['im_hz']:>13.6g} {r['f_n_hz']:>13.6g} {zeta}")
    return lines
