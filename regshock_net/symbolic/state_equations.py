"""Symbolic state equations of one reduced mode: dx/dt = A x + sum_k B_k u^(k), printable as
LaTeX, in the user's parameters."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import sympy as sp

from ..core.errors import ParameterError
from ..core.expressions import as_sympy
from ..core.elements import ELECTRICAL, ROTATIONAL
from ..core.laws import stored
from .reduction import ModeSystem

_ACROSS = {ROTATIONAL: r"\omega", ELECTRICAL: "V"}
_FLOW = {ROTATIONAL: "T", ELECTRICAL: "i"}
_t = sp.Symbol("t")


@dataclass
class StateEquations:
    """State equations of one mode, in the user's parameters."""
    mode: dict[str, str]
    states: list[sp.Symbol]
    state_names: list[str]
    inputs: list[sp.Expr]              # u_k^(order) as derivatives of functions of t
    A: sp.Matrix
    B: sp.Matrix                       # columns follow `inputs`

    def rhs(self) -> sp.Matrix:
        u = sp.Matrix(self.inputs) if self.inputs else sp.zeros(0, 1)
        x = sp.Matrix(self.states) if self.states else sp.zeros(0, 1)
        return (self.A * x if self.states else sp.zeros(0, 1)) + (self.B * u if self.inputs else sp.zeros(len(self.states), 1))

    def equations(self) -> list[sp.Eq]:
        r = self.rhs()
        return [sp.Eq(sp.Derivative(sp.Function(str(x))(_t), _t), r[i]) for i, x in enumerate(self.states)]

    def latex(self) -> str:
        r = self.rhs()
        lines = [rf"\dot{{{sp.latex(x)}}} &= {sp.latex(r[i])}" for i, x in enumerate(self.states)]
        if not lines:
            return r"\text{no states (the network is algebraic in this mode)}"
        return "\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}"

    def _repr_latex_(self) -> str:
        return f"$${self.latex()}$$"

    def to_control(self, values=None):
        """A numeric python-control ``StateSpace`` (the ``control`` extra) of these equations:
        states and inputs named as here, the outputs the states; `values` {parameter: number}
        binds the parameters (names or symbols); a ParameterError names any left unbound."""
        try:
            import control
        except ImportError:
            raise ImportError("to_control needs python-control: pip install 'regshock_net[control]'") from None
        subs = {sp.Symbol(str(k)) if not isinstance(k, sp.Symbol) else k: v for k, v in (values or {}).items()}
        A, B = self.A.xreplace(subs), self.B.xreplace(subs)
        free = sorted(str(x) for x in (A.free_symbols | B.free_symbols))
        if free:
            raise ParameterError(f"to_control: bind the parameters {', '.join(free)} (values={{name: number}})")
        n = len(self.states)
        names = [control_name(x) for x in self.state_names]
        import numpy as np
        return control.ss(np.array(A.tolist(), dtype=float).reshape(n, n),
                          np.array(B.tolist(), dtype=float).reshape(n, len(self.inputs)),
                          np.eye(n), np.zeros((n, len(self.inputs))),
                          states=names, outputs=names, inputs=[input_name(u) for u in self.inputs])

    def to_json(self) -> dict:
        """The equations as JSON: mode, states (symbols and names), inputs, A and B as
        sympy-parsable text, and one 'd/dt x = ...' line per state (``equations --json``)."""
        text = lambda m: [[str(m[i, j]) for j in range(m.shape[1])] for i in range(m.shape[0])]  # noqa: E731
        r = self.rhs()
        return {"mode": dict(self.mode), "states": [str(x) for x in self.states], "state_names": list(self.state_names),
                "inputs": [str(u) for u in self.inputs], "A": text(self.A), "B": text(self.B),
                "equations": [f"d/dt {x} = {r[i]}" for i, x in enumerate(self.states)]}

    def __str__(self) -> str:
        r = self.rhs()
        head = f"mode: {', '.join(f'{k}={v}' for k, v in self.mode.items()) or 'linear'}; " \
               f"{len(self.states)} state(s): {', '.join(self.state_names) or 'none'}"
        body = [f"d/dt {x} = {r[i]}" for i, x in enumerate(self.states)]
        return "\n".join([head] + body)


