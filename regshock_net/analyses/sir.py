"""Source, isolator and receiver: the mobility toolkit of thesis chapter 6 (section 6.2).

A network is split into three parts that meet at two nodes:

    source (its own driving source, e.g. road + tyre + wheel mass)  --  node S (e.g. wheel)
    isolator (a two-terminal sub-network between S and R, e.g. spring + damper + inerter)
    receiver (e.g. the sprung mass)                                   --  node R (e.g. body)

The split is given by naming the isolator (element names, or the name of a macro / subcircuit
instance, whose members are taken). The two nodes are the isolator nodes that the rest of the
network touches; the source is whatever hangs off S (through any node but ground) and holds
the driving source, the receiver whatever hangs off R. Both can also be listed explicitly.

Mobilities (across / flow, force-current analogy; every source zeroed):

* Y_S: the source seen at (S, ground); Y_I: the isolator alone seen at (S, R); Y_R: the
  receiver seen at (R, ground).

and the chapter 6 quantities, each a ``FrequencyResponse`` (symbolic, numeric, LaTeX):

* ``load_ratio`` (Y_R + Y_I) / Y_S (Figure 6-5a) and the verdict per frequency: a velocity
  source where |(Y_R + Y_I)/Y_S| >= 10, a force source where it is <= 0.1, mixed between;
* ``velocity_ratio`` V_us / V_free = 1 / (1 + Y_S/(Y_R + Y_I)) (eq 6-9, Figure 6-5b);
* ``force_ratio`` F_I / F_b = 1 / (1 + (Y_R + Y_I)/Y_S) (eq 6-11, Figure 6-5c);
* ``free_transmissibility`` T = V_free / V_o (eq 6-19), V_o the across of the driving source
  (the road velocity; for a displacement source s X);
* ``transmissibility`` V_r / V_o = T / (1 + (Y_S + Y_I)/Y_R) (eq 6-20, Figure 6-8b);
* ``relative_velocity`` (V_us - V_r) / V_o = T / (1 + (Y_R + Y_S)/Y_I) (eq 6-28);
* ``harvested_power(f, amplitude)`` = c_e |V_o|^2 |(V_us - V_r)/V_o|^2 / 2 (eq 6-30, Figure
  6-11), c_e the summed conductance of the harvesting dampers (default: every damper of the
  isolator), V_o an amplitude (peak) so the result is a mean power.

The thesis's eqs 6-12 and 6-13 print impedance and mobility mixed up (6-13 adds the
mobilities of the tyre and of the wheel mass, which act in parallel); the forms used here are
those of its Appendix A(iv): Z_I = k/(j w) + c + j w b, Z_S = (k_t - w^2 m_us)/(j w), i.e.
Y_I = 1/Z_I and Y_S = j w / (k_t - w^2 m_us) for the quarter car. They are not typed in:
they come out of the network.

``direct_*`` give the same ratios from the whole network solved at once (no split), which
checks that the split is what eqs 6-4 to 6-6 assume.
"""
from __future__ import annotations

import math
from typing import Iterable, Mapping, Sequence

import networkx as nx
import numpy as np

from ..core.elements import GROUND, Kind
from ..core.errors import AnalysisError
from .frequency import FrequencyAnalysis, FrequencyResponse

__all__ = ["SourceIsolatorReceiver", "verdict", "VELOCITY", "FORCE", "MIXED"]

VELOCITY, FORCE, MIXED = "velocity", "force", "mixed"


def verdict(load_ratio_magnitude, high: float = 10.0, low: float = 0.1) -> np.ndarray:
    """'velocity' where |(Y_R + Y_I)/Y_S| >= high, 'force' where <= low, else 'mixed'."""
    r = np.asarray(load_ratio_magnitude, dtype=float)
    out = np.full(r.shape, MIXED, dtype=object)
    out[r >= high] = VELOCITY
    out[r <= low] = FORCE
    return out


def _names(x) -> list[str]:
    if x is None:
        return []
    if isinstance(x, str):
        return [n.strip() for n in x.split(",") if n.strip()]
    return [str(n) for n in x]


