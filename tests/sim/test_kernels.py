"""Issue 22 item 2: the compiled kernels (numba, ``regshock_net[fast]``) against the numpy
reference path: the same events to 1e-14 s and the same mean powers to 1e-13 relative, on every
shipped model that simulates and on the switching corpus (its day-one netlists and random
switched circuits); the path switch (REGSHOCK_KERNELS, the `auto` rule) and the short CLI path
that never imports numba.
"""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import regshock_net as rn
from regshock_net.core.errors import SimulationError
from regshock_net.sim import kernels
from helpers import MODELS, NETLISTS, ROOT
from test_switching_corpus import random_switched_netlist

numba_installed = pytest.mark.skipif(not kernels.numba_available(),
                                     reason="numba is not installed (pip install 'regshock_net[fast]')")

# every shipped network but the full car (its reduction alone takes 10-20 s; the half car has the
# same elements, gravity preloads and road delay) and the three files that are not networks
SHIPPED = [p for p in sorted(MODELS.glob("*.yaml"))
           if p.stem not in {"catalogue_ch7", "design_spec_ch7", "design_spec_example", "full_car_mmr"}]
CORPUS = sorted((NETLISTS / "switching" / "corpus").glob("*.yaml"))
T_END = {"half_car_mmr": 0.15}       # the rest: 0.5 s (a few to 40 events)


@pytest.fixture(scope="module")
def compiled():
    """The compiled kernels, loaded (and compiled, the first time on this machine) once."""
    kernels.use("numba")
    kernels.compiled()                                    # numba's cache folder set first
    from regshock_net.sim import compiled_kernels
    yield compiled_kernels
    kernels.use(None)


def both_paths(network, t_end: float, window_from: float):
    """(numpy result, numba result) of the same run of one network."""
    runs = []
    for path in ("numpy", "numba"):
        kernels.use(path)
        runs.append(rn.simulate(network, t_end, average_from=window_from))
    kernels.use(None)
    return runs


def assert_same_run(ref, fast):
    """Same events (element, state) at the same instants to 1e-14 s; the same mean power of
    every element to 1e-13 of the run's power scale: the largest rms(flow) rms(across) of its
    elements, which bounds every instantaneous power (a mean of a reactive element's power is
    a small difference of such terms: a preloaded tyre's 22 J differ by their rounding, 4e-15 J,
    which is 1e-13 W over a 0.25 s window)."""
    assert [(e.element, e.state) for e in fast.events] == [(e.element, e.state) for e in ref.events]
    t_ref, t_fast = np.array([e.t for e in ref.events]), np.array([e.t for e in fast.events])
    assert np.all(np.abs(t_fast - t_ref) <= 1e-14), np.abs(t_fast - t_ref).max()
    powers = {n: ref.mean_power(n) for n in ref.power_carriers()}
    scale = max([abs(p) for p in powers.values()] + [power_scale(ref, n) for n in powers] + [1e-300])
    for name, p in powers.items():
        assert abs(fast.mean_power(name) - p) <= 1e-13 * scale, name


def power_scale(result, name: str) -> float:
    """rms(flow) rms(across) of an element over the window [W], 0 where it has no such pair."""
    try:
        return result.rms(f"{name}.flow") * result.rms(f"{name}.across")
    except rn.RegshockError:
        return 0.0


@numba_installed
@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_compiled_path_equals_numpy_on_shipped_models(path, compiled):
    t_end = T_END.get(path.stem, 0.5)
    ref, fast = both_paths(rn.load_netlist(path).network, t_end, t_end / 2)
    assert_same_run(ref, fast)


@numba_installed
@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_compiled_path_equals_numpy_on_the_switching_corpus(path, compiled):
    nl = rn.load_netlist(path)
    t_end = min(nl.analyses[0].t_end, 0.5)
    ref, fast = both_paths(nl.network, t_end, t_end / 2)
    assert ref.events
    assert_same_run(ref, fast)


@numba_installed
@settings(max_examples=8, database=None, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.data())
def test_compiled_path_equals_numpy_on_random_switched_circuits(compiled, data):
    text = random_switched_netlist(data.draw)
    ref, fast = both_paths(rn.loads_netlist(text).network, 0.045, 0.02)
    assert_same_run(ref, fast)


def test_kernel_choice_is_checked(monkeypatch):
    monkeypatch.setenv("REGSHOCK_KERNELS", "fortran")
    kernels.use(None)
    with pytest.raises(SimulationError, match="REGSHOCK_KERNELS"):
        kernels.choice()
    with pytest.raises(ValueError):
        kernels.use("fortran")
    monkeypatch.setenv("REGSHOCK_KERNELS", "numpy")
    assert kernels.compiled() is None


def test_forced_numba_without_numba_says_how_to_install(monkeypatch):
    monkeypatch.setattr(kernels, "numba_available", lambda: False)
    monkeypatch.setitem(kernels._state, "compiled", None)
    kernels.use("numba")
    try:
        with pytest.raises(SimulationError, match=r"regshock_net\[fast\]"):
            kernels.compiled()
    finally:
        kernels.use(None)


