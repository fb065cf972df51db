"""The faster steady state and sweep (issue 10, item 2) give the numbers of independent routes:
the periodic orbit's powers equal a long transient's last period, window energies equal a
fine Gauss-Legendre quadrature of the sampled flows and acrosses, the restricted Van Loan
integrals equal the full ones, the vectorised rows and numeric modes equal the per-quantity
ones, and a chunked sweep gives the serial rows."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.core.errors import ParameterError, TopologyError
from regshock_net.io.sweep_study import sweep
from regshock_net.sim import shooting
from regshock_net.sim.numeric_mode import NUMERIC_CACHE, numeric_mode
from regshock_net.sim.propagator import _van_loan
from regshock_net.sim.threads import single_threaded_blas
from regshock_net.sim.trajectory import _power_rows, run

from helpers import ROOT
MODELS = ROOT / "models"


def _model(name: str, overrides: dict | None = None) -> rn.Model:
    return rn.Model(rn.load_netlist(MODELS / name).network, overrides)


def _quadrature_energies(result, nodes: int = 24, piece: float = 0.01) -> dict[str, float]:
    """Window energy of every element by Gauss-Legendre on pieces of each segment, the states
    from the full propagator of the mode and the flows and acrosses from its output rows (no
    Van Loan, no restriction, no vectorised rows)."""
    traj, model = result.trajectory, result.model
    t0, t1 = result.window.t0, result.window.t1
    x, w = np.polynomial.legendre.leggauss(nodes)
    out = {el.name: 0.0 for el in model.elements}
    for seg in traj.segments:
        a, b = max(seg.t0, t0), min(seg.t1, t1)
        if b <= a:
            continue
        aug = model.augmented(seg.key)
        edges = np.linspace(a, b, max(1, int(math.ceil((b - a) / piece))) + 1)
        for lo, hi in zip(edges[:-1], edges[1:]):
            ts = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
            Z = np.array([aug.propagate(t - seg.t0, seg.z0) for t in ts]).T
            for br in aug.system.branches:
                f = np.nan_to_num(aug.output(f"{br.name}.flow")) @ Z
                u = np.nan_to_num(aug.output(f"{br.name}.across")) @ Z
                out[br.element] += 0.5 * (hi - lo) * float(np.sum(w * f * u))
    return out


def _stored_by_series(result, times) -> np.ndarray:
    """Total stored energy through the per-element 'ELEMENT.stored' series."""
    names = [f"{el}.stored" for el in result.model.store_branches]
    times = np.asarray(times, float)
    vals = result.trajectory.series(names, times)
    return np.sum([np.nan_to_num(v) for v in vals.values()], axis=0) if names else np.zeros(times.size)


# --- the periodic orbit ---------------------------------------------------------------------------

@pytest.mark.parametrize("name, overrides, periods", [
    ("mmr_rig_velocity.yaml", None, 4),                        # orbit reached in one period
    ("mmr_rig_velocity.yaml", {"c_e": 20.0, "J_g": 0.1}, 4),
    ("mmr_rig_torque.yaml", None, 60),                         # needs Newton on the period map
    ("rectifier_bridge.yaml", None, 4),                        # floating bridge in some modes
])
def test_steady_state_powers_equal_a_long_transient_last_period(name, overrides, periods):
    model = _model(name, overrides)
    ss = rn.steady_state(model)
    T = ss.period
    tr = rn.simulate(model, periods * T, average_from=(periods - 1) * T)
    got, want = ss.element_energies(), tr.element_energies()
    scale = max(abs(v) for v in want.values())
    for el, e in want.items():
        assert abs(got[el] - e) <= 1e-9 * scale, el
    assert ss.steady_state_residual < 1e-12 and ss.energy_balance_residual < 1e-12


def test_the_orbit_returns_to_its_stores_after_another_period():
    model = _model("mmr_rig_velocity.yaml", {"c_e": 3.0})
    T = model.exo.period()
    with single_threaded_blas():
        stores, traj = shooting._newton_orbit(model, T)
        names = list(stores)
        again = run(model, T, stores=dict(zip(names, shooting._store_vector(model, traj, T, names))))
    s0 = shooting._store_vector(model, traj, 0.0, names)
    s1 = shooting._store_vector(model, again, T, names)
    assert np.max(np.abs(s1 - s0)) <= 1e-12 * np.max(np.abs(s0))


def test_residual_is_the_return_of_the_stores_over_their_largest_sample():
    """On a trajectory that is not periodic (one period from rest) the residual is O(1); it
    equals |w (s(T) - s(0))| / max |w s(t)| over the 65 window samples, each state propagated
    alone, with w = sqrt(|C|) per store (so that w s holds sqrt(2 x energy) in each entry)."""
    model = _model("mmr_rig_torque.yaml")
    T = model.exo.period()
    with single_threaded_blas():
        traj = run(model, T)
    names = [b.name for bs in model.store_branches.values() for b in bs]
    stores = dict.fromkeys(names, 0.0)

    coef = {b.name: abs(model.coef(b.coef)) for bs in model.store_branches.values() for b in bs}
    w = np.sqrt([coef[n] for n in names])

    def s_at(t):
        seg = next(s for s in reversed(traj.segments) if s.t0 <= t)
        vals = model.store_values(seg.key, model.augmented(seg.key).propagate(t - seg.t0, seg.z0))
        return w * np.array([vals[n] for n in names])
    scale = max(np.linalg.norm(s_at(t)) for t in np.linspace(0, T, 65))
    want = np.linalg.norm(s_at(T) - s_at(0.0)) / scale
    got = shooting._residual(model, traj, stores, T)
    assert got > 1e-3 and got == pytest.approx(want, rel=1e-12)


def test_an_orbit_closed_to_the_bit_has_residual_zero_without_sampling(monkeypatch):
    """The velocity rig's first period from rest is its orbit: where its stores return to the
    bit the residual is 0 at any scale and the stores along it are not sampled for one; where
    they return within an ulp, they are (both happen among these c_e)."""
    seen = set()
    for c_e in (0.5, 1.0, 2.0, 3.0, 12.0):
        model = _model("mmr_rig_velocity.yaml", {"c_e": c_e})
        T = model.exo.period()
        with single_threaded_blas():
            stores, traj = shooting._newton_orbit(model, T)
        names = list(stores)
        s0, s1 = (shooting._store_vector(model, traj, t, names) for t in (0.0, T))
        closed = bool(np.array_equal(s0, s1))
        sampled = []
        with monkeypatch.context() as patch:
            patch.setattr(shooting, "store_samples", lambda *a: sampled.append(a) or [])
            got = shooting._residual(model, traj, stores, T)
        assert (got == 0.0 and not sampled) if closed else (0.0 < got < 1e-15 and sampled), c_e
        seen.add(closed)
    assert seen == {True, False}


# --- window integrals --------------------------------------------------------------------------------

@pytest.mark.parametrize("name, kind", [
    ("mmr_rig_velocity.yaml", "steady"),
    ("rectifier_bridge.yaml", "steady"),
    ("prototype_rig.yaml", "transient"),          # coulomb friction, winding, lead screw
    ("quarter_car_mmr.yaml", "transient"),
    ("clamped_rig_linear.yaml", "steady"),
])
def test_window_energies_equal_a_fine_quadrature(name, kind):
    model = _model(name)
    if kind == "steady":
        r = rn.steady_state(model)
    else:
        T = model.exo.period()
        r = rn.simulate(model, 2.5 * T, average_from=1.2 * T)
    want = _quadrature_energies(r)
    scale = max(abs(v) for v in want.values())
    for el, e in want.items():
        assert abs(r.window.energy[el] - e) <= 1e-11 * scale, el
    # the balance from independent stored energies at the window's ends
    e0, e1 = _stored_by_series(r, [r.window.t0, r.window.t1])
    assert r.window.stored_change == pytest.approx(e1 - e0, rel=1e-12, abs=1e-13 * scale)
    assert r.energy_balance_residual < 1e-11


@pytest.mark.parametrize("name", ["mmr_rig_velocity.yaml", "prototype_rig.yaml", "quarter_car_mmr.yaml"])
def test_stored_totals_equal_the_element_stored_series(name):
    model = _model(name)
    T = model.exo.period()
    r = rn.simulate(model, 2 * T)
    times = np.sort(np.random.default_rng(1).uniform(0, 2 * T, 150))
    want = _stored_by_series(r, times)
    got = r.trajectory.stored_totals(times)
    assert np.max(np.abs(got - want)) <= 1e-13 * np.max(np.abs(want))
    uniform = np.linspace(0, 2 * T, 65)                      # the steps of one exponential
    assert np.max(np.abs(r.trajectory.stored_totals(uniform) - _stored_by_series(r, uniform))) <= \
        1e-12 * np.max(np.abs(want))


@pytest.mark.parametrize("name", ["mmr_rig_velocity.yaml", "quarter_car_mmr.yaml", "rectifier_bridge.yaml",
                                  "mmr_rig_two_harmonics.yaml"])
def test_mean_and_rms_of_nodes_and_displacements_equal_quadrature(name):
    model = _model(name)
    r = rn.steady_state(model)
    names = [n for n in model.nodes] + [f"{n}.x" for n in model.nodes]
    x, w = np.polynomial.legendre.leggauss(24)
    sums = {n: [0.0, 0.0] for n in names}
    for seg in r.trajectory.segments:
        edges = np.linspace(seg.t0, seg.t1, max(1, int(math.ceil((seg.t1 - seg.t0) / 0.01))) + 1)
        for lo, hi in zip(edges[:-1], edges[1:]):
            ts = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
            vals = r.trajectory.series(names, ts)
            for n in names:
                sums[n][0] += 0.5 * (hi - lo) * float(np.sum(w * vals[n]))
                sums[n][1] += 0.5 * (hi - lo) * float(np.sum(w * vals[n] ** 2))
    for n in names:
        mean, ms = (s / r.period for s in sums[n])
        if not np.isfinite(ms):                                # floats in some mode
            assert not np.isfinite(r.mean(n))
            continue
        assert r.mean(n) == pytest.approx(mean, rel=1e-10, abs=1e-12 * math.sqrt(ms) + 1e-300), n
        assert r.rms(n) == pytest.approx(math.sqrt(ms), rel=1e-10, abs=1e-300), n


def _modes(name: str):
    model = _model(name)
    rn.steady_state(model)
    return model, [model.augmented(k) for k in model._augmented]


@pytest.mark.parametrize("name", ["mmr_rig_velocity.yaml", "quarter_car_mmr.yaml", "rectifier_bridge.yaml",
                                  "prototype_rig.yaml", "mmr_rig_two_harmonics.yaml"])
def test_restricted_second_moment_equals_the_full_one(name):
    """On the periodic orbit, over each segment and a part of it. (Far from the forced response
    (a start from rest, a random state) the sine split's terms cancel and both routes lose
    digits alike on short windows; that is the split's conditioning, not the restriction's.)"""
    model = _model(name)
    traj = rn.steady_state(model).trajectory
    x, w = np.polynomial.legendre.leggauss(30)
    for seg in traj.segments:
        aug = model.augmented(seg.key)
        keep = _power_rows(aug).support
        for h in (seg.t1 - seg.t0, 0.3 * (seg.t1 - seg.t0)):
            full = aug.propagator.second_moment(seg.z0, h)[0]
            part = aug.propagator.second_moment(seg.z0, h, keep)[0]
            ref = full[np.ix_(keep, keep)]
            assert np.max(np.abs(part - ref)) <= 1e-12 * np.max(np.abs(ref)) + 1e-300
            quad = np.zeros_like(part)                          # and both equal a quadrature
            edges = np.linspace(0, h, 41)
            for lo, hi in zip(edges[:-1], edges[1:]):
                ts = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
                Z = np.array([aug.propagate(t, seg.z0) for t in ts]).T[keep]
                quad += 0.5 * (hi - lo) * (Z * w) @ Z.T
            assert np.max(np.abs(part - quad)) <= 1e-11 * np.max(np.abs(quad)) + 1e-300
        assert not np.any(aug.M[np.ix_(keep, np.setdiff1d(np.arange(aug.dim), keep))])    # invariant


@pytest.mark.parametrize("name", ["mmr_rig_velocity.yaml", "quarter_car_mmr.yaml", "rectifier_bridge.yaml",
                                  "prototype_rig.yaml"])
def test_vectorised_power_rows_equal_the_mode_outputs(name):
    model, augs = _modes(name)
    for aug in augs:
        rows = _power_rows(aug)
        out = np.setdiff1d(np.arange(aug.dim), rows.support)
        for k, br in enumerate(aug.system.branches):
            f = np.nan_to_num(aug.output(f"{br.name}.flow"))
            u = np.nan_to_num(aug.output(f"{br.name}.across"))
            assert np.allclose(rows.flow[k], f[rows.support], rtol=1e-14, atol=1e-14 * np.max(np.abs(f), initial=1))
            assert np.allclose(rows.across[k], u[rows.support], rtol=1e-14, atol=1e-14 * np.max(np.abs(u), initial=1))
            assert not np.any(f[out]) and not np.any(u[out])
            Q = aug.power_form(br)
            assert np.allclose(0.5 * (np.outer(rows.flow[k], rows.across[k]) + np.outer(rows.across[k], rows.flow[k])),
                               Q[np.ix_(rows.support, rows.support)], rtol=1e-13, atol=1e-13 * np.max(np.abs(Q), initial=1))


@pytest.mark.parametrize("b", [-3.0, -1e-9, 0.0, 1e-9, 2.0])
def test_scalar_van_loan_closed_form(b):
    T, z0 = 0.7, np.array([1.3])
    x, w = np.polynomial.legendre.leggauss(40)
    ts = 0.5 * T * (x + 1)
    want = 0.5 * T * np.sum(w * (np.exp(b * ts) * z0[0]) ** 2)
    P, zT = _van_loan(np.array([[b]]), np.array([1.0]), z0, T)
    assert P[0, 0] == pytest.approx(want, rel=1e-14)
    assert zT[0] == pytest.approx(math.exp(b * T) * z0[0], rel=1e-15)
    P2, _ = _van_loan(np.array([[b]]), np.array([4.0]), z0, T)            # any balancing scale: the same
    assert P2[0, 0] == pytest.approx(want, rel=1e-14)


# --- numeric modes, models, exosystems ---------------------------------------------------------------

@pytest.mark.parametrize("name", ["mmr_rig_velocity.yaml", "quarter_car_mmr.yaml", "rectifier_bridge.yaml"])
def test_numeric_mode_equals_a_direct_solve_and_its_cache_is_bounded(name):
    model, augs = _modes(name)
    for aug in augs:
        system = aug.system
        values = {s: model.values[s] * 1.37 for s in system.symbols}
        cache: dict = {}
        num = numeric_mode(system, values, cache)
        M = np.array(system.M.xreplace(values).evalf(), dtype=float)
        K = np.array(system.K.xreplace(values).evalf(), dtype=float)
        T = np.linalg.solve(M, K)
        assert np.allclose(num.T, T, rtol=1e-12, atol=1e-12 * np.max(np.abs(T)))
        for i in range(2 * NUMERIC_CACHE):
            numeric_mode(system, {s: model.values[s] * (2 + i) for s in system.symbols}, cache)
        assert len(cache[system].modes) <= NUMERIC_CACHE
        assert np.array_equal(numeric_mode(system, values, cache).T, num.T)     # evicted, recomputed alike


@pytest.mark.parametrize("path", sorted(p.name for p in MODELS.glob("*.yaml") if "spec" not in p.name))
def test_model_element_values_equal_the_network_evaluation(path):
    try:
        nl = rn.load_netlist(MODELS / path)
    except Exception:                                          # not a netlist (a catalogue)
        pytest.skip("not a netlist")
    net = nl.network
    overrides = {str(s): v * 1.1 for s, v in net.parameters.items()}
    for ov in (None, overrides):
        model = rn.Model(net, ov)
        env = net.environment(ov)
        assert model.values == net.element_values(env)
        for el in model.elements:
            assert model.numeric_params[el.name] == {p: model.values[el.symbol(p)] for p in el.values}


def test_out_of_range_values_raise_as_before():
    net = rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network
    for _ in range(2):
        with pytest.raises(ParameterError) as got:
            rn.Model(net, {"c_e": -1.0})
        with pytest.raises(ParameterError) as want:
            net.element_values(net.environment({"c_e": -1.0}))
        assert str(got.value) == str(want.value)


def test_a_failing_topology_fails_every_time():
    net = rn.Network("floating")
    net.add(rn.components.Mass("m", ["a"], m=1.0), rn.components.Damper("d", ["b", "c"], c=1.0))
    for _ in range(2):
        with pytest.raises(TopologyError):
            rn.Model(net)


def test_exosystem_shared_only_between_equal_inputs():
    net = rn.load_netlist(MODELS / "rectifier_bridge.yaml").network
    a, b = rn.Model(net, {"R_L": 2.0}), rn.Model(net, {"R_L": 3.0})
    assert a.exo is b.exo
    c = rn.Model(net, {"v_f": 0.3})
    assert c.exo is not a.exo
    for m, v_f in ((a, 0.35), (c, 0.3)):                      # every diode drop is the model's own
        drops = [ch for ch in m.exo.channels if ch not in ("shaft",)]
        assert drops and all(float(m.exo.row(ch) @ m.exo.state_at(0.0)) == pytest.approx(v_f) for ch in drops)
    r1, r2 = rn.steady_state(c), rn.steady_state(rn.load_netlist(MODELS / "rectifier_bridge.yaml",
                                                                   {"v_f": "0.3"}).network)
    assert r1.mean_power("load") == pytest.approx(r2.mean_power("load"), rel=1e-12)


# --- sweeps -------------------------------------------------------------------------------------------

def test_chunked_local_sweep_gives_the_serial_rows():
    grid = {"c_e": list(np.linspace(0.5, 20, 8)), "J_g": list(np.geomspace(0.1, 5, 6))}     # 48: 3 per task
    metrics = ["load.mean_power", "rectifier.forward.on_fraction", "steady_state_residual"]
    serial = sweep(str(MODELS / "mmr_rig_velocity.yaml"), grid=grid, metrics=metrics, executor="serial")
    local = sweep(str(MODELS / "mmr_rig_velocity.yaml"), grid=grid, metrics=metrics, executor="local", workers=2)
    rows = lambda table: [dict(zip(table, r)) for r in zip(*(list(table[c]) for c in table))]  # noqa: E731
    assert rows(local) == rows(serial)                   # a DataFrame, or a dict of lists without pandas
    assert all(s == "ok" for s in serial["status"])


# --- stores of very different sizes: the same orbit in other units ----------------------------

SCALED = """
regshock: 1
name: scaled
parameters: {b: 1, sb: sqrt(b)}
elements:
  - {name: src, type: voltage_source, nodes: [p, n], waveform: {shape: sine, amplitude: 10*sb, frequency: 50}}
  - {name: rs, type: resistor, nodes: [n, ground], R: 0.2*b}
  - {name: ls, type: inductor, nodes: [p, q], L: 2e-3*b}
