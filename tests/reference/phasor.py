"""Independent frequency-domain reference solver (tests only; shares no code with regshock_net).

Physics (DESIGN sections 2, 3): force-current analogy, across x = velocity / angular
velocity / voltage, through f = force / torque / current.  A two-terminal element on
[a, b] carries f from a to b and sees u = x_a - x_b; its power f*u is positive when
absorbed.  KCL: the flows leaving every non-ground node sum to zero.  'ground' (x = 0) is
the reference of every domain; one shared ground node is used.

Phasors: x(t) = Re(X exp(j w t)), so A sin(w t + p) -> -j A exp(j p) and
A cos(w t + p) -> A exp(j p).  The mean of f*u over a period is 0.5 Re(F conj(U)); distinct
frequencies are orthogonal, so mean powers add across frequencies.

The netlist is a dict {"elements": [{"name", "type", "nodes", <params>, "waveform"}]} with
every numeric field a float in SI units.  Waveforms: {"shape": "sine"|"cosine",
"amplitude", "frequency" [Hz], "phase" [rad]} or {"shape": "multisine", "components":
[{"amplitude", "frequency", "phase"}, ...]} (a sum of sines).
"""
from __future__ import annotations

import math

import numpy as np

GROUND = "ground"

# two-terminal admittances Y(w): f = Y(w) * u
_ADMITTANCE = {
    "spring": ("k", lambda p, w: p / (1j * w)),
    "torsional_spring": ("k", lambda p, w: p / (1j * w)),
    "damper": ("c", lambda p, w: p + 0j),
    "rotational_damper": ("c", lambda p, w: p + 0j),
    "inerter": ("b", lambda p, w: 1j * w * p),
    "rotational_inerter": ("b", lambda p, w: 1j * w * p),
    "mass": ("m", lambda p, w: 1j * w * p),  # inerter node -> ground
    "inertia": ("J", lambda p, w: 1j * w * p),  # inerter node -> ground
    "resistor": ("R", lambda p, w: 1.0 / p + 0j),
    "capacitor": ("C", lambda p, w: 1j * w * p),
    "inductor": ("L", lambda p, w: 1.0 / (1j * w * p)),
}
_ONE_NODE = {"mass", "inertia"}
_ACROSS_SOURCES = {"velocity_source", "angular_velocity_source", "voltage_source",
                   "displacement_source"}
_THROUGH_SOURCES = {"force_source", "torque_source", "current_source"}
# two-ports [a1, b1, a2, b2]: u2 = n u1, f1 = -n f2
_TWO_PORT_RATIO = {
    "lead_screw": lambda e: 2.0 * math.pi / float(e["l"]),
    "gear": lambda e: float(e["r"]),
    "dc_machine": lambda e: float(e["k"]),
    "linear_machine": lambda e: float(e["k"]),
}
_KNOWN = set(_ADMITTANCE) | _ACROSS_SOURCES | _THROUGH_SOURCES | set(_TWO_PORT_RATIO)


def _same(w1: float, w2: float) -> bool:
    return math.isclose(w1, w2, rel_tol=1e-9, abs_tol=1e-12)


def _components(waveform: dict) -> list[tuple[float, complex]]:
    """(omega [rad/s], phasor) of each sinusoidal component of a waveform."""
    shape = waveform.get("shape", waveform.get("type"))
    if shape in ("sine", "cosine"):
        amp = float(waveform["amplitude"])
        freq = float(waveform["frequency"])
        phase = float(waveform.get("phase", 0.0))
        ph = amp * np.exp(1j * phase) * (-1j if shape == "sine" else 1.0)
        if freq <= 0.0:
            raise ValueError(f"reference solver needs a positive frequency, got {freq}")
        return [(2.0 * math.pi * freq, complex(ph))]
    if shape == "multisine":
        comps = waveform.get("components", waveform.get("sines"))
        if not comps:
            raise ValueError("multisine without components")
        out = []
        for c in comps:
            c = dict(c)
            c.setdefault("shape", "sine")
            out += _components(c)
        return out
    raise ValueError(f"unsupported waveform shape {shape!r}")


def _source_phasor(el: dict, omega: float) -> complex:
    """Phasor of a source element's imposed quantity at omega (0 if it has no such component)."""
    total = 0j
    for w, ph in _components(el["waveform"]):
        if _same(w, omega):
            total += ph
    if el["type"] == "displacement_source":
        total *= 1j * omega  # across = d/dt of the displacement
    return total


def frequencies(netlist: dict) -> list[float]:
    """Distinct angular frequencies [rad/s] present in the sources, ascending."""
    out: list[float] = []
    for el in netlist["elements"]:
        if el.get("type") not in _KNOWN:
            raise ValueError(f"unsupported element type {el.get('type')!r} ({el.get('name')})")
        if el["type"] in _ACROSS_SOURCES | _THROUGH_SOURCES:
            for w, _ in _components(el["waveform"]):
                if not any(_same(w, v) for v in out):
                    out.append(w)
    return sorted(out)


