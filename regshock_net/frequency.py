"""Frequency domain: symbolic impedance, mobility and transfer functions of one mode.

The Laplace-domain network equations are written straight from the branches of a mode (never
by inverting sI - A of the state equations), in modified-nodal form:

* unknowns: every node potential X_n(s) and the flow of every branch that has no admittance
  (across sources, the ports of ideal transformers); the flows of the other branches follow
  from their admittances;
* admittances: ACROSS_STORE f = coef s u (inerter, mass, capacitor), FLOW_STORE
  f = u / (coef s) (spring k/s, inductor 1/(L s)), CONDUCTANCE f = coef u (damper c, 1/R);
* sources: the driving source keeps its waveform W(s) (times its scale and s^order: a
  displacement source imposes the velocity s W(s)); every other source is zeroed, across
  sources (velocity, angular velocity, displacement, voltage) becoming shorts (u = 0) and
  through sources (force, torque, current) opens (f = 0), as DESIGN section 8 says;
* couplings (lead screw, gear, machines) as ideal transformers u2 = n u1, f1 = -n f2;
* KCL at every node: the flows leaving it sum to the flow injected there.

The equations are solved exactly over QQ(s, pi, element symbols) (``.symbolic``, computed on
first use) and over QQ(s, pi) with the bound numbers as exact rationals (``.evaluate``, the
numeric coefficients, ``--json``). Each output is c^T M^-1 r = -det([[M, r], [c^T, 0]]) / det M
with the determinants taken fraction-free (Bareiss, sympy ``DomainMatrix`` machinery) over the
polynomial ring and one gcd cancellation at the end, so results are rational functions in
lowest terms. ``.expression`` is the symbolic result with each element symbol replaced by the
user's expression (the YAML parameters).

Conventions (DESIGN section 2, force-current analogy): a port (a, b) has across
u = x_a - x_b; the driving-point *mobility* is Y = u / F with a unit flow F injected into a
and taken out at b, every source zeroed; the *impedance* is Z = F / u with a unit across
imposed between a and b. Z = 1 / Y, but each is computed directly, so each stays defined where
the other is infinite (a port shorted by an across source has Y = 0).

In the electrical domain across / flow is V / I, so a "mobility" there is the circuit
impedance of electrical engineering and our "impedance" its admittance: the names follow the
force-current analogy throughout.

Quantities use the DESIGN names: ``NODE`` (its across), ``NODE.x`` (its displacement, the
across divided by s), ``BRANCH.flow``, ``BRANCH.across`` where BRANCH is an element name or,
for a two-port, ``ELEMENT.port1`` / ``ELEMENT.port2``.

Frequencies are in Hz throughout the public API; s = j 2 pi f on the imaginary axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import networkx as nx
import numpy as np
import sympy as sp
from sympy.polys.matrices.dense import ddm_idet

from .elements import GROUND, Branch, Coupling, Element, Kind, Signal
from .errors import AnalysisError, ParameterError

__all__ = ["S", "FrequencyResponse", "FrequencyAnalysis", "SourceEquivalent", "impedance", "mobility",
           "transfer", "source_equivalent", "parse_mode"]

S = sp.Symbol("s")
TWO_PI = 2.0 * math.pi
K_NUM = sp.QQ.frac_field(S, sp.pi)   # the field of bound responses
_PORT_DRIVE = "__port_drive__"       # channel of the across driver added for an impedance
_SHORT = "__port_short__"            # channel of the short added for a blocked flow


def _field(symbols: Iterable[sp.Symbol]):
    syms = sorted(set(symbols) - {S}, key=str)
    return sp.QQ.frac_field(S, sp.pi, *syms)


# --- formatting ------------------------------------------------------------------------------

def _nice_number(c: float) -> sp.Expr:
    if math.isfinite(c) and c == round(c) and abs(c) < 1e15:
        return sp.Integer(int(round(c)))
    return sp.Float(c)              # 53 bits: the double exactly


def _collect_s(expr: sp.Expr) -> sp.Expr:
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


# --- responses -------------------------------------------------------------------------------

def _poly_coefficients(poly) -> np.ndarray:
    """Coefficients in s (highest power first) of a PolyElement over (s, pi), pi bound."""
    terms = poly.terms()
    if not terms:
        return np.zeros(1)
    deg = max(m[0] for m, _ in terms)
    out = np.zeros(deg + 1)
    for monom, c in terms:
        out[deg - monom[0]] += float(c) * math.pi ** monom[1]
    return out


class FrequencyResponse:
    """A rational function H(s) of one network: symbolic, in the user's parameters, numeric.

    - ``symbolic``: sympy expression in s and the element symbols (``b_{inerter}``);
    - ``expression``: the same in s and the user's parameters (the YAML ``parameters:``);
    - ``evaluate(f_hz)``: complex H(j 2 pi f), vectorised over f, with the bound numbers;
    - ``numeric_expression()``: H in s alone, numbers bound, denominator monic;
    - ``poles_hz()`` / ``zeros_hz()``: roots of the denominator / numerator divided by 2 pi,
      complex [Hz]: a lightly damped pole reads about -zeta f_n + j f_d;
    - ``resonances_hz()`` / ``antiresonances_hz()``: the frequencies of the local maxima /
      minima of |H(j 2 pi f)| over real frequency (the peaks and dips of a Bode magnitude plot;
      for an undamped network they sit at the imaginary parts of the poles / zeros);
    - ``latex()``, ``text()``, ``to_json(freqs)``, ``to_control()``, ``to_state_space()``.

    Responses combine with + - * / and numbers (the chapter 6 formulas), exactly.
    """

    def __init__(self, symbolic: Callable | tuple | None, numeric: Callable | Any | None, label: str = "H",
                 user_values: Mapping[sp.Symbol, sp.Expr] | None = None,
                 values: Mapping[sp.Symbol, float] | None = None, description: str = ""):
        self._sym_src = symbolic
        self._num_src = numeric
        self.label = label
        self.description = description
        self.user_values = dict(user_values or {})
        self.values = None if values is None else dict(values)
        self._cache: dict[str, Any] = {}

    # --- the two exact forms ---------------------------------------------------------------------
    def _sym(self):
        """(element of QQ(s, pi, symbols), that field)."""
        if "sym" not in self._cache:
            src = self._sym_src
            self._cache["sym"] = src() if callable(src) else src
        return self._cache["sym"]

    def _num(self):
        """Element of QQ(s, pi) with every element symbol bound."""
        if "num" not in self._cache:
            src = self._num_src
            if src is None:
                el, K = self._sym()
                expr = K.to_sympy(el)
                syms = expr.free_symbols - {S, sp.pi}
                missing = [s for s in syms if self.values is None or s not in self.values]
                if missing:
                    raise ParameterError(f"{self.label}: no numeric value for "
                                         f"{', '.join(sorted(str(s) for s in missing))}; bind the parameters "
                                         f"to evaluate")
                src = K_NUM.from_sympy(expr.xreplace({s: sp.Rational(self.values[s]) for s in syms}))
            elif callable(src):
                src = src()
            self._cache["num"] = src
        return self._cache["num"]

    # --- arithmetic ----------------------------------------------------------------------------------
    def _combine(self, other, op, label) -> "FrequencyResponse":
        if isinstance(other, FrequencyResponse):
            def sym():
                (a, Ka), (b, Kb) = self._sym(), other._sym()
                K = Ka.unify(Kb)
                return op(K.convert_from(a, Ka), K.convert_from(b, Kb)), K

            def num():
                return op(self._num(), other._num())
            uv = {**self.user_values, **other.user_values}
            vals = None if self.values is None or other.values is None else {**self.values, **other.values}
        else:
            c = sp.nsimplify(other) if isinstance(other, float) else sp.sympify(other)
            if c.free_symbols:
                raise TypeError("combine responses with numbers or other responses")

            def sym():
                a, Ka = self._sym()
                return op(a, Ka.from_sympy(c)), Ka

            def num():
                return op(self._num(), K_NUM.from_sympy(c))
            uv, vals = self.user_values, self.values

        def guard(f):
            def g():
                try:
                    return f()
                except ZeroDivisionError:
                    raise AnalysisError(f"{label}: division by a response that is identically zero") from None
            return g
        return FrequencyResponse(guard(sym), guard(num), label=label, user_values=uv, values=vals)

    def __add__(self, o): return self._combine(o, lambda a, b: a + b, f"({self.label} + {_lab(o)})")
    def __radd__(self, o): return self._combine(o, lambda a, b: b + a, f"({_lab(o)} + {self.label})")
    def __sub__(self, o): return self._combine(o, lambda a, b: a - b, f"({self.label} - {_lab(o)})")
    def __rsub__(self, o): return self._combine(o, lambda a, b: b - a, f"({_lab(o)} - {self.label})")
    def __mul__(self, o): return self._combine(o, lambda a, b: a * b, f"{self.label} {_lab(o)}")
    def __rmul__(self, o): return self._combine(o, lambda a, b: b * a, f"{_lab(o)} {self.label}")
    def __truediv__(self, o): return self._combine(o, lambda a, b: a / b, f"{self.label}/{_lab(o)}")
    def __rtruediv__(self, o): return self._combine(o, lambda a, b: b / a, f"{_lab(o)}/{self.label}")

    def __neg__(self) -> "FrequencyResponse":
        return self._combine(-1, lambda a, b: a * b, f"-{self.label}")

    def reciprocal(self, label: str | None = None) -> "FrequencyResponse":
        return self._combine(1, lambda a, b: b / a, label or f"1/{self.label}")

    def named(self, label: str, description: str | None = None) -> "FrequencyResponse":
        """Set the label (and description); returns self."""
        self.label = label
        if description is not None:
            self.description = description
        return self

    # --- symbolic forms ----------------------------------------------------------------------------
    @property
    def symbolic(self) -> sp.Expr:
        """H in s and the element symbols, numerator and denominator collected in s."""
        if "symbolic" not in self._cache:
            el, _ = self._sym()
            num = sp.collect(sp.expand(el.numer.as_expr()), S)
            den = sp.collect(sp.expand(el.denom.as_expr()), S)
            self._cache["symbolic"] = num if den == 1 else num / den
        return self._cache["symbolic"]

    @property
    def expression(self) -> sp.Expr:
        """H in s and the user's parameters (element symbols replaced by their expressions)."""
        if "expression" not in self._cache:
            el, K = self._sym()
            expr = K.to_sympy(el)
            subs = {k: v for k, v in self.user_values.items() if k in expr.free_symbols}
            self._cache["expression"] = _collect_s(expr.xreplace(subs) if subs else expr)
        return self._cache["expression"]

    def latex(self, form: str = "parameters") -> str:
        """LaTeX of H(s), numerator and denominator in descending powers of s; form
        'parameters' (the user's), 'elements' (element symbols) or 'numeric' (numbers bound)."""
        return format_rational(self._form(form), latex=True)

    def text(self, form: str = "parameters") -> str:
        """H(s) as sympy-parsable text in descending powers of s (forms as for latex)."""
        return format_rational(self._form(form), latex=False)

    def _form(self, form: str) -> sp.Expr:
        if form == "parameters":
            return self.expression
        if form == "elements":
            return self.symbolic
        if form == "numeric":
            return self.numeric_expression()
        raise AnalysisError(f"form '{form}' unknown; use parameters, elements or numeric")

    def __str__(self) -> str:
        return f"{self.label}(s) = {self.text()}"

    def __repr__(self) -> str:
        return f"<FrequencyResponse {self.label}: {self.description or 'H(s)'}>"

    # --- numbers ---------------------------------------------------------------------------------------
    def coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """(numerator, denominator) coefficients in s, highest power first, numbers bound,
        the denominator monic."""
        if "coeffs" not in self._cache:
            el = self._num()
            num = _poly_coefficients(el.numer)
            den = _poly_coefficients(el.denom)
            lead = den[0]
            self._cache["coeffs"] = (num / lead, den / lead)
        return self._cache["coeffs"]

    @property
    def is_zero(self) -> bool:
        return not self._num()

    def numeric_expression(self) -> sp.Expr:
        """H as a rational function of s alone, numbers bound, denominator monic."""
        num, den = self.coefficients()

        def poly(c):
            return sp.Add(*[_nice_number(float(x)) * S ** (len(c) - 1 - i) for i, x in enumerate(c) if x != 0])
        n, d = poly(num), poly(den)
        return n if d == 1 else n / d

    def evaluate_s(self, s: Any) -> np.ndarray:
        """H at complex s (scalar or array), numbers bound."""
        num, den = self.coefficients()
        s = np.asarray(s, dtype=complex)
        w0 = self._scale()
        z = s / w0      # Horner in s / w0, w0 the geometric mean of the root magnitudes
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            n = np.polyval(num * w0 ** np.arange(len(num) - 1, -1, -1.0), z)
            d = np.polyval(den * w0 ** np.arange(len(den) - 1, -1, -1.0), z)
            return n / d

    def _scale(self) -> float:
        if "scale" not in self._cache:
            num, den = self.coefficients()
            r = [abs(x) for x in np.concatenate([_roots(num), _roots(den)]) if abs(x) > 0 and np.isfinite(x)]
            self._cache["scale"] = float(np.exp(np.mean(np.log(r)))) if r else 1.0
        return self._cache["scale"]

    def evaluate(self, f_hz: Any) -> np.ndarray:
        """H(j 2 pi f) for frequencies f in Hz (scalar or array), numbers bound."""
        return self.evaluate_s(1j * TWO_PI * np.asarray(f_hz, dtype=float))

    __call__ = evaluate

    def poles_hz(self) -> np.ndarray:
        """Poles s_k / (2 pi) [Hz], complex, sorted by magnitude."""
        return _sorted(_roots(self.coefficients()[1]) / TWO_PI)

    def zeros_hz(self) -> np.ndarray:
        """Zeros s_k / (2 pi) [Hz], complex, sorted by magnitude."""
        return _sorted(_roots(self.coefficients()[0]) / TWO_PI)

    def natural_frequencies_hz(self) -> tuple[np.ndarray, np.ndarray]:
        """(f_n, zeta) of the poles in the upper half plane and on the negative real axis:
        undamped natural frequency |p| / (2 pi) [Hz] and damping ratio -Re(p) / |p|."""
        p = self.poles_hz()
        p = p[(p.imag > 0) | ((p.imag == 0) & (p.real != 0))]
        return np.abs(p), -p.real / np.abs(p)

    def default_range(self) -> tuple[float, float]:
        """A frequency range [Hz] that holds every nonzero pole and zero with a decade spare."""
        mags = [abs(x) for x in np.concatenate([self.poles_hz(), self.zeros_hz()]) if abs(x) > 1e-12]
        if not mags:
            return 1e-2, 1e2
        return min(mags) / 10.0, max(mags) * 10.0

    def _extrema(self, sign: float, f_range, points: int) -> np.ndarray:
        from scipy.optimize import minimize_scalar
        lo, hi = f_range or self.default_range()
        if not (0 < lo < hi):
            raise AnalysisError(f"frequency range must satisfy 0 < f_min < f_max, got {lo}, {hi}")
        lf = np.linspace(math.log(lo), math.log(hi), points)
        with np.errstate(divide="ignore"):
            g = sign * np.log(np.abs(self.evaluate(np.exp(lf))))

        def cost(x):
            with np.errstate(divide="ignore"):
                return -sign * float(np.log(abs(self.evaluate(math.exp(x)))))
        out = []
        for i in range(1, points - 1):
            if np.isfinite(g[i]) and g[i] > g[i - 1] and g[i] >= g[i + 1]:
                res = minimize_scalar(cost, bounds=(lf[i - 1], lf[i + 1]), method="bounded",
                                      options={"xatol": 1e-10})
                out.append(math.exp(res.x))
        return np.array(out)

    def resonances_hz(self, f_range: tuple[float, float] | None = None, points: int = 4000) -> np.ndarray:
        """Frequencies [Hz] of the local maxima of |H(j 2 pi f)| inside f_range (default:
        ``default_range()``)."""
        return self._extrema(1.0, f_range, points)

    def antiresonances_hz(self, f_range: tuple[float, float] | None = None, points: int = 4000) -> np.ndarray:
        """Frequencies [Hz] of the local minima of |H(j 2 pi f)| inside f_range."""
        return self._extrema(-1.0, f_range, points)

    # --- export ---------------------------------------------------------------------------------------
    def to_json(self, freqs_hz: Iterable[float] = (), symbolic: bool = False) -> dict:
        """{"expression": sympy-parsable text in s (numbers bound; with symbolic=True in the
        user's parameters), "values": [[f_Hz, re, im], ...]} (non-finite parts as null)."""
        freqs = [float(f) for f in freqs_hz]
        text = self.text("parameters" if symbolic else "numeric")
        vals = self.evaluate(np.array(freqs)) if freqs else np.array([], dtype=complex)
        rows = [[f, float(h.real) if np.isfinite(h.real) else None, float(h.imag) if np.isfinite(h.imag) else None]
                for f, h in zip(freqs, vals)]
        return {"expression": text, "values": rows}

    def to_control(self):
        """python-control ``TransferFunction`` in s (needs the optional extra 'control')."""
        try:
            import control
        except ImportError:
            raise AnalysisError("python-control is not installed; pip install 'regshock_net[control]'") from None
        num, den = self.coefficients()
        return control.TransferFunction(list(num), list(den))

    def to_state_space(self):
        """python-control ``StateSpace`` realisation (proper responses only)."""
        num, den = self.coefficients()
        if len(np.trim_zeros(num, "f")) > len(den):
            raise AnalysisError(f"{self.label} is improper (numerator degree above the denominator's): it "
                                f"has no state-space realisation; use to_control()")
        import control
        return control.ss(self.to_control())