BRIDGE
  - {name: c1, type: capacitor, nodes: [dc, ground], C: 470e-6/b}
  - {name: load, type: resistor, nodes: [dc, ground], R: 20*b}
"""
WITH_BRIDGE = ("  - {name: bridge, type: bridge_rectifier, nodes: [q, ground, dc, m], v_f: 0.7*sb, r_on: 0.05*b}\n"
               "  - {name: rm, type: resistor, nodes: [m, ground], R: 0.1*b}")
WITHOUT = "  - {name: rq, type: resistor, nodes: [q, dc], R: 0.1*b}"


@pytest.mark.parametrize("bridge", [False, True])
@pytest.mark.parametrize("b", [1e-12, 1e-6, 1e6, 1e12])
def test_the_orbit_does_not_depend_on_the_units_of_the_stores(bridge, b):
    """R -> b R, L -> b L, C -> C / b and the source's volts by sqrt(b) are the same equations
    in other units: every mean power is independent of b. At b = 1e-12 the coil carries 5e7 A
    beside a capacitor at 1e-5 V; shooting weighs each store by sqrt(|C|), so neither hides the
    other. Before, the bridge reached an orbit 3.6 % off at a residual of 5e-14 (b = 1e-12) and
    the filter without switches was refused as 'no periodic orbit' (b = 1e-12, 1e6, 1e12)."""
    text = SCALED.replace("BRIDGE", WITH_BRIDGE if bridge else WITHOUT)
    ref = rn.steady_state(rn.loads_netlist(text).network)
    got = rn.steady_state(rn.loads_netlist(text, {"b": repr(b)}).network)
    assert got.mean_power("load") == pytest.approx(ref.mean_power("load"), rel=1e-12)
    assert got.steady_state_residual < 1e-12
