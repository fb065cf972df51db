"""The data side of identification: measured records and their checks, fitted results,
record columns as source waveforms, and the chapter 5 Fourier-fundamental estimate of a
damper-inerter-Coulomb device (thesis eq 5-1).

A record is a time column ``t`` [s] and measured quantities named as ``simulate`` names them
(``load_cell.flow``, ``load.across``, ``x.x``), in SI units. Every check raises a
``RecordError`` naming the record (file and line where it came from a file), what is wrong and
how to fix it.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.waveforms import Multisine, Sine, Table, Waveform, common_period
from ..sim.trajectory import Trajectory

TIME = "t"


class RecordError(AnalysisError):
    """A measured record that cannot be used: unsorted or repeated times, NaN, too short, a
    column the network does not have, a cell that is not a number."""


@dataclass
class Record:
    """Samples of measured quantities: ``times`` [s] and ``columns`` {quantity: values} (SI).
    ``source`` names the origin in messages (a file); ``lines[i]`` is the file line of row i."""
    times: np.ndarray
    columns: dict[str, np.ndarray]
    source: str = "record"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        self.times = _numbers(self.times, TIME, self.source)
        self.columns = {str(k): _numbers(v, str(k), self.source) for k, v in self.columns.items()}
        check_record(self)

    @property
    def span(self) -> float:
        """Duration the record covers [s]: first to last sample plus one sampling interval
        (N samples at dt cover N dt)."""
        return float(self.times[-1] - self.times[0] + np.median(np.diff(self.times)))

    def where(self, row: int) -> str:
        """'file:line' (or 'row N') of a row, for messages."""
        if self.lines is not None:
            return f"{self.source}:{int(self.lines[row])}"
        return f"{self.source} row {row + 1}"


def _numbers(values: Any, name: str, source: str) -> np.ndarray:
    try:
        out = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise RecordError(f"{source}: column '{name}' holds values that are not numbers") from None
    if out.ndim != 1:
        raise RecordError(f"{source}: column '{name}' must be one-dimensional, got shape {out.shape}")
    return out


def as_record(data: Any) -> Record:
    """A Record from a Record, a mapping {'t': times, quantity: values} or a pandas DataFrame
    (a 't' column, or an index named 't')."""
    if isinstance(data, Record):
        return data
    columns = getattr(data, "columns", None)
    if columns is not None and hasattr(data, "index"):            # a DataFrame
        cols = {str(c): np.asarray(data[c]) for c in columns}
        if TIME not in cols and getattr(data.index, "name", None) == TIME:
            cols[TIME] = np.asarray(data.index)
        data = cols
    if not isinstance(data, Mapping):
        raise RecordError(f"a record is a mapping {{'t': times, quantity: values}}, a pandas DataFrame or "
                          f"regshock_net.io.records.read_record(path); got {type(data).__name__}")
    if TIME not in data:
        raise RecordError(f"the record has no time column 't' (columns: {', '.join(map(str, data)) or 'none'})")
    return Record(data[TIME], {str(k): v for k, v in data.items() if k != TIME})


def check_record(rec: Record) -> None:
    """Rows, equal lengths, finite values, strictly increasing time."""
    n = rec.times.size
    if not rec.columns:
        raise RecordError(f"{rec.source}: the record has a time column but no measured quantity; add columns "
                          f"named as simulate names quantities (load_cell.flow, load.across, x.x)")
    if n < 2:
        raise RecordError(f"{rec.source}: the record has {n} row(s); a fit needs many samples over at least "
                          f"one period of the input")
    for name, col in rec.columns.items():
        if col.size != n:
            raise RecordError(f"{rec.source}: column '{name}' has {col.size} values but 't' has {n}")
    if rec.lines is not None and len(rec.lines) != n:
        rec.lines = None
    for name, col in [(TIME, rec.times), *rec.columns.items()]:
        bad = ~np.isfinite(col)
        if bad.any():
            i = int(np.argmax(bad))
            raise RecordError(f"{rec.where(i)}: column '{name}' is {col[i]} (not a finite number); remove or "
                              f"fill the row ({int(bad.sum())} such cell(s) in the column)")
    check_scale(rec)
    steps = np.diff(rec.times)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        what = "repeats" if steps[i - 1] == 0 else "goes back"
        raise RecordError(f"{rec.where(i)}: time {what} (t = {rec.times[i]:.9g} s after {rec.times[i - 1]:.9g} s); "
                          f"times must increase strictly: sort the record by t and drop duplicate rows")


SCALE_LIMIT = 1e150      # |t| and |values| at most this, and a nonzero column's largest at least 1 / this


def check_scale(rec: Record) -> None:
    """Times and values whose squares and sums of squares stay finite and normal: a record
    of 1e300 (or 1e-300) would give an infinite (or vanishing) cost that looks converged."""
    for name, col in [(TIME, rec.times), *rec.columns.items()]:
        big = float(np.max(np.abs(col)))
        if big > SCALE_LIMIT or 0 < big < 1 / SCALE_LIMIT:
            i = int(np.argmax(np.abs(col)))
            raise RecordError(f"{rec.where(i)}: column '{name}' reaches {col[i]:.6g}, outside the range a fit can "
                              f"square (magnitudes from {1 / SCALE_LIMIT:g} to {SCALE_LIMIT:g}); record in SI units")


def check_quantities(rec: Record, names: Sequence[str], known: Sequence[str]) -> None:
    """Each name is a record column and a quantity of the network (nearest names otherwise)."""
    for name in names:
        if name not in rec.columns:
            raise RecordError(f"{rec.source}: no column '{name}' (columns: {', '.join(rec.columns)})")
        if name not in known:
            close = difflib.get_close_matches(name, list(known), 4, 0.5)
            hint = f"; nearest: {', '.join(close)}" if close else ""
            raise RecordError(f"{rec.source}: column '{name}' names no quantity of the network{hint} (columns "
                              f"are named as simulate names them: NODE (NODE.v), NODE.x, NODE.a, ELEMENT.flow, ELEMENT.across)")


def quantity_names(model) -> list[str]:
    """Every quantity a simulation of `model` (a sim.model.Model) reports, as ``simulate``
    names them, with each macro's total power and stored energy."""
    names = Trajectory(model, [], [], {}, 0.0, 1.0).quantity_names()
    return (names + [f"{n}.{w}" for n in model.nodes for w in ("v", "a", "acceleration")]
            + [f"{m}.{w}" for m in model.macro_members for w in ("power", "stored")])