def phasors(netlist: dict, omega: float) -> tuple[dict[str, complex], dict[str, dict]]:
    """Solve the complex MNA at one angular frequency omega [rad/s].

    Only source components at omega are active.  Returns (node_phasors, element) with
    node_phasors[node] the across phasor (ground included, = 0) and element[name] =
    {"flow", "across", "power"}: for a two-terminal element complex phasors of f (a -> b)
    and u = x_a - x_b; for a two-port tuples (port 1, port 2); "power" the mean absorbed
    power at this frequency (for a two-port the sum over both ports).
    """
    omega = float(omega)
    if not omega > 0.0:
        raise ValueError("omega must be positive")
    elements = netlist["elements"]
    nodes: list[str] = []
    for el in elements:
        t = el.get("type")
        if t not in _KNOWN:
            raise ValueError(f"unsupported element type {t!r} ({el.get('name')})")
        want = 1 if t in _ONE_NODE else 4 if t in _TWO_PORT_RATIO else 2
        if len(el["nodes"]) != want:
            raise ValueError(f"{el['name']}: {t} takes {want} nodes")
        for n in el["nodes"]:
            if n != GROUND and n not in nodes:
                nodes.append(n)
    index = {n: i for i, n in enumerate(nodes)}

    # extra unknowns: the flow of every across source, the two port flows of a two-port
    extra: dict[str, int] = {}
    size = len(nodes)
    for el in elements:
        if el["type"] in _ACROSS_SOURCES:
            extra[el["name"]] = size
            size += 1
        elif el["type"] in _TWO_PORT_RATIO:
            extra[el["name"]] = size
            size += 2
    A = np.zeros((size, size), dtype=complex)
    rhs = np.zeros(size, dtype=complex)

    def node(n):
        return None if n == GROUND else index[n]

    def stamp_flow(col, a, b, sign=1.0):
        """Unknown flow in column col leaves node a and enters node b."""
        if a is not None:
            A[a, col] += sign
        if b is not None:
            A[b, col] -= sign

    def stamp_across(row, a, b, coef):
        """row += coef * (x_a - x_b)."""
        if a is not None:
            A[row, a] += coef
        if b is not None:
            A[row, b] -= coef

    for el in elements:
        t = el["type"]
        ns = [node(n) for n in el["nodes"]]
        if t in _ADMITTANCE:
            key, adm = _ADMITTANCE[t]
            y = adm(float(el[key]), omega)
            a, b = (ns[0], None) if t in _ONE_NODE else ns
            for r, s in ((a, 1.0), (b, -1.0)):
                if r is not None:
                    stamp_across(r, a, b, s * y)
        elif t in _ACROSS_SOURCES:
            k = extra[el["name"]]
            stamp_flow(k, ns[0], ns[1])
            stamp_across(k, ns[0], ns[1], 1.0)
            rhs[k] = _source_phasor(el, omega)
        elif t in _THROUGH_SOURCES:
            s = _source_phasor(el, omega)  # element flow a -> b is -s
            if ns[0] is not None:
                rhs[ns[0]] += s
            if ns[1] is not None:
                rhs[ns[1]] -= s
        else:  # two-port
            n_ratio = _TWO_PORT_RATIO[t](el)
            k1 = extra[el["name"]]
            k2 = k1 + 1
            stamp_flow(k1, ns[0], ns[1])
            stamp_flow(k2, ns[2], ns[3])
            stamp_across(k1, ns[2], ns[3], 1.0)  # u2 - n u1 = 0
            stamp_across(k1, ns[0], ns[1], -n_ratio)
            A[k2, k1] += 1.0  # f1 + n f2 = 0
            A[k2, k2] += n_ratio

    if size == 0:
        raise ValueError("empty network")
    try:
        cond = np.linalg.cond(A)
        if not np.isfinite(cond) or cond > 1e13:
            raise np.linalg.LinAlgError(f"condition number {cond:.3g}")
        sol = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"singular network at omega={omega}: {exc}") from None

    x = {n: complex(sol[i]) for n, i in index.items()}
    x[GROUND] = 0j

    def diff(a, b):
        return x[a] - x[b]

    def pw(f, u):
        return 0.5 * float(np.real(f * np.conj(u)))

    result: dict[str, dict] = {}
    for el in elements:
        t, nm = el["type"], el["name"]
        if t in _TWO_PORT_RATIO:
            k1 = extra[nm]
            f = (complex(sol[k1]), complex(sol[k1 + 1]))
            u = (diff(*el["nodes"][0:2]), diff(*el["nodes"][2:4]))
            result[nm] = {"flow": f, "across": u, "power": pw(f[0], u[0]) + pw(f[1], u[1])}
            continue
        a, b = (el["nodes"][0], GROUND) if t in _ONE_NODE else el["nodes"]
        u = diff(a, b)
        if t in _ADMITTANCE:
            key, adm = _ADMITTANCE[t]
            f = adm(float(el[key]), omega) * u
        elif t in _ACROSS_SOURCES:
            f = complex(sol[extra[nm]])
        else:
            f = -_source_phasor(el, omega)
        result[nm] = {"flow": complex(f), "across": u, "power": pw(f, u)}
    return x, result


def steady_state(netlist: dict) -> dict[float, tuple[dict[str, complex], dict[str, dict]]]:
    """{omega: phasors(netlist, omega)} for every distinct source frequency."""
    return {w: phasors(netlist, w) for w in frequencies(netlist)}


def steady_state_powers(netlist: dict) -> dict[str, float]:
    """Mean absorbed power of every element in the periodic steady state [W]."""
    total = {el["name"]: 0.0 for el in netlist["elements"]}
    for _, (_, elems) in steady_state(netlist).items():
        for nm, d in elems.items():
            total[nm] += d["power"]
    return total
