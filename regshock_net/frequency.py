"""Frequency domain: symbolic impedance, mobility and transfer functions of one mode.

The Laplace-domain network equations are written straight from the branches of a mode (never
by inverting sI - A of the state equations), in modified-nodal form:

* unknowns: every node potential X_n(s) and the flow of every branch that has no admittance
  (across sources, the ports of ideal transformers);
* admittances: ACROSS_STORE f = coef s u (inerter, mass, capacitor), FLOW_STORE
  f = u / (coef s) (spring k/s, inductor 1/(L s)), CONDUCTANCE f = coef u (damper c, 1/R);
* sources: the driving source keeps its waveform W(s) (times its scale and s^order: a
  displacement source imposes the velocity s W(s)); every other source is zeroed, across
  sources (velocity, angular velocity, displacement, voltage) becoming shorts (u = 0) and
  through sources (force, torque, current) opens (f = 0), as DESIGN section 8 says;
* couplings (lead screw, gear, machines) as ideal transformers u2 = n u1, f1 = -n f2;
* KCL at every node: the flows leaving it sum to the flow injected there.

The system is solved exactly and sparsely with sympy's ``DomainMatrix`` over the field
QQ(s, pi, element symbols), so every result is a rational function in lowest terms with small
coefficients. ``FrequencyResponse.symbolic`` is that function in the element symbols
(``k_{tyre}``), ``.expression`` the same with each element symbol replaced by the user's
expression (the YAML parameters), and ``.evaluate`` the function with the bound numbers,
vectorised over frequency.

Conventions (DESIGN section 2, force-current analogy): a port (a, b) has across
u = x_a - x_b; the driving-point *mobility* is Y = u / F with a unit flow F injected into a
and taken out at b, every source zeroed; the *impedance* is Z = F / u with a unit across
imposed between a and b (so Z = 1 / Y, but each is computed directly and stays finite where
the other is infinite).

Quantities use the DESIGN names: ``NODE`` (its across), ``NODE.x`` (its displacement, the
across divided by s), ``BRANCH.flow``, ``BRANCH.across`` where BRANCH is an element name or,
for a two-port, ``ELEMENT.port1`` / ``ELEMENT.port2``.

Frequencies are in Hz throughout the public API; s = j 2 pi f on the imaginary axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import networkx as nx
import numpy as np
import sympy as sp
from sympy.polys.matrices import DomainMatrix

from .elements import GROUND, Branch, Coupling, Element, Kind, Signal
from .errors import AnalysisError, ParameterError, RegshockError

__all__ = ["S", "FrequencyResponse", "FrequencyAnalysis", "SourceEquivalent", "impedance", "mobility",
           "transfer", "source_equivalent", "parse_mode", "TWO_PI"]

S = sp.Symbol("s")
TWO_PI = 2.0 * math.pi
_PORT_DRIVE = "__port_drive__"      # channel of the across driver added for an impedance
_SHORT = "__port_short__"            # name of the short added for a blocked flow


# --- polynomials and rational functions -------------------------------------------------------

def _field(symbols: Iterable[sp.Symbol]):
    syms = sorted(set(symbols) - {S, sp.pi}, key=str)
    return sp.QQ.frac_field(S, sp.pi, *syms), syms


def _nice_number(c: float) -> sp.Expr:
    if math.isfinite(c) and c == round(c) and abs(c) < 1e15:
        return sp.Integer(int(round(c)))
    return sp.Float(c)


def _collect_s(expr: sp.Expr) -> sp.Expr:
    """A rational function of s written as collected numerator over collected denominator."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    num = sp.collect(sp.expand(num), S)
    den = sp.collect(sp.expand(den), S)
    if den == 1:
        return num
    return num / den


def _poly_coefficients(poly, values: Sequence[float]) -> np.ndarray:
    """Coefficients in s (highest power first) of a PolyElement over gens (s, pi, syms...)."""
    terms = poly.terms()
    if not terms:
        return np.zeros(1)
    deg = max(m[0] for m, _ in terms)
    out = np.zeros(deg + 1)
    vals = np.asarray(values, dtype=float)
    for monom, c in terms:
        term = float(c)
        for e, v in zip(monom[1:], vals):
            if e:
                term *= v ** e
        out[deg - monom[0]] += term
    return out