def _lab(x) -> str:
    return x.label if isinstance(x, FrequencyResponse) else str(x)


def _roots(coeffs: np.ndarray) -> np.ndarray:
    c = np.trim_zeros(np.asarray(coeffs, dtype=float), "f")
    if len(c) <= 1:
        return np.zeros(0, dtype=complex)
    return np.roots(c).astype(complex)


def _sorted(x: np.ndarray) -> np.ndarray:
    return x[np.lexsort((x.imag, np.abs(x)))] if len(x) else x


# --- source equivalents --------------------------------------------------------------------------

@dataclass
class SourceEquivalent:
    """A source sub-network seen from a port (a, b), per unit waveform of its driving source.

    Named by physics: ``free_across`` (alias ``free_velocity``: the across at the open port),
    ``blocked_flow`` (alias ``blocked_force``: the flow the source drives from a to b through a
    short across the port, i.e. the force on a blocking fixture), and the internal ``mobility``
    and ``impedance`` with the source zeroed. blocked_flow = impedance * free_across (thesis
    eq 6-3).

    On the names Thevenin and Norton: in circuit usage of the force-current (mobility) analogy
    used here, the free-velocity form (an across source V_free in series with the internal
    mobility) is the Thevenin equivalent and the blocked-force form (a through source F_b in
    parallel) the Norton one. The thesis thinks force-voltage and uses the reverse words
    (section 6.2.1: "blocked force F_b in parallel with source impedance Z_s (Thevenin
    equivalent source)"). The results here are named by what they are so neither reading
    misleads.
    """
    port: tuple[str, str]
    input: str
    free_across: FrequencyResponse
    blocked_flow: FrequencyResponse
    mobility: FrequencyResponse
    impedance: FrequencyResponse

    @property
    def free_velocity(self) -> FrequencyResponse:
        return self.free_across

    @property
    def blocked_force(self) -> FrequencyResponse:
        return self.blocked_flow


