"""Identification: fit netlist parameters to a measured record by least squares on the exact
(hybrid) simulation, with standard errors and 95 % confidence intervals (thesis chapter 5).

The record's input is the netlist's (its quantities are outputs) unless ``inputs`` names a
source driven by a record column. Each evaluation simulates the network at the record's times,
from rest (or the netlist's initial values) or on the periodic orbit. The fit starts from the
netlist values; bounds come from the declared ranges of the element values each parameter
feeds. Standard errors are sigma^2 (J^T J)^-1 with J the Jacobian of the weighted residuals at
the solution (central differences) and sigma^2 = SSR / (n - p); the CI is Student t.
"""
from __future__ import annotations

import copy
import difflib
import math
from typing import Any, Mapping, Sequence

import numpy as np
import sympy as sp

from ..core.expressions import as_sympy
from ..core.errors import AnalysisError, RegshockError
from ..core.elements import Param
from ..core.network import Macro, Network, as_network
from ..sim.model import Model
from ..sim.shooting import periodic_orbit
from ..sim.trajectory import run
from .accelerations import state_value, trajectory_series
from .identification_records import (DEFAULT_HARMONICS, Estimate, FitResult, Record, RecordError, as_record,
                                     check_covers_period, fitted_quantities, input_waveform, noise_level,
                                     quantity_unit)

__all__ = ["fit", "FitResult", "Estimate", "declared_values"]

STARTS = ("auto", "rest", "steady_state")
JACOBIAN_STEP = 1e-5          # relative central-difference step of the covariance Jacobian
EVENT_TOLERANCE = 1e-8        # a sample this close to a fixed switching instant (relative to max(1 s, t)) is at it
GOODNESS_LEVEL = 1e-3         # chi-square test level of the goodness of fit
GOODNESS_RATIO = 1.5          # ... and the weighted RMS residual always allowed (the noise estimate's own error)


def fit(network: Any, record: Any, params: Sequence[str] | str, *, quantities: Sequence[str] | None = None,
        start: str = "auto", inputs: Mapping[str, str] | None = None, harmonics: int = DEFAULT_HARMONICS,
        bounds: Mapping[str, tuple[float, float]] | None = None, max_evaluations: int = 200) -> FitResult:
    """Fit netlist parameters `params` (names under ``parameters:``) to `record` (a Record, a
    mapping {'t': times, quantity: values} or a DataFrame; SI units) by least squares on the
    exact simulation.

    quantities: the record columns to fit (default: every column not used as an input).
    start: 'rest' (a transient from rest or the initial values, on the record's clock),
    'steady_state' (the periodic orbit), 'auto' (the netlist's first analysis if it is a
    steady_state, else rest). inputs: {source element: column} drives a source with a record
    column (harmonics of its netlist period, else a table). bounds: {name: (lo, hi)} tightens
    the declared ranges. Several quantities are weighted by their estimated noise levels."""
    net = as_network(network)
    rec = as_record(record)
    names = _parameter_names(net, params)
    net = _with_inputs(net, rec, inputs or {}, harmonics)
    base = Model(net)
    if quantities is not None and len(set(quantities)) != len(list(quantities)):
        twice = next(q for q in quantities if list(quantities).count(q) > 1)
        raise AnalysisError(f"quantity '{twice}' is named twice; each record column is fitted once (a repeated "
                            f"column would count its samples twice and shrink the intervals)")
    fitted_q = fitted_quantities(base, rec, quantities, inputs or {})
    mode = _start(network, start)
    period = base.exo.period()
    check_covers_period(rec, period)
    if mode == "steady_state" and (period is None or not math.isfinite(period)):
        raise AnalysisError("start 'steady_state' needs periodic inputs; fit from rest (start='rest')")
    if mode == "rest" and rec.times[0] < 0:
        raise RecordError(f"{rec.where(0)}: t = {rec.times[0]:g} s is before the run starts (t = 0 from rest); "
                          f"shift the record's clock or fit on the periodic orbit (start='steady_state')")
    n_obs = rec.times.size * len(fitted_q)
    if n_obs <= len(names):
        raise RecordError(f"{rec.source}: {n_obs} samples cannot fit {len(names)} parameters; record more samples")
    theta0 = np.array([net.environment()[sp.Symbol(n)] for n in names])
    lo, hi = _bounds(net, names, theta0, bounds or {})
    problem = _Problem(net, names, rec, fitted_q, mode, period, chosen=quantities is not None, model=base)
    return problem.solve(theta0, lo, hi, max_evaluations)