class FrequencyResponse:
    """A rational function H(s) of one network: symbolic, in the user's parameters, numeric.

    - ``symbolic``: sympy expression in s and the element symbols (``b_{inerter}``);
    - ``expression``: the same in s and the user's parameters (YAML ``parameters:``);
    - ``evaluate(f_hz)``: complex values at s = j 2 pi f, vectorised over f (bound numbers);
    - ``poles_hz()`` / ``zeros_hz()``: roots of the denominator / numerator divided by 2 pi,
      complex, so a lightly damped pole reads about (-zeta f_n + j f_d) with f_d its damped
      natural frequency in Hz;
    - ``resonances_hz()`` / ``antiresonances_hz()``: the frequencies of the local maxima /
      minima of |H(j 2 pi f)| over real frequency (the peaks and dips a Bode plot shows; for an
      undamped network they sit on the imaginary parts of the poles / zeros);
    - ``latex()``, ``to_json(freqs)``, ``to_control()``.

    Responses combine with + - * / (common symbols merged), as the chapter 6 formulas need.
    """

    def __init__(self, field_element, gens_field, label: str = "H",
                 user_values: Mapping[sp.Symbol, sp.Expr] | None = None,
                 values: Mapping[sp.Symbol, float] | None = None,
                 user_parameters: Mapping[sp.Symbol, float] | None = None, description: str = ""):
        self._el = field_element
        self._K = gens_field
        self.label = label
        self.description = description
        self.user_values = dict(user_values or {})
        self.values = None if values is None else dict(values)
        self.user_parameters = dict(user_parameters or {})
        self._cache: dict[str, Any] = {}

    # --- construction helpers ----------------------------------------------------------------
    @classmethod
    def from_expr(cls, expr: sp.Expr, like: "FrequencyResponse | None" = None, label: str = "H",
                  **kw) -> "FrequencyResponse":
        K, _ = _field(sp.sympify(expr).free_symbols)
        if like is not None:
            kw.setdefault("user_values", like.user_values)
            kw.setdefault("values", like.values)
            kw.setdefault("user_parameters", like.user_parameters)
        return cls(K.from_sympy(sp.sympify(expr)), K, label=label, **kw)

    def _combine(self, other, op, label) -> "FrequencyResponse":
        if isinstance(other, FrequencyResponse):
            syms = set(self._K.symbols) | set(other._K.symbols)
            K, _ = _field(syms)
            a = K.from_sympy(self._K.to_sympy(self._el))
            b = K.from_sympy(other._K.to_sympy(other._el))
            uv = {**self.user_values, **other.user_values}
            if self.values is None or other.values is None:
                vals = None
            else:
                vals = {**self.values, **other.values}
            up = {**self.user_parameters, **other.user_parameters}
        else:
            K = self._K
            a = self._el
            b = K.from_sympy(sp.sympify(other))
            uv, vals, up = self.user_values, self.values, self.user_parameters
        try:
            el = op(a, b)
        except ZeroDivisionError:
            raise AnalysisError(f"{label}: division by a response that is identically zero") from None
        return FrequencyResponse(el, K, label=label, user_values=uv, values=vals, user_parameters=up)

    def __add__(self, other): return self._combine(other, lambda a, b: a + b, f"({self.label} + {_lab(other)})")
    def __radd__(self, other): return self._combine(other, lambda a, b: b + a, f"({_lab(other)} + {self.label})")
    def __sub__(self, other): return self._combine(other, lambda a, b: a - b, f"({self.label} - {_lab(other)})")
    def __rsub__(self, other): return self._combine(other, lambda a, b: b - a, f"({_lab(other)} - {self.label})")
    def __mul__(self, other): return self._combine(other, lambda a, b: a * b, f"{self.label}*{_lab(other)}")
    def __rmul__(self, other): return self._combine(other, lambda a, b: b * a, f"{_lab(other)}*{self.label}")
    def __truediv__(self, other): return self._combine(other, lambda a, b: a / b, f"{self.label}/{_lab(other)}")
    def __rtruediv__(self, other): return self._combine(other, lambda a, b: b / a, f"{_lab(other)}/{self.label}")

    def __neg__(self):
        return FrequencyResponse(-self._el, self._K, label=f"-{self.label}", user_values=self.user_values,
                                 values=self.values, user_parameters=self.user_parameters)

    def reciprocal(self, label: str | None = None) -> "FrequencyResponse":
        if not self._el:
            raise AnalysisError(f"{self.label} is identically zero; its reciprocal is infinite")
        return FrequencyResponse(1 / self._el, self._K, label=label or f"1/{self.label}",
                                 user_values=self.user_values, values=self.values,
                                 user_parameters=self.user_parameters)

    def relabel(self, label: str, description: str | None = None) -> "FrequencyResponse":
        self.label = label
        if description is not None:
            self.description = description
        return self

    # --- symbolic forms ------------------------------------------------------------------------
    @property
    def is_zero(self) -> bool:
        return not self._el

    @property
    def symbolic(self) -> sp.Expr:
        """H in s and the element symbols, numerator and denominator collected in s."""
        if "symbolic" not in self._cache:
            num = self._el.numer.as_expr()
            den = self._el.denom.as_expr()
            num = sp.collect(sp.expand(num), S)
            den = sp.collect(sp.expand(den), S)
            self._cache["symbolic"] = num if den == 1 else num / den
        return self._cache["symbolic"]

    @property
    def expression(self) -> sp.Expr:
        """H in s and the user's parameters (element symbols replaced by their expressions)."""
        if "expression" not in self._cache:
            expr = self._K.to_sympy(self._el)
            subs = {k: v for k, v in self.user_values.items() if k in expr.free_symbols}
            expr = expr.xreplace(subs) if subs else expr
            self._cache["expression"] = _collect_s(expr)
        return self._cache["expression"]

    @property
    def numerator(self) -> sp.Expr:
        return sp.fraction(self.expression)[0]

    @property
    def denominator(self) -> sp.Expr:
        return sp.fraction(self.expression)[1]

    def latex(self, form: str = "parameters") -> str:
        """LaTeX of H(s): form 'parameters' (the user's), 'elements' (element symbols) or
        'numeric' (numbers bound)."""
        expr = {"parameters": lambda: self.expression, "elements": lambda: self.symbolic,
                "numeric": lambda: self.numeric_expression()}.get(form)
        if expr is None:
            raise AnalysisError(f"latex form '{form}' unknown; use parameters, elements or numeric")
        return sp.latex(expr())

    def __str__(self) -> str:
        return f"{self.label}(s) = {self.expression}"

    def __repr__(self) -> str:
        return f"FrequencyResponse({self.label}: {self.expression})"

    # --- numbers ---------------------------------------------------------------------------------
    def _bound_values(self) -> list[float]:
        syms = list(self._K.symbols[2:])
        if self.values is None:
            missing = ", ".join(sorted(str(s) for s in syms))
            raise ParameterError(f"{self.label}: no numeric values are bound for {missing}; bind the "
                                 f"parameters (set them in the network or netlist) to evaluate")
        missing = [s for s in syms if s not in self.values]
        if missing:
            raise ParameterError(f"{self.label}: no numeric value for {', '.join(str(s) for s in missing)}")
        return [math.pi] + [float(self.values[s]) for s in syms]

    def coefficients(self, normalise: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """(numerator, denominator) coefficients in s, highest power first, numbers bound;
        with normalise, scaled so that the denominator's leading coefficient is 1."""
        if "coeffs" not in self._cache:
            vals = self._bound_values()
            self._cache["coeffs"] = (_poly_coefficients(self._el.numer, vals),
                                     _poly_coefficients(self._el.denom, vals))
        num, den = self._cache["coeffs"]
        if normalise and den[0] not in (0.0, 1.0):
            return num / den[0], den / den[0]
        return num, den

    def numeric_expression(self) -> sp.Expr:
        """H as a rational function of s alone, numbers bound (sympy-parsable with str())."""
        num, den = self.coefficients(normalise=False)
        n = sum(_nice_number(float(c)) * S ** (len(num) - 1 - i) for i, c in enumerate(num) if c != 0)
        d = sum(_nice_number(float(c)) * S ** (len(den) - 1 - i) for i, c in enumerate(den) if c != 0)
        n, d = sp.sympify(n), sp.sympify(d)
        return n if d == 1 else n / d

    def evaluate_s(self, s: Any) -> np.ndarray:
        """H at complex s (array), numbers bound."""
        num, den = self.coefficients()
        s = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            # Horner in the scaled variable s/w0 keeps the sums well conditioned
            w0 = self._scale()
            z = s / w0
            n = np.polyval(num * w0 ** np.arange(len(num) - 1, -1, -1), z)
            d = np.polyval(den * w0 ** np.arange(len(den) - 1, -1, -1), z)
            return n / d

    def _scale(self) -> float:
        if "scale" not in self._cache:
            num, den = self.coefficients()
            r = [abs(x) for x in np.concatenate([_roots(num), _roots(den)]) if abs(x) > 0 and np.isfinite(x)]
            self._cache["scale"] = float(np.exp(np.mean(np.log(r)))) if r else 1.0
        return self._cache["scale"]

    def evaluate(self, f_hz: Any) -> np.ndarray:
        """H(j 2 pi f) for frequencies f in Hz (scalar or array), numbers bound."""
        f = np.asarray(f_hz, dtype=float)
        return self.evaluate_s(1j * TWO_PI * f)

    __call__ = evaluate

    def poles_hz(self) -> np.ndarray:
        """Poles s_k / (2 pi) [Hz], complex, sorted by magnitude."""
        return _sorted(_roots(self.coefficients()[1]) / TWO_PI)

    def zeros_hz(self) -> np.ndarray:
        """Zeros s_k / (2 pi) [Hz], complex, sorted by magnitude."""
        return _sorted(_roots(self.coefficients()[0]) / TWO_PI)

    def default_range(self) -> tuple[float, float]:
        """A frequency range [Hz] that holds every pole and zero with a decade to spare."""
        mags = [abs(x) for x in np.concatenate([self.poles_hz(), self.zeros_hz()]) if abs(x) > 1e-12]
        if not mags:
            return 1e-2, 1e2
        return min(mags) / 10.0, max(mags) * 10.0

    def _extrema(self, sign: float, f_range: tuple[float, float] | None, points: int) -> np.ndarray:
        from scipy.optimize import minimize_scalar
        lo, hi = f_range or self.default_range()
        if not (0 < lo < hi):
            raise AnalysisError(f"frequency range must satisfy 0 < f_min < f_max, got {lo}, {hi}")
        lf = np.linspace(math.log(lo), math.log(hi), points)
        mag = np.abs(self.evaluate(np.exp(lf)))
        with np.errstate(divide="ignore"):
            g = sign * np.log(mag)
        out = []
        for i in range(1, points - 1):
            if g[i] > g[i - 1] and g[i] >= g[i + 1] and np.isfinite(g[i]):
                res = minimize_scalar(lambda x: -sign * float(np.log(abs(self.evaluate(math.exp(x))))),
                                      bounds=(lf[i - 1], lf[i + 1]), method="bounded",
                                      options={"xatol": 1e-12})
                out.append(math.exp(res.x))
        return np.array(out)

    def resonances_hz(self, f_range: tuple[float, float] | None = None, points: int = 4000) -> np.ndarray:
        """Frequencies [Hz] of the local maxima of |H(j 2 pi f)| inside f_range (default: a
        decade beyond the poles and zeros)."""
        return self._extrema(1.0, f_range, points)

    def antiresonances_hz(self, f_range: tuple[float, float] | None = None, points: int = 4000) -> np.ndarray:
        """Frequencies [Hz] of the local minima of |H(j 2 pi f)| inside f_range."""
        return self._extrema(-1.0, f_range, points)

    # --- export ------------------------------------------------------------------------------------
    def to_json(self, freqs_hz: Iterable[float] = (), symbolic: bool = False) -> dict:
        """{"expression": str (sympy-parsable, in s; numbers bound unless symbolic=True, then in
        the user's parameters), "values": [[f_Hz, re, im], ...]} (non-finite values as null)."""
        freqs = [float(f) for f in freqs_hz]
        expr = self.expression if symbolic else self.numeric_expression()
        vals = self.evaluate(np.array(freqs)) if freqs else np.array([], dtype=complex)
        rows = []
        for f, h in zip(freqs, vals):
            rows.append([f, float(h.real) if np.isfinite(h.real) else None,
                         float(h.imag) if np.isfinite(h.imag) else None])
        return {"expression": str(expr), "values": rows}

    def to_control(self):
        """python-control ``TransferFunction`` (needs the optional extra 'control')."""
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
            raise AnalysisError(f"{self.label} is improper (numerator degree above denominator); it has "
                                f"no state-space realisation; use to_control() for the transfer function")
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


# --- the Laplace network --------------------------------------------------------------------------

@dataclass
class SourceEquivalent:
    """A source sub-network seen from a port (a, b), per unit waveform of its driving source.

    Named by physics, not by Thevenin/Norton: ``free_across`` (the free velocity: the across at
    the open port), ``blocked_flow`` (the blocked force: the flow the source drives from a to b
    through a short across the port) and the internal ``mobility`` / ``impedance`` with the
    source zeroed. They obey blocked_flow = impedance * free_across (thesis eq 6-3).

    The words Thevenin/Norton are avoided on purpose: in circuit usage of the force-current
    analogy the free-velocity form (an across source in series with the internal mobility) is
    the Thevenin equivalent and the blocked-force form (a through source in parallel) the Norton
    one; the thesis, thinking force-voltage, uses the reverse (section 6.2.1 calls the blocked
    force in parallel with Z_s "Thevenin").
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


class FrequencyAnalysis:
    """The Laplace-domain equations of one mode of a network (or of a subset of its elements).

    network: a ``Network``, ``Netlist`` or ``Model``; mode: {switch: state} or 'NAME=STATE,...'
    (default: every switch in its first mode, i.e. on); overrides: parameter values;
    elements: keep only these elements (names of primitive elements or of macros, whose members
    are taken), e.g. to look at a source sub-network alone; omit: leave these elements out
    (open them: remove their branches), e.g. a model without its inerter.
    """

    def __init__(self, network, mode: Mapping[str, str] | str | None = None,
                 overrides: Mapping[str, float] | None = None, *, elements: Iterable[str] | None = None,
                 omit: Iterable[str] | None = None):
        self.network, self.env = _resolve(network, overrides)
        net = self.network
        flat = net.flat_elements()
        try:
            self.values: dict[sp.Symbol, float] | None = net.element_values(self.env)
        except ParameterError:
            self.values = None
        self.user_values = net.symbolic_values()
        self.user_parameters = dict(self.env)
        keep = set(self.expand_names(elements)) if elements is not None else {e.name for e in flat}
        drop = set(self.expand_names(omit)) if omit is not None else set()
        self.elements: list[Element] = [e for e in flat if e.name in keep and e.name not in drop]
        if not self.elements:
            raise AnalysisError("no elements left to analyse (check 'elements' / 'omit')")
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
        self.channels = {}
        for el in self.elements:
            for ch in el.inputs():
                self.channels[ch] = el.name

    # --- naming ---------------------------------------------------------------------------------
    def expand_names(self, names: Iterable[str] | str) -> list[str]:
        """Primitive element names of element or macro names (AnalysisError for unknown ones)."""
        if isinstance(names, str):
            names = [n.strip() for n in names.split(",") if n.strip()]
        flat = [e.name for e in self.network.flat_elements()]
        macros = self.network.macro_members()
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
        switches = {e.name: e for e in self.network.flat_elements() if e.switching}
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
        return sorted({self.channels[c] for c in self.channels})

    def _check_node(self, node: str, what: str) -> None:
        if node != GROUND and node not in self.nodes:
            raise AnalysisError(f"{what}: no node '{node}' in the network; nodes: {', '.join(self.nodes)}, ground")

    # --- responses --------------------------------------------------------------------------------
    def mobility(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point mobility Y = (x_a - x_b) / F at port (a, b), unit flow F injected at a
        and taken out at b, every source zeroed."""
        a, b = self._port(port)
        r = self._solve(inject={a: 1, b: -1}, outputs=[("across", a, b)])[0]
        return self._response(r, f"Y_{{{a},{b}}}", f"mobility at ({a}, {b})")

    def impedance(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point impedance Z = F / (x_a - x_b) at port (a, b): the flow a unit across
        between a and b drives into a, every source zeroed."""
        a, b = self._port(port)
        drv = Branch(_PORT_DRIVE, _PORT_DRIVE, a, b, Kind.ACROSS_SOURCE, signal=Signal(_PORT_DRIVE))
        try:
            r = self._solve(extra=[drv], drive=_PORT_DRIVE, outputs=[("flow", _PORT_DRIVE)])[0]
        except AnalysisError as exc:
            if "loop" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) is shorted by an across source; its impedance is "
                                    f"infinite (its mobility is 0)") from None
            raise
        return self._response((-r[0], r[1]), f"Z_{{{a},{b}}}", f"impedance at ({a}, {b})")

    def transfer(self, input: str, output: str) -> FrequencyResponse:
        """H = Q(s) / W(s) from source `input`'s waveform W to quantity `output` ('NODE',
        'NODE.x', 'BRANCH.flow', 'BRANCH.across'); every other source zeroed."""
        ch = self._input(input)
        r = self._solve(drive=ch, outputs=[self._quantity(output)])[0]
        return self._response(r, f"H_{{{output}/{input}}}", f"transfer {input} -> {output}")

    def source_equivalent(self, port: Sequence[str] | str, input: str | None = None) -> SourceEquivalent:
        """Free across (free velocity), blocked flow (blocked force) and internal mobility and
        impedance of this network seen from `port`, per unit waveform of source `input` (default:
        the only source)."""
        a, b = self._port(port)
        if input is None:
            srcs = self.sources()
            if len(srcs) != 1:
                raise AnalysisError(f"source equivalent at ({a}, {b}): name the driving source "
                                    f"(sources: {', '.join(srcs) or 'none'})")
            input = srcs[0]
        ch = self._input(input)
        free = self._solve(drive=ch, outputs=[("across", a, b)])[0]
        short = Branch(_SHORT, _SHORT, a, b, Kind.ACROSS_SOURCE, signal=Signal(_SHORT))
        try:
            blocked = self._solve(extra=[short], drive=ch, outputs=[("flow", _SHORT)])[0]
        except AnalysisError as exc:
            if "loop" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) already has an across source across it; it cannot "
                                    f"be blocked") from None
            raise
        return SourceEquivalent(
            (a, b), input,
            self._response(free, f"V_{{free}}", f"free across at ({a}, {b}) per unit {input}"),
            self._response(blocked, f"F_{{b}}", f"blocked flow at ({a}, {b}) per unit {input}"),
            self.mobility((a, b)), self.impedance((a, b)))

    # --- internals -----------------------------------------------------------------------------------
    def _port(self, port) -> tuple[str, str]:
        if isinstance(port, str):
            parts = [p.strip() for p in port.split(",")]
        else:
            parts = [str(p) for p in port]
        if len(parts) == 1:
            parts.append(GROUND)
        if len(parts) != 2 or not all(parts):
            raise AnalysisError(f"a port is two nodes A,B; got '{port}'")
        a, b = parts
        for n in (a, b):
            self._check_node(n, f"port ({a}, {b})")
        if a == b:
            raise AnalysisError(f"port ({a}, {b}) joins a node to itself")
        return a, b

    def _input(self, input: str) -> str:
        if input in self.channels and self.channels[input] == input:
            return input
        if input in self.channels:
            return input
        known = ", ".join(self.sources()) or "none"
        raise AnalysisError(f"--input: '{input}' is not a source of this network; sources: {known}")

    def _quantity(self, name: str) -> tuple:
        if name == GROUND:
            return ("node", GROUND)
        if name in self.nodes:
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
            raise AnalysisError(f"--output: '{base}' has several branches; name one of "
                                f"{', '.join(p + '.' + what for p in ports)}")
        raise AnalysisError(f"--output: no quantity '{name}'; use NODE, NODE.x, ELEMENT.flow or "
                            f"ELEMENT.across (nodes: {', '.join(self.nodes)})")

    def _response(self, r, label, description) -> FrequencyResponse:
        el, K = r
        return FrequencyResponse(el, K, label=label, user_values=self.user_values, values=self.values,
                                 user_parameters=self.user_parameters, description=description)

    def _solve(self, *, inject: Mapping[str, Any] | None = None, extra: Sequence[Branch] = (),
               drive: str | None = None, outputs: Sequence[tuple]) -> list:
        """Solve the modified-nodal Laplace equations; return [(field element, field)] per output."""
        branches = list(self.branches) + list(extra)
        by_name = {b.name: b for b in branches}
        nodes = list(self.nodes)
        for b in extra:
            for n in (b.a, b.b):
                if n != GROUND and n not in nodes:
                    nodes.append(n)
        # symbols and field
        syms: set = set()
        for b in branches:
            for x in (b.coef, b.signal.scale if b.signal else None):
                if x is not None:
                    syms |= sp.sympify(x).free_symbols
        for c in self.couplings:
            syms |= sp.sympify(c.ratio).free_symbols
        K, _ = _field(syms)
        conv = K.from_sympy
        s = conv(S)
        zero, one = K.zero, K.one

        # structure: floating groups (potential levels nothing fixes)
        g = nx.Graph()
        g.add_nodes_from(nodes + [GROUND])
        for b in branches:
            if b.kind is not Kind.FLOW_SOURCE:
                g.add_edge(b.a, b.b)
        group_of: dict[str, int] = {}
        groups: list[list[str]] = []
        for comp in nx.connected_components(g):
            if GROUND in comp:
                continue
            groups.append(sorted(comp, key=nodes.index))
            for n in comp:
                group_of[n] = len(groups) - 1
        # loops of across sources (a zeroed one is a short): their flows are undetermined
        sg = nx.Graph()
        for b in branches:
            if b.kind is Kind.ACROSS_SOURCE:
                if sg.has_node(b.a) and sg.has_node(b.b) and nx.has_path(sg, b.a, b.b):
                    raise AnalysisError(f"loop of across sources through '{b.element}' (zeroed sources are "
                                        f"shorts): the flows in it are undetermined")
                sg.add_edge(b.a, b.b)

        def source_value(b: Branch):
            if drive is not None and b.signal is not None and b.signal.channel == drive:
                return conv(sp.sympify(b.signal.scale)) * s ** b.signal.order
            return zero

        # net injection into floating groups must vanish
        inj = {n: conv(sp.sympify(v)) for n, v in (inject or {}).items() if n != GROUND}
        net = [zero] * len(groups)
        for n, v in inj.items():
            if n in group_of:
                net[group_of[n]] += v
        for b in branches:
            if b.kind is Kind.FLOW_SOURCE:
                val = source_value(b)          # flow a -> b through the source is -val
                if b.a in group_of:
                    net[group_of[b.a]] += val
                if b.b in group_of:
                    net[group_of[b.b]] -= val
        for gi, v in enumerate(net):
            if v:
                raise AnalysisError(f"node(s) {', '.join(groups[gi])} are joined to the rest only through "
                                    f"through sources or the port, so the driven flow has nowhere to go "
                                    f"(the response is infinite)")

        # unknowns
        idx = {("e", n): i for i, n in enumerate(nodes)}
        flow_branches = [b for b in branches if b.kind is Kind.ACROSS_SOURCE or b.kind is None]
        for b in flow_branches:
            idx[("f", b.name)] = len(idx)
        n_unk = len(idx)
        rows: dict[int, dict[int, Any]] = {}
        rhs: dict[int, Any] = {}
        pinned = {grp[0] for grp in groups}
        kcl_row = {n: idx[("e", n)] for n in nodes}   # KCL of node n in row index of e_n

        def add(r, c, v):
            if v:
                d = rows.setdefault(r, {})
                d[c] = d.get(c, zero) + v
                if not d[c]:
                    del d[c]

        def addrhs(r, v):
            if v:
                rhs[r] = rhs.get(r, zero) + v

        def stamp_kcl(n, col, v):
            """Flow v * unknown[col] leaves node n."""
            if n != GROUND and n not in pinned:
                add(kcl_row[n], col, v)

        admittance = {}
        for b in branches:
            if b.kind is Kind.ACROSS_STORE:
                admittance[b.name] = conv(sp.sympify(b.coef)) * s
            elif b.kind is Kind.FLOW_STORE:
                admittance[b.name] = 1 / (conv(sp.sympify(b.coef)) * s)
            elif b.kind is Kind.CONDUCTANCE:
                admittance[b.name] = conv(sp.sympify(b.coef))
        for b in branches:
            if b.a == b.b:
                raise AnalysisError(f"element '{b.element}' has both terminals on node '{b.a}'")
            if b.name in admittance:
                y = admittance[b.name]
                for n, sign in ((b.a, 1), (b.b, -1)):
                    for m, sm in ((b.a, 1), (b.b, -1)):
                        if m != GROUND:
                            stamp_kcl(n, idx[("e", m)], sign * sm * y)
            elif b.kind is Kind.FLOW_SOURCE:
                val = source_value(b)   # flow leaving a through the source: -val
                if b.a != GROUND and b.a not in pinned:
                    addrhs(kcl_row[b.a], val)
                if b.b != GROUND and b.b not in pinned:
                    addrhs(kcl_row[b.b], -val)
            else:   # across source or port: flow unknown
                col = idx[("f", b.name)]
                stamp_kcl(b.a, col, one)
                stamp_kcl(b.b, col, -one)
        for n, v in inj.items():
            if n not in pinned:
                addrhs(kcl_row[n], v)
        for n in pinned:
            add(kcl_row[n], idx[("e", n)], one)

        extra_row = len(nodes)

        def across_row(r, a, b, coef):
            if a != GROUND:
                add(r, idx[("e", a)], coef)
            if b != GROUND:
                add(r, idx[("e", b)], -coef)

        port_rows = {}
        for b in flow_branches:
            if b.kind is Kind.ACROSS_SOURCE:
                r = idx[("f", b.name)]
                across_row(r, b.a, b.b, one)
                addrhs(r, source_value(b))
        coupled = set()
        for c in self.couplings:
            p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
            if p1 is None or p2 is None:
                continue
            n = conv(sp.sympify(c.ratio))
            r1, r2 = idx[("f", p1.name)], idx[("f", p2.name)]
            across_row(r1, p2.a, p2.b, one)       # u2 - n u1 = 0
            across_row(r1, p1.a, p1.b, -n)
            add(r2, r1, one)                      # f1 + n f2 = 0
            add(r2, r2, n)
            coupled |= {p1.name, p2.name}
        for b in flow_branches:
            if b.kind is None and b.name not in coupled:
                raise AnalysisError(f"branch '{b.name}' of '{b.element}' has no constitutive law in this "
                                    f"analysis (an uncoupled port)")

        # outputs as linear forms over the unknowns
        forms = []
        for out in outputs:
            form: dict[int, Any] = {}

            def acc(col, v):
                form[col] = form.get(col, zero) + v

            kind = out[0]
            if kind in ("node", "disp"):
                n = out[1]
                if n in group_of:
                    raise AnalysisError(f"node '{n}' floats in this mode (nothing fixes its level); ask for "
                                        f"an across difference instead")
                if n != GROUND:
                    acc(idx[("e", n)], one if kind == "node" else 1 / s)
            elif kind == "across":
                _, a, b = out
                ga, gb = group_of.get(a, -1), group_of.get(b, -1)
                if ga != gb:
                    raise AnalysisError(f"the across between '{a}' and '{b}' is undetermined: one of them floats "
                                        f"in this mode")
                if a != GROUND:
                    acc(idx[("e", a)], one)
                if b != GROUND:
                    acc(idx[("e", b)], -one)
            elif kind == "flow":
                br = by_name[out[1]]
                if br.name in admittance:
                    y = admittance[br.name]
                    if br.a != GROUND:
                        acc(idx[("e", br.a)], y)
                    if br.b != GROUND:
                        acc(idx[("e", br.b)], -y)
                elif br.kind is Kind.FLOW_SOURCE:
                    forms.append(("const", -source_value(br)))
                    continue
                else:
                    acc(idx[("f", br.name)], one)
            forms.append(("lin", form))

        return self._cramer(rows, rhs, n_unk, forms, K)

    def _cramer(self, rows, rhs, n: int, forms, K) -> list:
        """Each output c^T z of M z = r as -det([[M, r], [c^T, 0]]) / det(M).

        The rows are scaled to polynomials (each by the lcm of its denominators, which scales
        both determinants alike) and the determinants taken fraction-free (Bareiss) over
        QQ[s, pi, symbols]: no polynomial gcd until the one cancellation of each result, which
        keeps the exact solve fast where a fraction-field LU would take a gcd at every step.
        """
        ring = K.field.ring
        R = ring.to_domain()
        zero = K.zero

        def poly_row(entries: Mapping[int, Any]):
            den = ring.one
            for v in entries.values():
                den = den.lcm(v.denom)
            return {j: v.numer * den.exquo(v.denom) for j, v in entries.items() if v}, den

        prow = []
        for i in range(n):
            entries = dict(rows.get(i, {}))
            if i in rhs:
                entries[n] = rhs[i]
            prow.append(poly_row(entries)[0])
        results = []
        det_m = None
        for kind, form in forms:
            if kind == "const":
                results.append((form, K))
                continue
            form = {c: v for c, v in form.items() if v}
            if not form or not rhs:
                results.append((zero, K))
                continue
            if det_m is None:
                det_m = _det(prow, n, R, with_rhs=False)
                if not det_m:
                    raise AnalysisError("the Laplace-domain network equations are singular in this mode "
                                        f"{self.mode or ''}; a part of the network is undetermined (an "
                                        f"isolated transformer port, or a node fixed by nothing)")
            crow, cden = poly_row(form)
            bordered = prow + [crow]
            num = _det(bordered, n + 1, R, with_rhs=True)
            if not num:
                results.append((zero, K))
                continue
            results.append((K.field.new(-num, det_m * cden), K))
        return results


def _det(rows: list[dict], n: int, R, with_rhs: bool):
    """Determinant by Bareiss of the n x n matrix whose row i is rows[i] ({col: poly}); with
    with_rhs, column n of rows[:-1] (the right-hand side) is column n-1 of the bordered matrix,
    so the matrix is [[M, r], [c, 0]] with rows[-1] = c."""
    if with_rhs:
        m = n - 1
        a = [[R.zero] * n for _ in range(n)]
        for i in range(m):
            for j, v in rows[i].items():
                a[i][j if j < m else m] = v
        for j, v in rows[m].items():
            a[m][j] = v
    else:
        a = [[R.zero] * n for _ in range(n)]
        for i in range(n):
            for j, v in rows[i].items():
                if j < n:
                    a[i][j] = v
    # column order as given; Bareiss with a row swap where a pivot vanishes
    from sympy.polys.matrices.dense import ddm_idet
    return ddm_idet(a, R)


# --- convenience functions -----------------------------------------------------------------------

def impedance(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point impedance Z(s) at port (a, b) with every source zeroed (see module doc)."""
    return FrequencyAnalysis(network, mode, overrides, **kw).impedance(port)


def mobility(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point mobility Y(s) = (x_a - x_b)/F at port (a, b), every source zeroed."""
    return FrequencyAnalysis(network, mode, overrides, **kw).mobility(port)


def transfer(network, input: str, output: str, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Transfer function from source `input`'s waveform to quantity `output`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).transfer(input, output)


def source_equivalent(network, port, input: str | None = None, mode=None, overrides=None,
                      **kw) -> SourceEquivalent:
    """Free velocity, blocked force and internal mobility/impedance of `network` (or of its
    `elements=` subset) seen from `port`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).source_equivalent(port, input)