def parse_mode(text: str | Mapping[str, str] | None) -> dict[str, str]:
    """'clutch=on,d1=off' -> {'clutch': 'on', 'd1': 'off'} (a mapping passes through)."""
    if text is None:
        return {}
    if isinstance(text, Mapping):
        return {str(k): str(v) for k, v in text.items()}
    out = {}
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        name, sep, state = part.partition("=")
        if not sep or not name.strip() or not state.strip():
            raise AnalysisError(f"--mode: '{part}' is not NAME=STATE (e.g. rectifier.forward=on)")
        out[name.strip()] = state.strip()
    return out


def _resolve(network, overrides):
    """(Network, env) from a Network, a Netlist or a Model."""
    from .model import Model
    from .netlist import Netlist
    from .network import Network
    if isinstance(network, Model):
        env = dict(network.env)
        for k, v in (overrides or {}).items():
            env[sp.Symbol(k)] = float(v)
        return network.network, env
    if isinstance(network, Netlist):
        network = network.network
    if not isinstance(network, Network):
        raise TypeError(f"expected a Network, Netlist or Model, got {type(network).__name__}")
    return network, network.environment(overrides)


# --- the Laplace network ---------------------------------------------------------------------------

@dataclass
class _Equations:
    """M z = r (sympy entries) and the outputs c^T z (or constants) of one drive."""
    n: int
    rows: dict          # row -> {col: expr}
    rhs: dict           # row -> expr
    forms: list         # ('lin', {col: expr}) | ('const', expr)
    symbols: set
    mode: dict

    def solve(self, K, subs: Mapping | None = None) -> list:
        """Every output as an element of field K (element symbols replaced by subs first)."""
        def conv(e):
            e = sp.sympify(e)
            if subs:
                e = e.xreplace(subs)
            return K.from_sympy(e)
        ring = K.field.ring
        R = ring.to_domain()

        def poly_row(entries):
            den = ring.one
            for v in entries.values():
                den = den.lcm(v.denom)
            return {j: v.numer * den.exquo(v.denom) for j, v in entries.items() if v}, den

        prow = []
        for i in range(self.n):
            entries = {j: conv(v) for j, v in self.rows.get(i, {}).items()}
            if i in self.rhs:
                entries[self.n] = conv(self.rhs[i])
            prow.append(poly_row(entries)[0])
        has_rhs = any(self.n in r and r[self.n] for r in prow)
        order = _order(prow, self.n)
        out, det_m = [], None
        for kind, form in self.forms:
            if kind == "const":
                out.append(conv(form))
                continue
            cform = {c: conv(v) for c, v in form.items()}
            cform = {c: v for c, v in cform.items() if v}
            if not cform or not has_rhs:
                out.append(K.zero)
                continue
            if det_m is None:
                det_m = _bareiss(prow, self.n, R, None, order)
                if not det_m:
                    raise AnalysisError("the Laplace-domain network equations are singular in this mode "
                                        f"{self.mode or ''}: part of the network is undetermined (an isolated "
                                        f"transformer port, a node fixed by nothing, or switches closed in a "
                                        f"loop such as both clutches of an MMR); pick another mode with "
                                        f"--mode NAME=off,...")
            crow, cden = poly_row(cform)
            num = _bareiss(prow, self.n, R, crow, order)
            out.append(K.field.new(-num, det_m * cden) if num else K.zero)
        return out