def fitted_quantities(model, rec: Record, quantities: Sequence[str] | None, inputs: Mapping[str, str]) -> list[str]:
    """The record columns to fit: `quantities`, else every column no source is driven by;
    each must name a quantity of the model (nearest names otherwise)."""
    chosen = list(quantities) if quantities is not None else [c for c in rec.columns if c not in inputs.values()]
    if not chosen:
        raise RecordError(f"{rec.source}: no column left to fit (every column drives an input)")
    check_quantities(rec, chosen, quantity_names(model))
    return chosen


NOISE_ORDER = 4          # the noise scale is the MAD of the record's 4th differences
NOISE_FLOOR = 1e-9       # ... but at least this fraction of the column's spread (a noiseless column)
NOISE_ESTIMATOR = "MAD of 4th differences / sqrt(70)"


def noise_level(values: np.ndarray) -> float:
    """The noise scale of a measured column [its unit], the same estimator for every column:
    the median absolute deviation of its 4th differences (x 1.4826 / sqrt(70), the standard
    deviation of independent noise). The 4th differences of a smooth signal sampled 200 times a
    period are 1e-6 of it, so the signal's own shape barely counts; a jump or a kink (a clutch
    engaging) spoils only the few differences around it, which the median ignores. At least
    1e-9 of the column's spread (a noiseless record); the spread itself for fewer than 8
    samples."""
    values = np.asarray(values, dtype=float)
    spread = float(np.std(values)) or float(np.max(np.abs(values))) or 1.0
    if values.size < 8:
        return spread
    d = np.diff(values, NOISE_ORDER)
    sigma = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / math.sqrt(math.comb(2 * NOISE_ORDER, NOISE_ORDER))
    return max(sigma, NOISE_FLOOR * spread)