def control_name(name: str) -> str:
    """A python-control signal name (no '.'): 'unsprung.across' -> 'unsprung__across'."""
    import re
    return re.sub(r"[^A-Za-z0-9_]", "_", name.replace(".", "__"))


def input_name(u: sp.Expr) -> str:
    """'u_road' for the waveform u_{road}(t), 'u_road_d1' for its first derivative (and so on)."""
    order = 0
    if isinstance(u, sp.Derivative):
        order = sum(c for _, c in u.variable_count)
        u = u.expr
    base = control_name(str(getattr(u, "func", u)).replace("{", "").replace("}", ""))
    return base + (f"_d{order}" if order else "")


def _state_symbol(domain: str, branch) -> sp.Symbol:
    name = branch.name
    if stored(branch) == "across":
        return sp.Symbol(f"{_ACROSS.get(domain, 'v')}_{{{name}}}")
    return sp.Symbol(f"{_FLOW.get(domain, 'F')}_{{{name}}}")


def _input_expr(channel: str, order: int) -> sp.Expr:
    f = sp.Function(f"u_{{{channel}}}")(_t)
    return sp.Derivative(f, (_t, order)) if order else f


def _is_exact_monomial(expr: sp.Expr) -> bool:
    """A rational number times integer powers of symbols: what factor(cancel(.)) leaves as is."""
    def atom(f: sp.Expr) -> bool:
        return f.is_Rational or f.is_Symbol or (f.is_Pow and f.base.is_Symbol and f.exp.is_Integer)
    return atom(expr) or (expr.is_Mul and all(atom(f) for f in expr.args))


def _in_user_parameters(expr: sp.Expr, subs: Mapping[sp.Symbol, sp.Expr]) -> sp.Expr:
    """An entry with the element symbols replaced by the user's expressions, factored."""
    values = {s: as_sympy(subs[s]) for s in expr.free_symbols if s in subs}
    if any(v.has(sp.Float) for v in values.values()):
        expr = expr.subs(values)          # floats: the order of substitution is part of the result
    else:
        expr = expr.xreplace(values)      # exact: cancel below makes the form canonical
    return expr if _is_exact_monomial(expr) else sp.factor(sp.cancel(expr))


def _entries(rows: list[dict[int, sp.Expr]], cols: list[int], subs: Mapping[sp.Symbol, sp.Expr]) -> sp.Matrix:
    """Matrix of rows[i][cols[j]] in the user's parameters (zeros stay zeros without work)."""
    out = sp.zeros(len(rows), len(cols))
    for i, row in enumerate(rows):
        for j, k in enumerate(cols):
            if k in row:
                out[i, j] = _in_user_parameters(row[k], subs)
    return out


def mode_state_equations(sysm: ModeSystem, subs: Mapping[sp.Symbol, sp.Expr],
                         domain_of: Mapping[str, str]) -> StateEquations:
    """State equations of the reduced mode `sysm`, element symbols replaced by `subs` (their
    expressions in the user's parameters); `domain_of` maps an element name to its domain."""
    n = sysm.n_states
    rows = sysm.symbolic_rows([("d", i) for i in range(n)])
    inputs = sysm.input_labels()
    x_cols = [sysm.known_index[("x", j)] for j in range(n)]
    u_cols = [sysm.known_index[lab] for lab in inputs]
    A = _entries(rows, x_cols, subs)
    B = _entries(rows, u_cols, subs)
    keep = [j for j in range(len(inputs)) if any(B[i, j] != 0 for i in range(n))]
    B = B[:, keep] if keep else sp.zeros(n, 0)
    return StateEquations(dict(sysm.mode), [_state_symbol(domain_of[b.element], b) for b in sysm.states],
                          sysm.state_names(), [_input_expr(inputs[j][1], inputs[j][2]) for j in keep], A, B)