def _order(rows: list[dict], n: int) -> list[int]:
    """A symmetric elimination order: unknowns with the fewest couplings first (a static
    minimum-degree order, which keeps the fraction-free elimination small)."""
    deg = [set() for _ in range(n)]
    for i in range(n):
        for j in rows[i]:
            if j < n and j != i:
                deg[i].add(j)
                deg[j].add(i)
    return sorted(range(n), key=lambda i: (len(deg[i]), i))


def _bareiss(rows: list[dict], n: int, R, bordered: dict | None, order: list[int] | None = None):
    """det M (bordered None) or det [[M, r], [c, 0]] with r = column n of rows and c =
    bordered, fraction-free (Bareiss) over the polynomial ring R. `order` permutes rows and
    columns of M alike, which leaves both determinants unchanged."""
    order = order if order is not None else list(range(n))
    pos = {old: new for new, old in enumerate(order)}
    pos[n] = n
    m = n if bordered is None else n + 1
    a = [[R.zero] * m for _ in range(m)]
    for i in range(n):
        for j, v in rows[i].items():
            if j < n or bordered is not None:
                a[pos[i]][pos[j]] = v
    if bordered is not None:
        for j, v in bordered.items():
            a[n][pos[j]] = v
    return ddm_idet(a, R)


class FrequencyAnalysis:
    """The Laplace-domain equations of one mode of a network (or of a subset of its elements).

    network: a ``Network``, ``Netlist`` or ``Model``; mode: {switch: state} or 'NAME=STATE,...'
    (default: every switch in its first mode, i.e. on); overrides: parameter values;
    elements: keep only these elements (primitive element names, or macro names for all their
    members), e.g. a source sub-network on its own; omit: leave these elements out (their
    branches removed, i.e. opened), e.g. the model without its inerter.
    """

    def __init__(self, network, mode: Mapping[str, str] | str | None = None,
                 overrides: Mapping[str, float] | None = None, *, elements: Iterable[str] | str | None = None,
                 omit: Iterable[str] | str | None = None):
        self.network, self.env = _resolve(network, overrides)
        net = self.network
        flat, self.macros = net.flat_elements(self.env), net.macro_members(self.env)
        self.all_elements = flat
        try:
            self.values: dict[sp.Symbol, float] | None = {
                el.symbol(p): v for el in flat for p, v in el.validate(self.env).items()}
        except ParameterError:
            self.values = None
        self.user_values = {el.symbol(p): el.values[p] for el in flat for p in el.values}
        keep = set(self.expand_names(elements)) if elements is not None else {e.name for e in flat}
        drop = set(self.expand_names(omit)) if omit is not None else set()
        self.elements: list[Element] = [e for e in flat if e.name in keep and e.name not in drop]
        if not self.elements:
            raise AnalysisError("no elements left to analyse (check the element selection)")
        self.mode = self._mode(parse_mode(mode))
        self.branches: list[Branch] = []
        self.couplings: list[Coupling] = []
        for el in self.elements:
            numeric = None
            if self.values is not None:
                numeric = {p: self.values[el.symbol(p)] for p in el.values}
            b, c = el.branches(self.mode.get(el.name), numeric)
            self.branches += b
            self.couplings += c
        self.by_name = {b.name: b for b in self.branches}
        seen: dict[str, None] = {}
        for b in self.branches:
            for n in (b.a, b.b):
                if n != GROUND:
                    seen.setdefault(n, None)
        self.nodes = list(seen)
        self.channels: dict[str, str] = {}
        for el in self.elements:
            for ch in el.inputs():
                self.channels[ch] = el.name
        self._subs = None if self.values is None else {k: sp.Rational(v) for k, v in self.values.items()}

    # --- naming -----------------------------------------------------------------------------------
    def expand_names(self, names: Iterable[str] | str) -> list[str]:
        """Primitive element names of element or macro names (AnalysisError for unknown ones)."""
        if isinstance(names, str):
            names = [n.strip() for n in names.split(",") if n.strip()]
        flat = [e.name for e in self.all_elements]
        macros = self.macros
        out: list[str] = []
        for n in names:
            if n in macros:
                out += macros[n]
            elif n in flat:
                out.append(n)
            else:
                raise AnalysisError(f"no element or macro named '{n}'; elements: {', '.join(flat)}")
        return out

    def _mode(self, mode: dict[str, str]) -> dict[str, str]:
        switches = {e.name: e for e in self.all_elements if e.switching}
        out = {}
        for name, state in mode.items():
            if name not in switches:
                known = ", ".join(sorted(switches)) or "none (the network has no switches)"
                raise AnalysisError(f"--mode: '{name}' is not a switching element; switches: {known}")
            if state not in switches[name].modes():
                raise AnalysisError(f"--mode: switch '{name}' has no state '{state}'; use "
                                    f"{' or '.join(switches[name].modes())}")
            out[name] = state
        for name, el in switches.items():
            out.setdefault(name, el.modes()[0])
        return out

    def sources(self) -> list[str]:
        """Names of the elements whose waveform can drive a transfer function."""
        return sorted(set(self.channels.values()))

    # --- responses ------------------------------------------------------------------------------
    def mobility(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point mobility Y = (x_a - x_b) / F at port (a, b): unit flow F injected at a
        and taken out at b, every source zeroed."""
        a, b = self._port(port)
        eqs = self._equations(inject={a: 1, b: -1}, outputs=[("across", a, b)])
        return self._response(eqs, 0, f"Y_{{{a},{b}}}", f"mobility at ({a}, {b})")

    def impedance(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point impedance Z = F / (x_a - x_b) at port (a, b): the flow F that a unit
        across imposed between a and b drives into a, every source zeroed."""
        a, b = self._port(port)
        drv = Branch(_PORT_DRIVE, _PORT_DRIVE, a, b, Kind.ACROSS_SOURCE, signal=Signal(_PORT_DRIVE))
        try:
            eqs = self._equations(extra=[drv], drive=_PORT_DRIVE, outputs=[("flow", _PORT_DRIVE)], sign=-1)
        except AnalysisError as exc:
            if "loop of across sources" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) is shorted by an across source (a zeroed source is a "
                                    f"short): its impedance is infinite and its mobility 0") from None
            raise
        return self._response(eqs, 0, f"Z_{{{a},{b}}}", f"impedance at ({a}, {b})")

    def transfer(self, input: str, output: str) -> FrequencyResponse:
        """H = Q(s) / W(s) from source `input`'s waveform W to quantity `output` ('NODE',
        'NODE.x', 'BRANCH.flow', 'BRANCH.across'), every other source zeroed."""
        ch = self._input(input)
        eqs = self._equations(drive=ch, outputs=[self._quantity(output)])
        return self._response(eqs, 0, f"H_{{{output}/{input}}}", f"transfer {input} -> {output}")

    def source_equivalent(self, port: Sequence[str] | str, input: str | None = None) -> SourceEquivalent:
        """Free across (free velocity), blocked flow (blocked force) and internal mobility and
        impedance of this network seen from `port`, per unit waveform of source `input`
        (default: the only source)."""
        a, b = self._port(port)
        if input is None:
            srcs = self.sources()
            if len(srcs) != 1:
                raise AnalysisError(f"source equivalent at ({a}, {b}): name the driving source "
                                    f"(sources: {', '.join(srcs) or 'none'})")
            input = srcs[0]
        ch = self._input(input)
        free = self._equations(drive=ch, outputs=[("across", a, b)])
        short = Branch(_SHORT, _SHORT, a, b, Kind.ACROSS_SOURCE, signal=Signal(_SHORT))
        try:
            blocked = self._equations(extra=[short], drive=ch, outputs=[("flow", _SHORT)])
        except AnalysisError as exc:
            if "loop of across sources" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) has an across source across it; it cannot be "
                                    f"blocked") from None
            raise
        return SourceEquivalent(
            (a, b), input,
            self._response(free, 0, "V_{free}", f"free across at ({a}, {b}) per unit {input}"),
            self._response(blocked, 0, "F_{b}", f"blocked flow at ({a}, {b}) per unit {input}"),
            self.mobility((a, b)), self.impedance((a, b)))

    # --- internals ---------------------------------------------------------------------------------
    def _port(self, port) -> tuple[str, str]:
        parts = [p.strip() for p in port.split(",")] if isinstance(port, str) else [str(p) for p in (port or ())]
        if len(parts) == 1:
            parts.append(GROUND)
        if len(parts) != 2 or not all(parts):
            raise AnalysisError(f"a port is two nodes A,B (B defaults to ground); got '{port}'")
        a, b = parts
        for n in (a, b):
            if n != GROUND and n not in self.nodes:
                raise AnalysisError(f"port ({a}, {b}): no node '{n}' in the network; nodes: "
                                    f"{', '.join(self.nodes)}, ground")
        if a == b:
            raise AnalysisError(f"port ({a}, {b}) joins a node to itself")
        return a, b

    def _input(self, input: str) -> str:
        if input in self.channels:
            return input
        known = ", ".join(self.sources()) or "none"
        raise AnalysisError(f"--input: '{input}' is not a source of this network; sources: {known}")

    def _quantity(self, name: str) -> tuple:
        if name == GROUND or name in self.nodes:
            return ("node", name)
        base, _, what = name.rpartition(".")
        if what == "x" and (base in self.nodes or base == GROUND):
            return ("disp", base)
        if base in self.by_name and what in ("flow", "across"):
            b = self.by_name[base]
            return ("flow", base) if what == "flow" else ("across", b.a, b.b)
        if base and what in ("power", "stored"):
            raise AnalysisError(f"--output: '{name}' is quadratic in the network variables, not a transfer "
                                f"function; ask for {base}.flow or {base}.across")
        if base in {e.name for e in self.elements} and what in ("flow", "across"):
            ports = [b.name for b in self.branches if b.element == base]
            raise AnalysisError(f"--output: '{base}' has several branches; name one: "
                                f"{', '.join(p + '.' + what for p in ports)}")
        raise AnalysisError(f"--output: no quantity '{name}'; use NODE, NODE.x, ELEMENT.flow or "
                            f"ELEMENT.across (nodes: {', '.join(self.nodes)})")

    def _response(self, eqs: _Equations, i: int, label: str, description: str) -> FrequencyResponse:
        subs = self._subs

        def sym():
            K = _field(eqs.symbols)
            return eqs.solve(K)[i], K

        def num():
            if subs is None:
                missing = sorted(str(s) for s in eqs.symbols)
                raise ParameterError(f"{label}: the network's parameters are not all bound ({', '.join(missing)}); "
                                     f"set them to evaluate")
            return eqs.solve(K_NUM, subs)[i]
        return FrequencyResponse(sym, num, label=label, user_values=self.user_values, values=self.values,
                                 description=description)

    def _equations(self, *, inject: Mapping[str, Any] | None = None, extra: Sequence[Branch] = (),
                   drive: str | None = None, outputs: Sequence[tuple], sign: int = 1) -> _Equations:
        """Modified-nodal Laplace equations for one drive, and the output forms."""
        branches = list(self.branches) + list(extra)
        by_name = {b.name: b for b in branches}
        nodes = list(self.nodes)
        syms: set = set()
        for b in branches:
            for x in (b.coef, b.signal.scale if b.signal else None):
                if x is not None:
                    syms |= sp.sympify(x).free_symbols
        for c in self.couplings:
            syms |= sp.sympify(c.ratio).free_symbols
        syms -= {S, sp.pi}

        for b in branches:
            if b.a == b.b:
                raise AnalysisError(f"element '{b.element}' has both terminals on node '{b.a}'")
        # floating groups: node levels that nothing but through sources ties to ground
        g = nx.Graph()
        g.add_nodes_from(nodes + [GROUND])
        for b in branches:
            if b.kind is not Kind.FLOW_SOURCE:
                g.add_edge(b.a, b.b)
        group_of: dict[str, int] = {}
        groups: list[list[str]] = []
        for comp in nx.connected_components(g):
            if GROUND not in comp:
                groups.append(sorted(comp, key=nodes.index))
                for n in comp:
                    group_of[n] = len(groups) - 1
        # loops of across sources (a zeroed one is a short) leave their flows undetermined
        sg = nx.Graph()
        for b in branches:
            if b.kind is Kind.ACROSS_SOURCE:
                if sg.has_node(b.a) and sg.has_node(b.b) and nx.has_path(sg, b.a, b.b):
                    raise AnalysisError(f"loop of across sources through '{b.element}' (zeroed sources are "
                                        f"shorts): the flows in it are undetermined")
                sg.add_edge(b.a, b.b)

        def source_value(b: Branch):
            if drive is not None and b.signal is not None and b.signal.channel == drive:
                return sp.sympify(b.signal.scale) * S ** b.signal.order
            return sp.Integer(0)

        inj = {n: sp.sympify(v) for n, v in (inject or {}).items() if n != GROUND}
        net = [sp.Integer(0)] * len(groups)
        for n, v in inj.items():
            if n in group_of:
                net[group_of[n]] += v
        for b in branches:
            if b.kind is Kind.FLOW_SOURCE:
                val = source_value(b)          # the flow a -> b through the source is -val
                if b.a in group_of:
                    net[group_of[b.a]] += val
                if b.b in group_of:
                    net[group_of[b.b]] -= val
        for gi, v in enumerate(net):
            if sp.simplify(v) != 0:
                raise AnalysisError(f"node(s) {', '.join(groups[gi])} are joined to the rest only through "
                                    f"through sources or the port, so the driven flow has nowhere to go "
                                    f"(the response is infinite)")

        idx = {("e", n): i for i, n in enumerate(nodes)}
        flow_branches = [b for b in branches if b.kind is Kind.ACROSS_SOURCE or b.kind is None]
        for b in flow_branches:
            idx[("f", b.name)] = len(idx)
        rows: dict[int, dict[int, Any]] = {}
        rhs: dict[int, Any] = {}
        pinned = {grp[0] for grp in groups}

        def add(r, c, v):
            d = rows.setdefault(r, {})
            d[c] = d.get(c, 0) + v

        def addrhs(r, v):
            rhs[r] = rhs.get(r, 0) + v

        def kcl(n):
            return None if n == GROUND or n in pinned else idx[("e", n)]

        admittance = {}
        for b in branches:
            if b.kind is Kind.ACROSS_STORE:
                admittance[b.name] = sp.sympify(b.coef) * S
            elif b.kind is Kind.FLOW_STORE:
                admittance[b.name] = 1 / (sp.sympify(b.coef) * S)
            elif b.kind is Kind.CONDUCTANCE:
                admittance[b.name] = sp.sympify(b.coef)
        for b in branches:
            if b.name in admittance:
                y = admittance[b.name]
                for n, sn in ((b.a, 1), (b.b, -1)):
                    r = kcl(n)
                    if r is None:
                        continue
                    for m, sm in ((b.a, 1), (b.b, -1)):
                        if m != GROUND:
                            add(r, idx[("e", m)], sn * sm * y)
            elif b.kind is Kind.FLOW_SOURCE:
                val = source_value(b)
                if val != 0:
                    for n, sn in ((b.a, 1), (b.b, -1)):
                        r = kcl(n)
                        if r is not None:
                            addrhs(r, sn * val)
            else:
                col = idx[("f", b.name)]
                for n, sn in ((b.a, 1), (b.b, -1)):
                    r = kcl(n)
                    if r is not None:
                        add(r, col, sn)
        for n, v in inj.items():
            r = kcl(n)
            if r is not None:
                addrhs(r, v)
        for n in pinned:
            add(idx[("e", n)], idx[("e", n)], 1)

        def across_row(r, a, b, coef):
            if a != GROUND:
                add(r, idx[("e", a)], coef)
            if b != GROUND:
                add(r, idx[("e", b)], -coef)

        for b in flow_branches:
            if b.kind is Kind.ACROSS_SOURCE:
                r = idx[("f", b.name)]
                across_row(r, b.a, b.b, 1)
                val = source_value(b)
                if val != 0:
                    addrhs(r, val)
        coupled = set()
        for c in self.couplings:
            p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
            if p1 is None or p2 is None:
                continue
            n_ratio = sp.sympify(c.ratio)
            r1, r2 = idx[("f", p1.name)], idx[("f", p2.name)]
            across_row(r1, p2.a, p2.b, 1)           # u2 - n u1 = 0
            across_row(r1, p1.a, p1.b, -n_ratio)
            add(r2, r1, 1)                          # f1 + n f2 = 0
            add(r2, r2, n_ratio)
            coupled |= {p1.name, p2.name}
        for b in flow_branches:
            if b.kind is None and b.name not in coupled:
                raise AnalysisError(f"branch '{b.name}' of '{b.element}' has no law in this analysis (an "
                                    f"uncoupled port)")

        forms = []
        for out in outputs:
            form: dict[int, Any] = {}

            def acc(col, v):
                form[col] = form.get(col, 0) + sign * v
            kind = out[0]
            if kind in ("node", "disp"):
                n = out[1]
                if n in group_of:
                    raise AnalysisError(f"node '{n}' floats in this mode (nothing fixes its level); ask for an "
                                        f"across difference instead")
                if n != GROUND:
                    acc(idx[("e", n)], 1 if kind == "node" else 1 / S)
            elif kind == "across":
                _, a, b = out
                if group_of.get(a, -1) != group_of.get(b, -1):
                    raise AnalysisError(f"the across between '{a}' and '{b}' is undetermined: one of them floats "
                                        f"in this mode")
                if a != GROUND:
                    acc(idx[("e", a)], 1)
                if b != GROUND:
                    acc(idx[("e", b)], -1)
            elif kind == "flow":
                br = by_name[out[1]]
                if br.name in admittance:
                    y = admittance[br.name]
                    if br.a != GROUND:
                        acc(idx[("e", br.a)], y)
                    if br.b != GROUND:
                        acc(idx[("e", br.b)], -y)
                elif br.kind is Kind.FLOW_SOURCE:
                    forms.append(("const", -sign * source_value(br)))
                    continue
                else:
                    acc(idx[("f", br.name)], 1)
            forms.append(("lin", form))
        return _Equations(len(idx), rows, rhs, forms, syms, dict(self.mode))


# --- convenience functions -------------------------------------------------------------------------

def impedance(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point impedance Z(s) at port (a, b) with every source zeroed (module doc)."""
    return FrequencyAnalysis(network, mode, overrides, **kw).impedance(port)


def mobility(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point mobility Y(s) = (x_a - x_b) / F at port (a, b), every source zeroed."""
    return FrequencyAnalysis(network, mode, overrides, **kw).mobility(port)


def transfer(network, input: str, output: str, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Transfer function from source `input`'s waveform to quantity `output`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).transfer(input, output)


def source_equivalent(network, port, input: str | None = None, mode=None, overrides=None,
                      **kw) -> SourceEquivalent:
    """Free velocity, blocked force and internal mobility / impedance of `network` (or of its
    `elements=` subset) seen from `port`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).source_equivalent(port, input)