_ACROSS_UNITS = {"translational": "m/s", "rotational": "rad/s", "electrical": "V"}
_X_UNITS = {"translational": "m", "rotational": "rad", "electrical": "V s"}
_FLOW_UNITS = {"translational": "N", "rotational": "N m", "electrical": "A"}
_ACCEL_UNITS = {"translational": "m/s^2", "rotational": "rad/s^2", "electrical": "V/s"}


def quantity_unit(model, name: str) -> str:
    """The SI unit of a quantity as ``simulate`` names it ('' where unknown)."""
    from ..core.quantities import (ACCELERATION_WHATS, BRANCH_WHATS, ENERGY_WHATS, QUANTITY_WHATS,
                                   canonical_quantity, resolve_quantity, split_quantity_name)
    try:
        domains = model.network.node_domains(model.env)
        name = canonical_quantity(name, domains)        # NODE.v is NODE, NODE.acceleration NODE.a
        base, what = split_quantity_name(name, ACCELERATION_WHATS, domains)
        if what is not None and base in domains:
            return _ACCEL_UNITS.get(domains[base], "")
        base, what = split_quantity_name(name, QUANTITY_WHATS, domains)
        if name in domains:
            return _ACROSS_UNITS.get(domains[name], "")
        if what == "x" and base in domains:
            return _X_UNITS.get(domains[base], "")
        if what in ENERGY_WHATS:
            return "W" if what == "power" else "J"
        q = resolve_quantity(name, domains, model.element_of, whats=BRANCH_WHATS)
        domain = model.element_of[q.element].domains[0] if q is not None and q.element else ""
    except (KeyError, AttributeError, IndexError, ValueError):
        return ""
    return {"flow": _FLOW_UNITS, "across": _ACROSS_UNITS}.get(what, {}).get(domain, "")


def check_covers_period(rec: Record, period: float | None, what: str = "the input") -> None:
    """The record must span at least one period of a periodic input."""
    if period is None or not math.isfinite(period):
        return
    if rec.span < period * (1 - 1e-9):
        raise RecordError(f"{rec.source}: the record spans {rec.span:.6g} s, less than one period of {what} "
                          f"({period:.6g} s); record at least one full period (better several)")


# --- fitted results ------------------------------------------------------------------------------------

@dataclass
class Estimate:
    """A fitted parameter [SI]: value, standard error and 95 % confidence interval."""
    value: float
    stderr: float
    ci95: tuple[float, float]
    initial: float