# --- set-up --------------------------------------------------------------------------------------

def _parameter_names(net: Network, params: Sequence[str] | str) -> list[str]:
    names = [p.strip() for p in params.split(",")] if isinstance(params, str) else [str(p).strip() for p in params]
    if not names or any(not n for n in names):
        raise AnalysisError("give the parameters to fit as names, e.g. ['b', 'c', 'f_c'] or 'b,c,f_c'")
    if len(set(names)) != len(names):
        raise AnalysisError(f"a parameter is named twice in {', '.join(names)}")
    known = [str(s) for s in net.parameters]
    used = set().union(*(expr.free_symbols for _, expr in declared_values(net)))
    for n in names:
        if n not in known:
            close = difflib.get_close_matches(n, known, 3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise AnalysisError(f"no parameter '{n}' in the netlist{hint}; fitted values must be declared "
                                f"under 'parameters:' (known: {', '.join(known) or 'none'})")
        if sp.Symbol(n) not in used:
            raise AnalysisError(f"parameter '{n}' enters no element value (waveform fields, analysis times and "
                                f"parameters defined from others are fixed when the netlist is read); fit a "
                                f"parameter that an element uses")
    return names


def _with_inputs(net: Network, rec: Record, inputs: Mapping[str, str], harmonics: int) -> Network:
    """A copy of the network whose named sources take their waveform from record columns."""
    if not inputs:
        return net
    out = Network(net.name)
    for k, v in net.parameters.items():
        out.set_parameter(k, v, checked=False)            # as the netlist bound them (some feed waveforms alone)
    out.initial = dict(net.initial)
    out.derived = list(net.derived)          # the static loads of gravity: (same elements)
    for el in net.elements.values():
        if el.name in inputs:
            if not el.has_waveform:
                raise AnalysisError(f"input '{el.name}={inputs[el.name]}': element '{el.name}' is not a source")
            order = el.source_signal().order if hasattr(el, "source_signal") else 0
            el = copy.copy(el)
            el.waveform = input_waveform(rec, inputs[el.name], el.waveform, order, harmonics)
        out.add(el)
    missing = sorted(set(inputs) - set(net.elements))
    if missing:
        sources = [e.name for e in net.elements.values() if e.has_waveform]
        raise AnalysisError(f"input '{missing[0]}': no such source at the top level of the netlist "
                            f"(sources: {', '.join(sources) or 'none'})")
    return out


def _start(network: Any, start: str) -> str:
    if start not in STARTS:
        raise AnalysisError(f"start must be one of {', '.join(STARTS)}, got {start!r}")
    if start != "auto":
        return start
    analyses = getattr(network, "analyses", None) or []
    return "steady_state" if analyses and analyses[0].type == "steady_state" else "rest"


def _bounds(net: Network, names: list[str], theta0: np.ndarray,
            user: Mapping[str, tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Per parameter, the interval around its netlist value in which every element value it
    feeds keeps its declared range (the other parameters at their netlist values), cut by
    `user` bounds."""
    unknown = sorted(set(user) - set(names))
    if unknown:
        raise AnalysisError(f"bounds given for '{unknown[0]}', which is not fitted ({', '.join(names)})")
    env = net.environment()
    lo, hi = np.full(len(names), -np.inf), np.full(len(names), np.inf)
    for p, expr in declared_values(net):
        for j, n in enumerate(names):
            sym = sp.Symbol(n)
            if p.check == "any" or sym not in expr.free_symbols:
                continue
            g = expr.xreplace({s: env[s] for s in expr.free_symbols if s != sym and s in env})
            a, b = _valid_interval(g, sym, theta0[j], p.check)
            lo[j], hi[j] = max(lo[j], a), min(hi[j], b)
    for j, n in enumerate(names):
        if n in user:
            a, b = (float(v) for v in user[n])
            if not a < b:
                raise AnalysisError(f"bounds for '{n}': lower {a:g} must be below upper {b:g}")
            lo[j], hi[j] = max(lo[j], a), min(hi[j], b)
        if not lo[j] <= theta0[j] <= hi[j]:
            raise AnalysisError(f"the netlist value {n} = {theta0[j]:g} lies outside its bounds "
                                f"[{lo[j]:g}, {hi[j]:g}]; change the bounds or the start value (--set)")
    return lo, hi


def declared_values(net: Network) -> list[tuple[Param, sp.Expr]]:
    """(declared parameter, value expression) of every element, macros included with their
    own values (a macro value of 0 that leaves an inner element out still counts)."""
    out, stack, env = [], list(net.elements.values()), net.environment()
    while stack:
        el = stack.pop()
        out += [(p, as_sympy(el.values[p.name])) for p in el.params if p.name in el.values]
        if isinstance(el, Macro):
            stack.extend(el.expand(env))
    return out


def _valid_interval(g: sp.Expr, sym: sp.Symbol, x0: float, check: str) -> tuple[float, float]:
    """The interval around x0 between the real roots and poles of g(sym) where g keeps
    `check` ('positive', 'nonnegative', 'nonzero'); unbounded where sympy finds no roots."""
    try:
        num, den = sp.together(g).as_numer_denom()
        pts = sorted({float(r) for part in (num, den) if part.has(sym)
                      for r in sp.solve(part, sym) if r.is_real})
    except (NotImplementedError, TypeError, ValueError):
        return -math.inf, math.inf
    edges = [-math.inf, *pts, math.inf]
    ok = lambda v: {"positive": v > 0, "nonnegative": v >= 0, "nonzero": v != 0}[check]  # noqa: E731
    for a, b in zip(edges, edges[1:]):
        if a <= x0 <= b:
            mid = x0 if a < x0 < b else (b - 1.0 if a == -math.inf else a + 1.0 if b == math.inf else (a + b) / 2)
            if ok(float(g.xreplace({sym: mid}))):
                return a, b
    return x0, x0


# --- the problem -----------------------------------------------------------------------------------

class _Run:
    """One simulation at the record's times: the stacked quantities, the events by (element,
    state) group, and each switching instant at which a fitted quantity jumps."""

    def __init__(self, y: np.ndarray, events: dict, jumps: list):
        self.y, self.events, self.jumps = y, events, jumps


class _Problem:
    """Weighted residuals of the simulation at the record's times.

    Each quantity's residuals are divided by its noise scale (``noise_level``, one estimator
    for every column). A quantity that jumps at a switching instant tau (the force through a
    clutch that engages) is continuous in tau at no sample except the one tau crosses, where
    its sampled value jumps; so the two samples around tau are weighted sqrt(u) and sqrt(1 - u),
    u the fraction of their interval on each side of tau. A mismatched sample then costs in
    proportion to the part of its interval on the wrong side of the instant, and the cost
    moves continuously (linearly in tau) as the instant crosses a sample; a matched one (the
    truth, a noiseless record) costs nothing. Instants that do not move with the parameters (a
    friction reversal at the imposed motion's zero) keep their samples at full weight, except
    a sample within EVENT_TOLERANCE of the instant, where the quantity has no single value: it
    is left out."""

    def __init__(self, net: Network, names: list[str], rec: Record, quantities: list[str], start: str,
                 period: float | None, chosen: bool = False, model: Model | None = None):
        self.net, self.names, self.rec, self.quantities = net, names, rec, quantities
        self.start, self.period, self.evaluations = start, period, 0
        self._cache: dict[bytes, _Run] = {}
        self.chosen, self.notes = chosen, []
        self.noise = {q: noise_level(rec.columns[q]) for q in quantities}
        self.units = {q: quantity_unit(model, q) if model is not None else "" for q in quantities}
        self.measured = np.concatenate([rec.columns[q] for q in quantities])
        self.weights = np.repeat(1.0 / np.array([self.noise[q] for q in quantities]), rec.times.size)
        self.fixed: set = set()          # event groups whose instants do not move with the parameters

    def simulate(self, theta: np.ndarray) -> np.ndarray:
        """The fitted quantities at the record's times, stacked [SI] (the last few kept)."""
        return self._evaluated(theta).y

    def _evaluated(self, theta: np.ndarray) -> _Run:
        key = np.asarray(theta, dtype=float).tobytes()
        if key not in self._cache:
            if len(self._cache) >= 4:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = self._simulate(theta)
        return self._cache[key]

    def _simulate(self, theta: np.ndarray) -> _Run:
        overrides = dict(zip(self.names, map(float, theta)))
        self.evaluations += 1
        try:
            model = Model(self.net, overrides)
            times = self.rec.times
            if self.start == "steady_state":      # the orbit over one period; the record's clock mod T
                traj = periodic_orbit(model, self.period, 1)[0]
                times = np.mod(times, self.period)
            else:
                traj = run(model, float(max(self.rec.times[-1], 1e-12)))
            out = trajectory_series(traj, self.quantities, times)
            y = np.concatenate([out[q] for q in self.quantities])
            if not np.all(np.isfinite(y)):
                q = self.quantities[int(np.argmax(~np.isfinite(y))) // self.rec.times.size]
                raise AnalysisError(f"fit: quantity '{q}' is undefined (a floating node) at some record times; fit "
                                    f"a quantity that is defined in every mode")
            jumps = self._jumps(traj, y)
        except RegshockError as exc:
            if isinstance(exc, AnalysisError) and str(exc).startswith("fit: quantity"):
                raise
            at = ", ".join(f"{k} = {v:.6g}" for k, v in overrides.items())
            raise type(exc)(f"fit: the simulation failed at {at}: {exc.message}", element=exc.element) from None
        events: dict[tuple[str, str], list[float]] = {}
        for e in traj.events:
            events.setdefault((e.element, e.state), []).append(e.t)
        return _Run(y, events, jumps)

    def _jumps(self, traj, y: np.ndarray) -> list[tuple[float, frozenset, np.ndarray]]:
        """(instant, event groups, which quantities jump) of every segment boundary with an
        event where a fitted quantity jumps: its exact limits from the two sides differ by more
        than 1e-6 of the quantity's largest sample."""
        n = self.rec.times.size
        scale = np.array([max(float(np.max(np.abs(y[k * n:(k + 1) * n]))), 1e-300)
                          for k in range(len(self.quantities))])
        at: dict[float, set] = {}
        for e in traj.events:
            at.setdefault(e.t, set()).add((e.element, e.state))
        out, model, segs = [], traj.model, traj.segments
        for a, b in zip(segs, segs[1:]):
            groups = at.get(a.t1)
            if not groups:
                continue
            aug_a, aug_b = model.augmented(a.key), model.augmented(b.key)
            za = (aug_a.propagate(a.t1 - a.t0, a.z0) if a.t1 > a.t0 else a.z0)[:, None]
            zb = b.z0[:, None]
            with np.errstate(invalid="ignore"):
                left = np.array([float(state_value(traj, aug_a, q, za)[0]) for q in self.quantities])
                right = np.array([float(state_value(traj, aug_b, q, zb)[0]) for q in self.quantities])
                jumped = np.abs(right - left) > 1e-6 * scale
            if jumped.any():
                out.append((float(a.t1), frozenset(groups), jumped))
        return out

    def multipliers(self, run_: _Run) -> tuple[np.ndarray, float]:
        """Per (quantity, sample) row its weight from the switching instants (1 away from
        them) and the samples this leaves out, sum(1 - w^2): one per moving jump, one per
        sample at a fixed one."""
        t = self.rec.times
        n = t.size
        m = np.ones(len(self.quantities) * n)
        for tau, groups, jumped in run_.jumps:
            ks = np.nonzero(jumped)[0]
            moving = not groups <= self.fixed
            if self.start == "steady_state":
                T = self.period
                first, last = math.floor((t[0] - tau) / T) - 1, math.ceil((t[-1] - tau) / T) + 1
                instants = tau + T * np.arange(first, last + 1)
                instants = instants[(instants > t[0] - T) & (instants < t[-1] + T)]
            else:
                instants = np.array([tau])
            for s in instants:
                if moving:
                    j = int(np.searchsorted(t, s, side="right")) - 1      # t[j] <= s < t[j + 1]
                    g = t[min(max(j, 0), n - 2) + 1] - t[min(max(j, 0), n - 2)]
                    for i, u in ((j, (s - t[j]) / g if j >= 0 else 2.0),
                                 (j + 1, (t[j + 1] - s) / g if j + 1 < n else 2.0)):
                        if 0 <= i < n and u < 1.0:
                            m[ks * n + i] *= math.sqrt(max(u, 0.0))
                else:
                    tol = EVENT_TOLERANCE * max(1.0, abs(float(s)))
                    for i in np.nonzero(np.abs(t - s) <= tol)[0]:
                        m[ks * n + i] = 0.0
        return m, float(np.sum(1.0 - m ** 2))

    def residual(self, theta: np.ndarray) -> np.ndarray:
        run_ = self._evaluated(theta)
        return (run_.y - self.measured) * self.weights * self.multipliers(run_)[0]

    def solve(self, theta0: np.ndarray, lo: np.ndarray, hi: np.ndarray, max_evaluations: int) -> FitResult:
        from scipy.optimize import least_squares
        scale = np.where(theta0 != 0, np.abs(theta0), np.where(np.isfinite(hi - lo), hi - lo, 1.0))
        fun = lambda u: self.residual(u * scale)  # noqa: E731
        opts = dict(bounds=(lo / scale, hi / scale), method="trf", x_scale=1.0, diff_step=1e-6,
                    xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=max_evaluations)
        u0 = np.clip(theta0 / scale, lo / scale, hi / scale)
        self.probe(u0 * scale, 1e-3 * scale, hi)
        sol = least_squares(fun, u0, **opts)
        theta = sol.x * scale
        return self.result(theta, theta0, lo, hi, sol, max_evaluations)

    def probe(self, theta: np.ndarray, step: np.ndarray, hi: np.ndarray) -> None:
        """One simulation a little away from the start, for two things. Quantities no fitted
        parameter changes (a recorded input displacement) are left out: they hold no
        information, and a noiseless one would get an unbounded weight (an error if the
        caller chose them, or if nothing is left). And the event groups whose instants stay
        put (to 1e-9 s) are the fixed ones: their samples are not reweighted."""
        probe = theta + step * (1 + np.arange(theta.size)) / theta.size
        probe = np.where(probe < hi, probe, theta - step * (1 + np.arange(theta.size)) / theta.size)
        r0, r1 = self._evaluated(theta), self._evaluated(probe)
        tol = 1e-9 * max(1.0, float(np.max(np.abs(self.rec.times))))
        self.fixed = {g for g, ts in r0.events.items()
                      if len(r1.events.get(g, [])) == len(ts)
                      and np.max(np.abs(np.array(r1.events[g]) - np.array(ts))) <= tol}
        y0, y1 = r0.y, r1.y
        n = self.rec.times.size
        dead = [q for k, q in enumerate(self.quantities)
                if np.max(np.abs(y1[k * n:(k + 1) * n] - y0[k * n:(k + 1) * n]))
                <= 1e-12 * max(float(np.max(np.abs(y0[k * n:(k + 1) * n]))), 1e-300)]
        if not dead:
            return
        if self.chosen or len(dead) == len(self.quantities):
            raise AnalysisError(f"no fitted parameter ({', '.join(self.names)}) changes {', '.join(dead)}; fit "
                                f"parameters that act on the recorded quantities, or leave those out")
        keep = [k for k, q in enumerate(self.quantities) if q not in dead]
        self.notes.append(f"left out {', '.join(dead)}: no fitted parameter changes it")
        self.quantities = [self.quantities[k] for k in keep]
        rows = np.concatenate([np.arange(k * n, (k + 1) * n) for k in keep])
        self.measured, self.weights = self.measured[rows], self.weights[rows]
        self.noise = {q: self.noise[q] for q in self.quantities}
        self.units = {q: self.units[q] for q in self.quantities}
        self._cache.clear()

    def jacobian(self, theta: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Central differences of the weighted residuals; one-sided next to a bound (bounds
        themselves are never evaluated: a value of 0 may be outside an open range)."""
        J = np.empty((self.measured.size, theta.size))
        for j in range(theta.size):
            h = JACOBIAN_STEP * (abs(theta[j]) or 1.0)
            up, down = theta.copy(), theta.copy()
            can_up, can_down = theta[j] + h < hi[j], theta[j] - h > lo[j]
            up[j] += h if can_up else 0.0
            down[j] -= h if can_down else 0.0
            if not (can_up or can_down):
                J[:, j] = 0.0
                continue
            r_up = self.residual(up) if can_up else self.residual(theta)
            r_down = self.residual(down) if can_down else self.residual(theta)
            J[:, j] = (r_up - r_down) / (up[j] - down[j])
        return J

    def result(self, theta, theta0, lo, hi, sol, max_evaluations: int) -> FitResult:
        from scipy.special import chdtri, stdtrit    # chi-square and Student t quantiles (scipy.stats loads slowly)
        run_ = self._evaluated(theta)
        mult, lost = self.multipliers(run_)
        y = run_.y
        r = (y - self.measured) * self.weights * mult
        n, p = r.size, theta.size
        dof = int(round(n - lost)) - p                # samples at a jump fit any value in between
        if dof <= 0:
            raise AnalysisError(f"fit: {int(round(n - lost))} samples away from switching instants cannot fit {p} "
                                f"parameters; record more samples")
        chi2 = float(r @ r)
        wrms = math.sqrt(chi2 / dof)
        limit = max(GOODNESS_RATIO, math.sqrt(float(chdtri(dof, GOODNESS_LEVEL)) / dof))
        J = self.jacobian(theta, lo, hi)
        warnings = list(self.notes)
        cov = _covariance(J, chi2 / dof, self.names, warnings)
        stderr = np.sqrt(np.clip(np.diag(cov), 0, None))
        stderr = np.where(np.isnan(np.diag(cov)), np.nan, stderr)
        q = float(stdtrit(dof, 0.975))
        est = {}
        for j, name in enumerate(self.names):
            est[name] = Estimate(float(theta[j]), float(stderr[j]),
                                 (float(theta[j] - q * stderr[j]), float(theta[j] + q * stderr[j])), float(theta0[j]))
            tol = 1e-6 * max(abs(theta[j]), abs(theta0[j]), 1e-300)
            if theta[j] - lo[j] <= tol or hi[j] - theta[j] <= tol:
                warnings.append(f"{name} ended at a bound of its range [{lo[j]:g}, {hi[j]:g}]; its interval "
                                f"is not reliable")
        status = "fit"
        if sol.status == 0:
            status = "not converged"
            warnings.append(f"not a fit: the optimiser used its {max_evaluations} evaluations (max_evaluations, "
                            f"--max-evaluations) before converging; the values are the best so far")
        elif sol.status < 0:
            status = "not converged"
            warnings.append(f"not a fit: the optimiser stopped before converging ({sol.message}); the values are "
                            f"the best so far")
        if wrms > limit:
            status = "poor fit" if status == "fit" else status
            others = [c for c in self.rec.columns if c not in self.quantities]
            more = (f"fit more of the record's quantities ({', '.join(others)})" if others else
                    "record and fit more quantities (a speed or a voltage beside the force)")
            warnings.append(f"not a fit: the weighted residual is {wrms:.3g} times the noise level (at most "
                            f"{limit:.3g}: chi-square test at {GOODNESS_LEVEL:g}, or {GOODNESS_RATIO:g} for the "
                            f"noise estimate's own error); the values are the best found and their intervals mean "
                            f"nothing. {more[0].upper() + more[1:]}, or start from the values of a linear fit "
                            f"(--fourier, or a netlist without the switches)")
        n_t = self.rec.times.size
        fitted = {q_: y[k * n_t:(k + 1) * n_t] for k, q_ in enumerate(self.quantities)}
        return FitResult(self.net.name, est, list(self.quantities), self.rec.times,
                         {q_: self.rec.columns[q_] for q_ in self.quantities}, fitted, cov, dof, self.start,
                         self.evaluations, status == "fit", str(sol.message), warnings,
                         noise=dict(self.noise), units=dict(self.units), weighted_residual_rms=wrms,
                         goodness_limit=limit, status=status)


def _covariance(J: np.ndarray, sigma2: float, names: list[str], warnings: list[str]) -> np.ndarray:
    """sigma^2 (J^T J)^-1 through the SVD of the column-scaled J; NaN for directions the record
    does not determine (a parameter that changes no fitted quantity, or two that trade off)."""
    norms = np.linalg.norm(J, axis=0)
    D = np.where(norms > 0, 1.0 / np.where(norms > 0, norms, 1.0), 0.0)
    U, S, Vt = np.linalg.svd(J * D, full_matrices=False)
    keep = S > 1e-8 * (S[0] if S.size else 0.0)
    inv = (Vt[keep].T / S[keep] ** 2) @ Vt[keep]
    cov = sigma2 * D[:, None] * inv * D[None, :]
    if not keep.all() or np.any(norms == 0):
        null = np.abs(Vt[~keep]).max(axis=0) > 1e-3 if (~keep).any() else np.zeros(len(names), bool)
        bad = [n for n, z, b in zip(names, norms == 0, null) if z or b]
        warnings.append(f"the record does not determine {', '.join(bad)} (no effect on the fitted quantities, "
                        f"or parameters that trade off exactly); their intervals are undefined")
        for j, is_bad in enumerate(n in bad for n in names):
            if is_bad:
                cov[j, :] = cov[:, j] = np.nan
    return cov
