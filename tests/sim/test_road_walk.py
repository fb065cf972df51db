"""The many-sine walk (issue 22, item 1): bracketing batches sized by what the propagator
builds (``event_location.exact_chunk``) and cos/sin tables per step length
(``Propagator._rotated``) change no result. The 2-DOF MMR car on its ISO 8608 road is run
with both and with neither (one step a batch for a 400-sine road, trigonometry every call):
the same events, their instants within 1e-14 s, the mean powers within 1e-13."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import event_location, kernels, propagator

from helpers import MODELS


def _car(n_sines: int) -> rn.Model:
    text = (MODELS / "quarter_car_2dof_mmr.yaml").read_text().replace("n_frequencies: 100",
                                                                       f"n_frequencies: {n_sines}")
    return rn.Model(rn.loads_netlist(text).network)


def _before(aug) -> int:
    """The batch size before issue 22: from a dim x dim matrix per step."""
    return max(1, min(event_location.CHUNK, event_location.CHUNK_ELEMENTS // max(aug.dim * aug.dim, 1)))


@pytest.mark.parametrize("n_sines", [10, 100, 400])
def test_batches_and_trig_tables_change_no_result(monkeypatch, n_sines):
    t_end = 3.0 if n_sines <= 100 else 1.5
    now = rn.simulate(_car(n_sines), t_end, average_from=t_end / 3)
    with monkeypatch.context() as m:
        m.setattr(event_location, "exact_chunk", _before)
        m.setattr(propagator, "TRIG_TABLES", 0)
        then = rn.simulate(_car(n_sines), t_end, average_from=t_end / 3)
    assert len(now.events) >= 5
    assert [(e.element, e.state) for e in now.events] == [(e.element, e.state) for e in then.events]
    assert np.max(np.abs(np.array([e.t for e in now.events]) - [e.t for e in then.events])) <= 1e-14
    for element in ("electrical", "mechanical", "road"):
        assert now.mean_power(element) == pytest.approx(then.mean_power(element), rel=1e-13, abs=0)


def test_a_many_sine_mode_is_walked_in_full_batches():
    model = _car(400)
    run = rn.simulate(model, 0.05)
    aug = model.augmented(run.trajectory.segments[0].key)
    assert aug.dim > 800 and _before(aug) == 1
    assert event_location.exact_chunk(aug) == event_location.CHUNK


def test_trig_tables_are_the_numbers_rotate_forms():
    rng = np.random.default_rng(2)
    omega = rng.uniform(1, 300, 50)
    n = 8
    M = np.zeros((n + 100, n + 100))
    M[:n, :n] = -np.eye(n) + 0.1 * rng.normal(size=(n, n))
    M[:n, n:] = rng.normal(size=(n, 100))
    for k, w in enumerate(omega):
        M[n + 2 * k, n + 2 * k + 1], M[n + 2 * k + 1, n + 2 * k] = w, -w
    prop = propagator.Propagator(M, np.arange(n, n + 100), omega)
    z = rng.normal(size=n + 100)
    xi = z[prop.si]
    for h, k in [(1e-3, 16), (0.37, 0), (1e-3, 16), (0.37, 0)]:      # the second time from the table
        t = h if k == 0 else h * np.arange(1, k + 1)
        assert np.array_equal(prop._rotated(xi, h, k), prop.rotate(xi, t))


def _ladder_step(aug, walker, z):
    """The bracketing step before the guards' own rate: the ladder's, with no certificate."""
    return 0.0, np.inf


@pytest.mark.parametrize("n_sines", [10, 100])
def test_the_guards_own_step_changes_no_result(monkeypatch, n_sines):
    """The step from the guards' content (``event_location._guard_step``, certified by
    ``guard_bounds``) against the ladder's 0.2 / |lambda|_max (the top road sine): the same
    events within 1e-14 s, the mean powers within 1e-13, on fewer bracketing batches; on the
    numpy walk, whose step it patches, also under REGSHOCK_KERNELS=numba."""
    monkeypatch.setenv("REGSHOCK_KERNELS", "numpy")
    kernels.use(None)
    model = _car(n_sines)
    calls = {"now": 0, "then": 0}
    steps = propagator.Propagator.steps

    def counted(which):
        def wrapper(self, h, k, z):
            calls[which] += 1
            return steps(self, h, k, z)
        return wrapper
    with monkeypatch.context() as m:
        m.setattr(propagator.Propagator, "steps", counted("now"))
        now = rn.simulate(model, 3.0, average_from=1.0)
    with monkeypatch.context() as m:
        m.setattr(event_location, "_guard_step", _ladder_step)
        m.setattr(propagator.Propagator, "steps", counted("then"))
        then = rn.simulate(_car(n_sines), 3.0, average_from=1.0)
    assert len(now.events) >= 5
    assert [(e.element, e.state) for e in now.events] == [(e.element, e.state) for e in then.events]
    assert np.max(np.abs(np.array([e.t for e in now.events]) - [e.t for e in then.events])) <= 1e-14
    for element in ("electrical", "mechanical", "road"):
        assert now.mean_power(element) == pytest.approx(then.mean_power(element), rel=1e-13, abs=0)
    assert calls["now"] < calls["then"]