@dataclass
class FitResult:
    """Outcome of ``fit``; ``fitted[q]`` is the simulation at the record's times.

    ``converged`` is True only for a fit: the optimiser converged and the residuals pass the
    goodness-of-fit test (``status`` 'fit'); otherwise ``status`` says why ('not converged':
    the evaluation budget ran out; 'poor fit': the residuals are well above the noise) and the
    values are the best found, not a fit. ``noise[q]`` is the record's noise scale of each
    quantity [its unit, ``units[q]``], the residuals' weights are 1 / noise, and
    ``weighted_residual_rms`` is the RMS of the weighted residuals (dimensionless: 1 at the
    noise level), tested against ``goodness_limit``."""
    model: str
    parameters: dict[str, Estimate]
    quantities: list[str]
    times: np.ndarray
    measured: dict[str, np.ndarray]
    fitted: dict[str, np.ndarray]
    covariance: np.ndarray
    dof: int
    start: str
    evaluations: int
    converged: bool
    message: str
    warnings: list[str] = field(default_factory=list)
    noise: dict[str, float] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    weighted_residual_rms: float = math.nan
    goodness_limit: float = math.nan
    status: str = "fit"

    @property
    def values(self) -> dict[str, float]:
        return {k: e.value for k, e in self.parameters.items()}

    @property
    def residuals(self) -> dict[str, float]:
        """RMS of measured - fitted per quantity [the quantity's unit, ``units[q]``]."""
        return {q: float(np.sqrt(np.mean((self.measured[q] - self.fitted[q]) ** 2))) for q in self.quantities}

    @property
    def residual_rms(self) -> float:
        """RMS of measured - fitted of the one fitted quantity [its unit]; with several
        quantities there is no single one (their units differ): see ``residuals`` and
        ``weighted_residual_rms``."""
        if len(self.quantities) != 1:
            raise AttributeError(f"residual_rms: {len(self.quantities)} quantities in different units are fitted; "
                                 f"use residuals[q] (per quantity) or weighted_residual_rms (in noise units)")
        return self.residuals[self.quantities[0]]

    def correlation(self) -> np.ndarray:
        s = np.sqrt(np.clip(np.diag(self.covariance), 0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(s, s)

    def to_json(self) -> dict:
        """The object `regshock fit --json` prints (SI units; null where undefined)."""
        num = lambda x: float(x) if math.isfinite(x) else None  # noqa: E731
        params = {k: {"value": num(e.value), "stderr": num(e.stderr), "ci95": [num(e.ci95[0]), num(e.ci95[1])],
                      "initial": num(e.initial)} for k, e in self.parameters.items()}
        corr = self.correlation()
        single = self.residuals[self.quantities[0]] if len(self.quantities) == 1 else None
        return {"model": self.model, "status": self.status, "fit": self.status == "fit", "parameters": params,
                "quantities": list(self.quantities),
                "residuals": {q: {"rms": r, "unit": self.units.get(q, ""), "noise": num(self.noise.get(q, math.nan)),
                                  "samples": int(self.times.size)} for q, r in self.residuals.items()},
                "residual_rms": single, "weighted_residual_rms": num(self.weighted_residual_rms),
                "goodness_limit": num(self.goodness_limit), "noise_estimator": NOISE_ESTIMATOR,
                "correlation": [[num(v) for v in row] for row in corr],
                "samples": int(self.times.size), "dof": self.dof, "start": self.start,
                "evaluations": self.evaluations, "converged": self.converged, "message": self.message,
                "warnings": list(self.warnings)}


# --- record columns as source waveforms -------------------------------------------------------------

DEFAULT_HARMONICS = 8


def harmonic_waveform(rec: Record, column: str, period: float, harmonics: int = DEFAULT_HARMONICS) -> Multisine:
    """The column fitted (least squares) by a constant and `harmonics` harmonics of 1/period:
    smooth, with exact derivatives (a displacement record drives an inerter correctly)."""
    check_covers_period(rec, period, f"the source driven by '{column}'")
    if not isinstance(harmonics, int) or not 1 <= harmonics <= 200:
        raise RecordError(f"harmonics must be a whole number from 1 to 200, got {harmonics!r}")
    need = 2 * harmonics + 1
    if rec.times.size < 2 * need:
        raise RecordError(f"{rec.source}: {rec.times.size} samples cannot resolve {harmonics} harmonics of "
                          f"'{column}' (need at least {2 * need}); use fewer harmonics or a longer record")
    omega = 2 * math.pi / period
    basis = [np.ones_like(rec.times)]
    for k in range(1, harmonics + 1):
        basis += [np.sin(k * omega * rec.times), np.cos(k * omega * rec.times)]
    coef = np.linalg.lstsq(np.column_stack(basis), rec.columns[column], rcond=None)[0]
    comps = [Sine(amplitude=float(math.hypot(coef[2 * k - 1], coef[2 * k])), frequency=k / period,
                  phase=float(math.atan2(coef[2 * k], coef[2 * k - 1]))) for k in range(1, harmonics + 1)]
    return Multisine(components=comps, offset=float(coef[0]))


def table_waveform(rec: Record, column: str) -> Table:
    """The column as a piecewise-linear table (exact between samples; held outside)."""
    return Table(times=rec.times, values=rec.columns[column])


def input_waveform(rec: Record, column: str, current: Waveform, order: int,
                   harmonics: int = DEFAULT_HARMONICS) -> Waveform:
    """The waveform a source takes from a record column: harmonics of the period of the
    source's netlist waveform when it has one, else a table. A source acting through a
    derivative (order >= 1: a displacement source) needs the harmonic form, since a table's
    slope jumps at every sample (an impulse through every inerter)."""
    if rec.columns.get(column) is None:
        raise RecordError(f"{rec.source}: no column '{column}' to drive a source with (columns: "
                          f"{', '.join(rec.columns)})")
    period = _period(current)
    if period is not None:
        return harmonic_waveform(rec, column, period, harmonics)
    if order >= 1:
        raise RecordError(f"a source driven through its derivative (a displacement source) needs a periodic "
                          f"netlist waveform whose period the record column '{column}' is fitted with; a table "
                          f"of samples would jump in velocity at every sample")
    return table_waveform(rec, column)


def _period(w: Waveform) -> float | None:
    if not w.analytic:
        return None
    sines, _ = w.terms()
    T = common_period([s.omega for s in sines if s.omega > 0 and s.amplitude != 0])
    return T if T is not None and math.isfinite(T) else None


# --- chapter 5: Fourier fundamental of the blocked force ------------------------------------------------

ZERO_VELOCITY_BAND = 0.2      # samples with |v| below this fraction of the velocity amplitude


@dataclass
class FourierFit:
    """Damper-inerter-Coulomb estimate F = b a + c_v v + f_c sgn(v) (thesis eq 5-1) from the
    fundamental of the blocked force at `frequency` [Hz]."""
    frequency: float
    velocity_amplitude: float      # V [m/s]
    equivalent_damping: float      # [N s/m]: force fundamental in phase with velocity / V (friction included)
    fundamental_inertance: float   # [kg]: force fundamental in phase with acceleration / (omega V)
    inertance: float               # b [kg], with the friction's own share of the fundamental removed
    damping: float                 # c_v [N s/m], likewise
    friction: float                # f_c [N]: from the force at zero velocity
    periods: int                   # whole periods used
    zero_velocity_samples: int

    def to_json(self) -> dict:
        return {"method": "fourier", **{k: getattr(self, k) for k in self.__dataclass_fields__}}


def fundamental(times: np.ndarray, values: np.ndarray, omega: float) -> tuple[complex, float]:
    """(complex amplitude A, mean) with values ~ mean + Re(A exp(j omega t)), by least squares."""
    M = np.column_stack([np.ones_like(times), np.cos(omega * times), np.sin(omega * times)])
    c0, ca, cb = np.linalg.lstsq(M, values, rcond=None)[0]
    return complex(ca, -cb), float(c0)


def fourier_fit(record: Any, force: str, frequency: float, *, displacement: str | None = None,
                velocity_amplitude: float | None = None, velocity_phase: float = 0.0) -> FourierFit:
    """Chapter 5's procedure: the fundamental of the force column `force` [N] over whole periods
    at `frequency` [Hz] splits into a part in phase with velocity (equivalent damping, friction
    included) and one in phase with acceleration (inertance); the friction level comes from the
    force at zero velocity once the inertial force is removed. The velocity is the derivative
    of the fundamental of the `displacement` column [m], or v = velocity_amplitude cos(2 pi f t
    + velocity_phase) [m/s] (a displacement X sin(2 pi f t + phase) has V = 2 pi f X, the same
    phase).

    A sampled square wave has a fundamental slightly out of phase with the velocity (its jumps
    fall between samples), which would leak friction into the inertance; here the friction's
    own sampled fundamental is removed, so for eq 5-1 data b, c_v and f_c come out exact on any
    sampling grid. ``equivalent_damping`` and ``fundamental_inertance`` are the raw
    (thesis) values."""
    rec = as_record(record)
    if not (isinstance(frequency, (int, float)) and math.isfinite(frequency) and frequency > 0):
        raise RecordError(f"fourier_fit: frequency must be a positive number of Hz, got {frequency!r}")
    if force not in rec.columns:
        raise RecordError(f"{rec.source}: no force column '{force}' (columns: {', '.join(rec.columns)})")
    omega = 2 * math.pi * frequency
    check_covers_period(rec, 1 / frequency, f"the {frequency:g} Hz excitation")
    periods = int(math.floor(rec.span * frequency * (1 + 1e-9)))
    dt = float(np.median(np.diff(rec.times)))
    keep = rec.times < rec.times[0] + periods / frequency - 0.5 * dt        # whole periods, N dt long
    t, F = rec.times[keep], rec.columns[force][keep]
    V1 = _velocity_phasor(rec, keep, omega, displacement, velocity_amplitude, velocity_phase)
    V = abs(V1)
    v = (V1 * np.exp(1j * omega * t)).real
    a = (1j * omega * V1 * np.exp(1j * omega * t)).real
    sgn = np.sign(v)
    near = np.abs(v) < ZERO_VELOCITY_BAND * V
    if near.sum() < 2:
        raise RecordError(f"{rec.source}: fewer than 2 samples near zero velocity; sample the record faster "
                          f"(at least 20 samples per period)")
    f_c, b, c_v = _eq_5_1(t, F, sgn, v, a, near, V1, omega)
    Z0 = fundamental(t, F, omega)[0] / V1
    return FourierFit(frequency, V, Z0.real, Z0.imag / omega, b, c_v, f_c, periods, int(near.sum()))


def _eq_5_1(t, F, sgn, v, a, near, V1, omega) -> tuple[float, float, float]:
    """(f_c, b, c_v) of F = mu + b a + c_v v + f_c sgn(v): the fundamentals give
    c_v + j omega b = (F1 - f_c S1) / V1 and mu = F0 - f_c S0 (S: sampled sgn v); near zero
    velocity mean((F - mu - b a) sgn v) = f_c + c_v mean|v|. Linear in f_c."""
    F1, F0 = fundamental(t, F, omega)
    S1, S0 = fundamental(t, sgn, omega)
    Z0, Zs = F1 / V1, S1 / V1
    G0, sig = float(np.mean(F[near] * sgn[near])), float(np.mean(sgn[near]))
    A, m = float(np.mean(a[near] * sgn[near])), float(np.mean(np.abs(v[near])))
    lhs = 1 - m * Zs.real - S0 * sig - A * Zs.imag / omega
    f_c = (G0 - F0 * sig - A * Z0.imag / omega - m * Z0.real) / lhs
    return f_c, (Z0.imag - f_c * Zs.imag) / omega, Z0.real - f_c * Zs.real


def _velocity_phasor(rec: Record, keep: np.ndarray, omega: float, displacement: str | None,
                     amplitude: float | None, phase: float) -> complex:
    if (displacement is None) == (amplitude is None):
        raise RecordError("fourier_fit needs the velocity: a displacement column or velocity_amplitude "
                          "(and velocity_phase), not both")
    if displacement is not None:
        if displacement not in rec.columns:
            raise RecordError(f"{rec.source}: no displacement column '{displacement}' (columns: "
                              f"{', '.join(rec.columns)})")
        X1, _ = fundamental(rec.times[keep], rec.columns[displacement][keep], omega)
        V1 = 1j * omega * X1
    else:
        if not (math.isfinite(amplitude) and math.isfinite(phase)):
            raise RecordError("fourier_fit: velocity_amplitude and velocity_phase must be finite")
        V1 = amplitude * complex(math.cos(phase), math.sin(phase))
    if abs(V1) == 0:
        raise RecordError("fourier_fit: the velocity has no fundamental at this frequency (zero amplitude)")
    return V1