def test_auto_turns_compiled_on_only_after_many_events(monkeypatch):
    monkeypatch.setattr(kernels, "AUTO_EVENTS", 3)
    monkeypatch.setattr(kernels, "numba_available", lambda: True)
    monkeypatch.setitem(kernels._state, "compiled", "the compiled module")
    kernels.use("auto")
    try:
        assert [kernels.compiled() for _ in range(4)] == [None, None, None, "the compiled module"]
    finally:
        kernels.use(None)


def test_cache_dir_is_the_user_cache_unless_set(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert kernels.cache_dir() == tmp_path / "regshock_net" / "numba"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert kernels.cache_dir() == tmp_path / "mine"


@numba_installed
def test_check_and_a_short_simulate_never_import_numba():
    """`regshock check` and a short `regshock simulate` of the road car (its exact walk is what
    `auto` counts) in one fresh process."""
    car = str(MODELS / "quarter_car_2dof_mmr.yaml")
    code = ("import sys\nfrom regshock_net.cli import main\n"
            f"for argv in (['check', {car!r}], ['simulate', {car!r}, '--t-end', '1']):\n"
            "    try:\n        main(argv)\n    except SystemExit as e:\n        assert not e.code, e.code\n"
            "print('numba' in sys.modules, file=sys.stderr)\n"
            # the control: forced, the same process imports it (where it is installed)
            "import regshock_net as rn\nfrom regshock_net.sim import kernels\nkernels.use('numba')\n"
            f"rn.simulate(rn.load_netlist({car!r}).network, 0.05)\n"
            "print('numba' in sys.modules, file=sys.stderr)\n")
    env = {k: v for k, v in os.environ.items() if k != "REGSHOCK_KERNELS"}
    # the control compiles every kernel where numba's disk cache is cold (a fresh CI machine:
    # about 55 s of CPU), so the process gets room for that
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env,
                         timeout=900)
    assert out.returncode == 0, out.stderr
    assert out.stderr.strip().splitlines()[-2:] == ["False", str(kernels.numba_available())]


@numba_installed
@pytest.mark.parametrize("n, norm", [(2, 1e-3), (5, 0.7), (12, 6.0), (24, 60.0)])
def test_compiled_expm_equals_scipy(n, norm, compiled):
    from scipy.linalg import expm
    A = np.random.default_rng(n).normal(size=(n, n))
    A *= norm / np.abs(A).sum(axis=0).max()
    ref = expm(A)
    assert np.abs(compiled.expm(A) - ref).max() <= 1e-13 * np.abs(ref).max()


@numba_installed
def test_compiled_van_loan_is_the_integral_of_z_z_transpose(compiled):
    """P = int_0^T z z^T dt against quadrature of the exact z(t) = expm(M t) z0 (scipy)."""
    from scipy.integrate import quad_vec
    from scipy.linalg import expm
    rng = np.random.default_rng(3)
    B = rng.normal(size=(4, 4)) - 3 * np.eye(4)
    scale, z0, T = np.array([1.0, 10.0, 0.1, 2.0]), rng.normal(size=4), 2.5
    M = scale[:, None] * B / scale[None, :]
    ref, _ = quad_vec(lambda t: np.outer(expm(M * t) @ z0, expm(M * t) @ z0), 0, T, epsabs=1e-15, epsrel=1e-13)
    P, zT = compiled.van_loan(B, scale, z0, T)
    assert np.abs(P - ref).max() <= 1e-13 * np.abs(ref).max()       # 3e-15 here
    assert np.allclose(zT, expm(M * T) @ z0, rtol=1e-13, atol=1e-14 * np.abs(z0).max())


@pytest.mark.parametrize("path", ["numpy", pytest.param("numba", marks=numba_installed)])
@pytest.mark.parametrize("size", [1e-6, 1.0, 1e8])
def test_van_loan_of_a_large_state_is_as_exact(size, path):
    """P = int z z^T dt against quadrature, on both paths, for states of any size. The block
    exponential is linear in w0 w0^T: built from a unit w0, a large state does not inflate
    expm's scaling (scipy's was 3e-6 off at |w0| = 1e8; the compiled Pade 1.3e-11 off in the
    unit-scaling steady state of tests/sim/test_steady_speed.py at b = 1e6)."""
    from scipy.integrate import quad_vec
    from scipy.linalg import expm
    from regshock_net.sim.propagator import _van_loan
    rng = np.random.default_rng(7)
    B = rng.normal(size=(3, 3)) - 2 * np.eye(3)
    scale, u = np.array([1.0, 3.0, 0.5]), rng.normal(size=3)
    M = scale[:, None] * B / scale[None, :]
    unit, _ = quad_vec(lambda t: np.outer(expm(M * t) @ u, expm(M * t) @ u), 0, 0.02, epsabs=0, epsrel=1e-14)
    kernels.use(path)
    try:
        P, _ = _van_loan(B, scale, size * u, 0.02)
    finally:
        kernels.use(None)
    assert np.abs(P - size ** 2 * unit).max() <= 1e-14 * size ** 2 * np.abs(unit).max()    # 2e-16..6e-16