class SourceIsolatorReceiver:
    """The chapter 6 split of a network (see the module doc).

    network: Network / Netlist / Model; isolator: element or macro names (list or 'a,b,c');
    nodes: (S, R) to fix the two junction nodes (default: inferred); source / receiver:
    explicit element lists (default: inferred); input: the driving source (default: the only
    source in the source part); harvester: the damper(s) whose power eq 6-30 gives (default:
    every damper/conductance of the isolator); mode, overrides, omit: as for
    ``FrequencyAnalysis`` (omit e.g. the inerter for the plain car).
    """

    def __init__(self, network, isolator, nodes: Sequence[str] | str | None = None, *,
                 source: Iterable[str] | str | None = None, receiver: Iterable[str] | str | None = None,
                 input: str | None = None, harvester: Iterable[str] | str | None = None,
                 mode=None, overrides: Mapping[str, float] | None = None, omit=None):
        self.full = FrequencyAnalysis(network, mode, overrides, omit=omit)
        fa = self.full
        present = {e.name: e for e in fa.elements}
        iso = [n for n in fa.expand_names(isolator) if n in present]
        if not iso:
            raise AnalysisError("the isolator is empty: name its elements (or its macro)")
        self.isolator_elements = iso
        rest = [e for e in fa.elements if e.name not in iso]
        iso_nodes = {n for name in iso for n in present[name].nodes if n != GROUND}
        touched = {n for e in rest for n in e.nodes if n != GROUND}
        if nodes is not None:
            parts = _names(nodes)
            if len(parts) != 2:
                raise AnalysisError(f"nodes: give the source and receiver junctions as S,R; got '{nodes}'")
            junctions = parts
            for n in junctions:
                if n not in iso_nodes:
                    raise AnalysisError(f"node '{n}' is not a terminal of the isolator "
                                        f"({', '.join(sorted(iso_nodes))})")
        else:
            junctions = sorted(iso_nodes & touched, key=fa.nodes.index)
            if len(junctions) != 2:
                raise AnalysisError(f"the isolator ({', '.join(iso)}) must meet the rest of the network at two "
                                    f"nodes; it meets it at {', '.join(junctions) or 'none'} (name them with "
                                    f"nodes=S,R)")
        # the parts hanging off each junction (connectivity through any node but ground)
        g = nx.Graph()
        for e in rest:
            ns = [n for n in e.nodes if n != GROUND]
            g.add_node(e.name)
            for n in ns:
                g.add_edge(e.name, ("node", n))
        comp_of = {}
        for i, comp in enumerate(nx.connected_components(g)):
            for x in comp:
                comp_of[x] = i
        side = {}
        for j in junctions:
            side[j] = {x for x, c in comp_of.items() if c == comp_of.get(("node", j), -1) and isinstance(x, str)}
        a, b = junctions
        if side[a] & side[b]:
            raise AnalysisError(f"the two sides of the isolator are joined other than through it (by "
                                f"{', '.join(sorted(side[a] & side[b]))}); the split needs a two-terminal isolator")
        srcs = {n: [e for e in side[n] if present[e].has_waveform] for n in junctions}
        if nodes is None and not srcs[a] and srcs[b]:
            a, b = b, a
        self.source_node, self.receiver_node = a, b
        src_part = _names(source) if source is not None else sorted(side[a], key=list(present).index)
        rcv_part = _names(receiver) if receiver is not None else sorted(side[b], key=list(present).index)
        if source is not None:
            src_part = fa.expand_names(src_part)
        if receiver is not None:
            rcv_part = fa.expand_names(rcv_part)
        left = [e.name for e in rest if e.name not in src_part and e.name not in rcv_part]
        if left:
            raise AnalysisError(f"element(s) {', '.join(left)} belong to neither the source, the isolator nor the "
                                f"receiver; list them or omit them")
        if not rcv_part:
            raise AnalysisError(f"nothing hangs off the receiver node '{b}': the receiver is empty")
        self.source_elements, self.receiver_elements = src_part, rcv_part
        kw = dict(mode=mode, overrides=overrides)
        self._src = FrequencyAnalysis(network, elements=src_part, **kw)
        self._iso = FrequencyAnalysis(network, elements=iso, **kw)
        self._rcv = FrequencyAnalysis(network, elements=rcv_part, **kw)
        sources = self._src.sources()
        if input is None:
            if len(sources) != 1:
                raise AnalysisError(f"name the driving source (sources in the source part: "
                                    f"{', '.join(sources) or 'none'})")
            input = sources[0]
        elif input not in sources:
            raise AnalysisError(f"input '{input}' is not a source of the source part ({', '.join(sources) or 'none'})")
        self.input = input
        hv = _names(harvester) if harvester is not None else [
            b.element for b in self._iso.branches if b.kind is Kind.CONDUCTANCE]
        for h in hv:
            if h not in iso:
                raise AnalysisError(f"harvester '{h}' is not an element of the isolator")
            br = self._iso.by_name.get(h)
            if br is None or br.kind is not Kind.CONDUCTANCE or {br.a, br.b} != {a, b}:
                raise AnalysisError(f"harvester '{h}' must be a damper (conductance) across the isolator "
                                    f"terminals {a}, {b} for eq 6-30; use harvested_power_direct for others")
        self.harvesters = hv
        self._cache: dict = {}

    # --- mobilities ------------------------------------------------------------------------------
    def _get(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def Y_S(self) -> FrequencyResponse:
        """Source mobility at (S, ground), its source zeroed."""
        return self._get("Y_S", lambda: self._src.mobility((self.source_node, GROUND)).named("Y_S"))

    @property
    def Y_I(self) -> FrequencyResponse:
        """Isolator mobility between S and R (the isolator alone)."""
        return self._get("Y_I", lambda: self._iso.mobility((self.source_node, self.receiver_node)).named("Y_I"))

    @property
    def Y_R(self) -> FrequencyResponse:
        """Receiver mobility at (R, ground)."""
        return self._get("Y_R", lambda: self._rcv.mobility((self.receiver_node, GROUND)).named("Y_R"))

    @property
    def Z_S(self) -> FrequencyResponse:
        return self._get("Z_S", lambda: self._src.impedance((self.source_node, GROUND)).named("Z_S"))

    @property
    def Z_I(self) -> FrequencyResponse:
        return self._get("Z_I", lambda: self._iso.impedance((self.source_node, self.receiver_node)).named("Z_I"))

    @property
    def Z_R(self) -> FrequencyResponse:
        return self._get("Z_R", lambda: self._rcv.impedance((self.receiver_node, GROUND)).named("Z_R"))

    @property
    def source_equivalent(self):
        """Free velocity, blocked force and internal mobility/impedance of the source."""
        return self._get("eq", lambda: self._src.source_equivalent((self.source_node, GROUND), self.input))

    @property
    def input_across(self) -> FrequencyResponse:
        """V_o per unit waveform: the across of the driving source (s for a displacement)."""
        return self._get("Vo", lambda: self._src.transfer(self.input, f"{self.input}.across").named("V_o"))

    # --- chapter 6 ratios -----------------------------------------------------------------------------
    @property
    def load_ratio(self) -> FrequencyResponse:
        """(Y_R + Y_I) / Y_S (Figure 6-5a)."""
        return self._get("lr", lambda: ((self.Y_R + self.Y_I) / self.Y_S).named("(Y_R + Y_I)/Y_S"))

    @property
    def velocity_ratio(self) -> FrequencyResponse:
        """V_us / V_free = 1 / (1 + Y_S / (Y_R + Y_I)) (eq 6-9)."""
        return self._get("vr", lambda: (1 / (1 + self.Y_S / (self.Y_R + self.Y_I))).named("V_us/V_free"))

    @property
    def force_ratio(self) -> FrequencyResponse:
        """F_I / F_b = 1 / (1 + (Y_R + Y_I) / Y_S) (eq 6-11)."""
        return self._get("fr", lambda: (1 / (1 + (self.Y_R + self.Y_I) / self.Y_S)).named("F_I/F_b"))

    @property
    def isolation_ratio(self) -> FrequencyResponse:
        """(Y_S + Y_I) / Y_R (Figure 6-8a)."""
        return self._get("ir", lambda: ((self.Y_S + self.Y_I) / self.Y_R).named("(Y_S + Y_I)/Y_R"))

    @property
    def free_transmissibility(self) -> FrequencyResponse:
        """T = V_free / V_o (eq 6-19)."""
        return self._get("T", lambda: (self.source_equivalent.free_velocity / self.input_across).named("T"))

    @property
    def transmissibility(self) -> FrequencyResponse:
        """V_r / V_o = T / (1 + (Y_S + Y_I)/Y_R) (eq 6-20)."""
        return self._get("tr", lambda: (self.free_transmissibility /
                                        (1 + (self.Y_S + self.Y_I) / self.Y_R)).named("V_r/V_o"))

    @property
    def relative_velocity(self) -> FrequencyResponse:
        """(V_us - V_r) / V_o = T / (1 + (Y_R + Y_S)/Y_I) (eq 6-28)."""
        return self._get("rv", lambda: (self.free_transmissibility /
                                        (1 + (self.Y_R + self.Y_S) / self.Y_I)).named("(V_us - V_r)/V_o"))

    def harvester_conductance(self) -> float:
        """c_e: the summed conductance of the harvesting dampers, numbers bound."""
        vals = self._iso.values
        if vals is None:
            raise AnalysisError("bind the parameters to evaluate the harvested power")
        total = 0.0
        for h in self.harvesters:
            coef = self._iso.by_name[h].coef
            total += float(coef.xreplace(vals)) if hasattr(coef, "xreplace") else float(coef)
        return total

    def harvested_power(self, f_hz, amplitude: float = 1.0) -> np.ndarray:
        """Mean harvested power [W] of eq 6-30, c_e |V_o|^2 |(V_us - V_r)/V_o|^2 / 2, for a
        sinusoidal V_o of peak `amplitude` at each frequency."""
        _check_amplitude(amplitude)
        rel = self.relative_velocity.evaluate(f_hz)
        return 0.5 * self.harvester_conductance() * abs(amplitude) ** 2 * np.abs(rel) ** 2

    def harvested_power_direct(self, f_hz, amplitude: float = 1.0, elements: Iterable[str] | None = None) -> np.ndarray:
        """Mean power [W] absorbed by the harvesting elements, from the whole network solved
        at once (0.5 Re(F conj U) per element), V_o of peak `amplitude`."""
        _check_amplitude(amplitude)
        names = list(elements) if elements is not None else self.harvesters
        vo = self._direct(f"{self.input}.across").evaluate(f_hz)
        total = np.zeros(np.shape(vo))
        for h in names:
            F = self._direct(f"{h}.flow").evaluate(f_hz) / vo * amplitude
            U = self._direct(f"{h}.across").evaluate(f_hz) / vo * amplitude
            total = total + 0.5 * np.real(F * np.conj(U))
        return total

    # --- the whole network at once -------------------------------------------------------------------
    def _direct(self, quantity: str) -> FrequencyResponse:
        return self._get(("d", quantity), lambda: self.full.transfer(self.input, quantity))

    @property
    def direct_transmissibility(self) -> FrequencyResponse:
        """V_r / V_o from the whole network."""
        return self._get("dtr", lambda: (self._direct(self.receiver_node) /
                                         self._direct(f"{self.input}.across")).named("V_r/V_o (direct)"))

    @property
    def direct_velocity_ratio(self) -> FrequencyResponse:
        """V_us (whole network) / V_free (source alone)."""
        return self._get("dvr", lambda: (self._direct(self.source_node) /
                                         self.source_equivalent.free_velocity).named("V_us/V_free (direct)"))

    @property
    def direct_force_ratio(self) -> FrequencyResponse:
        """F_I (flow from S into the isolator, whole network) / F_b (source blocked)."""
        def make():
            fi = None
            for b in self._iso.branches:
                if b.kind is None:
                    continue
                sign = 1 if b.a == self.source_node else (-1 if b.b == self.source_node else 0)
                if not sign:
                    continue
                h = sign * self._direct(f"{b.name}.flow")
                fi = h if fi is None else fi + h
            if fi is None:
                raise AnalysisError("the isolator has no branch at the source node")
            return (fi / self.source_equivalent.blocked_force).named("F_I/F_b (direct)")
        return self._get("dfr", make)

    # --- tables ---------------------------------------------------------------------------------------
    def verdict(self, f_hz, high: float = 10.0, low: float = 0.1) -> np.ndarray:
        """'velocity' / 'force' / 'mixed' source at each frequency (|(Y_R+Y_I)/Y_S| >= high,
        <= low, between)."""
        return verdict(np.abs(self.load_ratio.evaluate(f_hz)), high, low)

    def crossover_hz(self, level: float, f_range: tuple[float, float] = (1e-2, 1e3), points: int = 20000) -> np.ndarray:
        """Frequencies where |(Y_R + Y_I)/Y_S| crosses `level` (e.g. 10 or 0.1)."""
        f = np.geomspace(*f_range, points)
        g = np.log(np.abs(self.load_ratio.evaluate(f))) - np.log(level)
        idx = np.nonzero(np.sign(g[1:]) != np.sign(g[:-1]))[0]
        out = []
        for i in idx:   # linear interpolation in log-log, then one secant refinement
            x0, x1 = np.log(f[i]), np.log(f[i + 1])
            x = x0 - g[i] * (x1 - x0) / (g[i + 1] - g[i])
            out.append(float(np.exp(x)))
        return np.array(out)

    def table(self, f_hz, amplitude: float = 1.0) -> dict[str, np.ndarray]:
        """Every chapter 6 quantity at the frequencies f_hz [Hz] (magnitudes; power in W)."""
        f = np.asarray(f_hz, dtype=float)
        lr = np.abs(self.load_ratio.evaluate(f))
        return {"f_Hz": f,
                "|Y_S|": np.abs(self.Y_S.evaluate(f)), "|Y_I|": np.abs(self.Y_I.evaluate(f)),
                "|Y_R|": np.abs(self.Y_R.evaluate(f)),
                "|(Y_R+Y_I)/Y_S|": lr,
                "|V_us/V_free|": np.abs(self.velocity_ratio.evaluate(f)),
                "|F_I/F_b|": np.abs(self.force_ratio.evaluate(f)),
                "|(Y_S+Y_I)/Y_R|": np.abs(self.isolation_ratio.evaluate(f)),
                "|T|": np.abs(self.free_transmissibility.evaluate(f)),
                "|V_r/V_o|": np.abs(self.transmissibility.evaluate(f)),
                "P_e [W]": self.harvested_power(f, amplitude) if self.harvesters else np.full(f.shape, np.nan),
                "source": verdict(lr)}

    def to_json(self, f_hz, amplitude: float = 1.0) -> dict:
        tab = self.table(f_hz, amplitude)
        rows = []
        for i in range(len(tab["f_Hz"])):
            rows.append({k: (str(v[i]) if k == "source" else (None if not np.isfinite(v[i]) else float(v[i])))
                         for k, v in tab.items()})
        return {"source_node": self.source_node, "receiver_node": self.receiver_node, "input": self.input,
                "source": self.source_elements, "isolator": self.isolator_elements,
                "receiver": self.receiver_elements, "harvesters": self.harvesters,
                "Y_S": self.Y_S.text(), "Y_I": self.Y_I.text(), "Y_R": self.Y_R.text(),
                "rows": rows}

    def summary(self) -> str:
        lines = [f"source   ({', '.join(self.source_elements)}) at {self.source_node}, driven by {self.input}",
                 f"isolator ({', '.join(self.isolator_elements)}) between {self.source_node} and {self.receiver_node}",
                 f"receiver ({', '.join(self.receiver_elements)}) at {self.receiver_node}",
                 f"Y_S(s) = {self.Y_S.text()}", f"Y_I(s) = {self.Y_I.text()}", f"Y_R(s) = {self.Y_R.text()}"]
        return "\n".join(lines)


def _check_amplitude(amplitude: float) -> None:
    """The source amplitude V_o [m/s peak]: a finite number > 0 (AnalysisError otherwise)."""
    if isinstance(amplitude, bool) or not isinstance(amplitude, (int, float)) or not math.isfinite(amplitude) \
            or not amplitude > 0:
        raise AnalysisError(f"amplitude must be a finite peak value > 0, got {amplitude!r}")
