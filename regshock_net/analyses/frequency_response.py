"""A frequency response H(s) of one network: exact symbolic and numeric forms, arithmetic,
poles, zeros, resonances and export. Frequencies are in Hz; s = j 2 pi f."""
from __future__ import annotations

import math
from typing import Any, Callable, Iterable, Mapping

import numpy as np
import sympy as sp

from ..core.errors import AnalysisError, ParameterError
from ..core.expressions import as_sympy
from ..symbolic.nodal import K_NUM, S, dag_xreplace
from .frequency_format import collect_s, format_rational, nested_text, nice_number, response_json

TWO_PI = 2.0 * math.pi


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
    - ``nested(form)``: H as a nested expression (the elimination's continued fractions, never
      expanded), whose size grows polynomially with the network where the collected forms above
      grow exponentially; ``text(nested=True)`` / ``latex(nested=True)`` print it;
    - ``large``: True where the expanded forms would be large (the network has more than
      ``EXPANDED_SYMBOLS`` element values, see analyses/frequency.py): ``text()``, ``latex()``
      and ``to_json()`` then print the nested form, ``evaluate`` solves the network numerically
      and ``default_range()`` comes from the network's natural frequencies (numeric
      eigenvalues), so nothing forms the expanded rational function unless asked for
      (``symbolic``, ``expression``, ``coefficients()``, ``poles_hz()``, ...);
    - ``latex()``, ``text()``, ``to_json(freqs)``, ``to_control()``, ``to_state_space()``.

    Responses combine with + - * / and numbers (the chapter 6 formulas), exactly.
    """

    unit: str = ""      # SI unit of H where known (a driving-point mobility or impedance)

    def __init__(self, symbolic: Callable | tuple | None, numeric: Callable | Any | None, label: str = "H",
                 user_values: Mapping[sp.Symbol, sp.Expr] | None = None,
                 values: Mapping[sp.Symbol, float] | None = None, description: str = "",
                 direct: Callable[[np.ndarray], np.ndarray] | None = None, nested: Callable | None = None,
                 large: bool = False, natural: Callable[[], np.ndarray] | None = None):
        self._sym_src = symbolic
        self._nested_src = nested    # -> H as a nested sympy expression in the element symbols
        self._num_src = numeric
        self._direct = direct        # s -> H(s) by a numeric solve of the network (numbers bound)
        self._natural = natural      # -> natural frequencies s [rad/s] of the network (numbers bound)
        self.large = bool(large)     # the expanded forms would be large: print nested, evaluate numerically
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
            direct = (lambda s: op(self.evaluate_s(s), other.evaluate_s(s))) \
                if self._direct is not None and other._direct is not None else None

            def nested():
                return op(self.nested("elements"), other.nested("elements"))
            uv = {**self.user_values, **other.user_values}
            vals = None if self.values is None or other.values is None else {**self.values, **other.values}
            large = self.large or other.large
            natural = (lambda: np.concatenate([self._natural(), other._natural()])) \
                if self._natural is not None and other._natural is not None else None
        else:
            c = sp.nsimplify(other) if isinstance(other, float) else as_sympy(other)
            if c.free_symbols:
                raise TypeError("combine responses with numbers or other responses")

            def sym():
                a, Ka = self._sym()
                return op(a, Ka.from_sympy(c)), Ka

            def num():
                return op(self._num(), K_NUM.from_sympy(c))
            cf = complex(c)
            direct = (lambda s: op(self.evaluate_s(s), cf)) if self._direct is not None else None

            def nested():
                return op(self.nested("elements"), c)
            uv, vals = self.user_values, self.values
            large, natural = self.large, self._natural

        def guard(f):
            def g():
                try:
                    return f()
                except ZeroDivisionError:
                    raise AnalysisError(f"{label}: division by a response that is identically zero") from None
            return g
        return FrequencyResponse(guard(sym), guard(num), label=label, user_values=uv, values=vals, direct=direct,
                                 nested=nested, large=large, natural=natural)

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

    def derivative(self, label: str | None = None, description: str | None = None) -> "FrequencyResponse":
        """s H(s): the response of the time derivative of H's output (an acceleration from a
        velocity), in every form (symbolic, numeric, nested, the direct solve)."""
        def sym():
            a, K = self._sym()
            return a * K.from_sympy(S), K

        def num():
            return self._num() * K_NUM.from_sympy(S)
        direct = (lambda s: np.asarray(s, dtype=complex) * self.evaluate_s(s)) if self._direct is not None else None
        return FrequencyResponse(sym, num, label=label or f"s {self.label}", user_values=self.user_values,
                                 values=self.values, description=description or f"d/dt of {self.description}",
                                 direct=direct, nested=lambda: S * self.nested("elements"), large=self.large,
                                 natural=self._natural)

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
            self._cache["expression"] = collect_s(expr.xreplace(subs) if subs else expr)
        return self._cache["expression"]

    def nested(self, form: str = "parameters") -> sp.Expr:
        """H as a nested expression, not expanded: form 'parameters' (the user's), 'elements'
        (element symbols) or 'numeric' (numbers bound). Equal to the collected forms as a
        rational function; the number of its distinct subexpressions grows polynomially with
        the network, and for a chain or tree its printed size grows linearly."""
        if "nested" not in self._cache:
            if self._nested_src is not None:
                self._cache["nested"] = self._nested_src()
            else:
                el, K = self._sym()
                self._cache["nested"] = K.to_sympy(el)
        expr = self._cache["nested"]
        if form == "elements":
            return expr
        if form == "parameters":
            return dag_xreplace(expr, self.user_values)
        if form == "numeric":
            if self.values is None:
                raise ParameterError(f"{self.label}: the parameters are not all bound to numbers; bind them "
                                     f"to get the numeric form")
            return dag_xreplace(expr, {k: nice_number(v) for k, v in self.values.items()})
        raise AnalysisError(f"form '{form}' unknown; use parameters, elements or numeric")

    def latex(self, form: str = "parameters", nested: bool | None = None) -> str:
        """LaTeX of H(s) in form 'parameters' (the user's), 'elements' (element symbols) or
        'numeric' (numbers bound): numerator and denominator in descending powers of s, or with
        nested=True the nested form as it stands (nested=None: nested where the response is
        ``large``). Form 'nested' is the nested form in the user's parameters."""
        form, nested = self._printed(form, nested)
        if nested:
            return sp.latex(self.nested(form))
        return format_rational(self._form(form), latex=True)

    def text(self, form: str = "parameters", nested: bool | None = None) -> str:
        """H(s) as sympy-parsable text (forms and nested as for latex); the nested form's
        numbers are printed exactly (round-trip decimal)."""
        form, nested = self._printed(form, nested)
        if nested:
            return nested_text(self.nested(form))
        return format_rational(self._form(form), latex=False)

    def _printed(self, form: str, nested: bool | None) -> tuple[str, bool]:
        if form == "nested":
            return "parameters", True
        return form, self.large if nested is None else bool(nested)

    def _form(self, form: str) -> sp.Expr:
        if form == "parameters":
            return self.expression
        if form == "elements":
            return self.symbolic
        if form == "numeric":
            return self.numeric_expression()
        raise AnalysisError(f"form '{form}' unknown; use parameters, elements, numeric or nested")

    def __str__(self) -> str:
        return f"{self.label}(s) = {self.text()}"

    def _repr_latex_(self) -> str:
        return f"$${self.label}(s) = {self.latex()}$$"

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
            return sp.Add(*[nice_number(float(x)) * S ** (len(c) - 1 - i) for i, x in enumerate(c) if x != 0])
        n, d = poly(num), poly(den)
        return n if d == 1 else n / d

    def evaluate_s(self, s: Any) -> np.ndarray:
        """H at complex s (scalar or array), numbers bound: by a numeric solve of the network
        equations at each s where the response came from a network, else from the exact
        rational function."""
        if self._direct is not None:
            s_arr = np.asarray(s, dtype=complex)
            return self._direct(s_arr.ravel()).reshape(s_arr.shape)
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
        """A frequency range [Hz] that holds every nonzero pole and zero with a decade spare; for
        a large response (``large``), every nonzero natural frequency of the network instead
        (the numeric eigenvalues of its equations: the poles before any cancellation)."""
        if self.large and self._natural is not None and self.values is not None:
            mags = [abs(x) / TWO_PI for x in self._natural() if abs(x) > 0]
        else:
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
    def to_json(self, freqs_hz: Iterable[float] = (), symbolic: bool = False, nested: bool | None = None) -> dict:
        """{"expression": sympy-parsable text in s (numbers bound; with symbolic=True in the
        user's parameters; nested as for text()), "values": [[f_Hz, re, im], ...]} (non-finite
        parts as null)."""
        return response_json(self, freqs_hz, symbolic, nested)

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
