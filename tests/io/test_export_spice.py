"""The ngspice deck of `io.export_spice` against the exact engine (issue 24 item 1).

For every shipped model (models/*.yaml netlists) and every netlist of the switching corpus
(tests/netlists/switching/**), the deck runs in ngspice over a short window (three periods
averaged over the last, or the first 0.2 s of an aperiodic input) and every element's and
macro's mean power it prints must agree with the engine's transient over the same window to
1e-4 of the network's power scale (the largest |mean power| of its elements): the bias of the
switches' r_on / r_off and the integration error stay below 2.4e-5 (docs/interop.md). Elastic
contacts (tests/netlists/export/contacts.yaml: one of each, all hit) to 1e-3, the issue's bound:
ngspice does not locate the step of a damped contact's force at a touch (measured 3.3e-4).
Rigid contacts (impacts) are refused by name. Skipped, with the
reason, where ngspice is not installed (`apt-get install ngspice`, or NGSPICE=/path).
"""
from __future__ import annotations

import math
import os
import re
import shutil
import subprocess

import pytest
import yaml

from helpers import MODELS, NETLISTS
from regshock_net.analyses.results import simulate
from regshock_net.core.errors import ParameterError
from regshock_net.io.export_common import export_view
from regshock_net.io.export_spice import refusals, spice_deck, switch_scale
from regshock_net.io.netlist import load_netlist, loads_netlist

NGSPICE = os.environ.get("NGSPICE") or shutil.which("ngspice")
needs_ngspice = pytest.mark.skipif(NGSPICE is None, reason="ngspice is not installed (apt-get install ngspice, "
                                                            "or set NGSPICE=/path/to/ngspice)")
TOLERANCE = 1e-4           # of the network's power scale (measured: at most 2.4e-5)
CONTACT_TOLERANCE = 1e-3   # with elastic contacts (measured: 3.3e-4 on contacts.yaml, 2e-6 on the half car)
APERIODIC_WINDOW = 0.2     # s: the run of a netlist whose inputs do not repeat
LINE = re.compile(r"^(\S+)\.mean_power = (\S+)$", re.M)


CONTACTS = ("end_stop", "rotational_end_stop", "backlash", "rotational_backlash", "tyre_contact")


def shipped_netlists() -> list:
    """models/*.yaml that are netlists (the design specs and the catalogue are not), but the
    vehicles with contacts: their decks take ngspice 7 s (half car) and 18 s (full car) over
    0.2 s, beyond the suite's budget; measured by hand in docs/interop.md (worst 1.9e-6, 2.9e-6),
    and their contacts are in contacts.yaml below."""
    docs = {p: yaml.safe_load(p.read_text()) or {} for p in MODELS.glob("*.yaml")}
    return sorted(p for p, d in docs.items() if "elements" in d
                  and not any(str(e.get("type")) in CONTACTS for e in d["elements"] if isinstance(e, dict)))


def corpus() -> list:
    return sorted(p for p in (NETLISTS / "switching").rglob("*.yaml") if "elements" in yaml.safe_load(p.read_text()))


def run_ngspice(deck: str, tmp_path) -> dict[str, float]:
    path = tmp_path / "deck.cir"
    path.write_text(deck)
    done = subprocess.run([NGSPICE, "-b", str(path)], capture_output=True, text=True, timeout=300)
    got = {m.group(1): float(m.group(2)) for m in LINE.finditer(done.stdout)}
    assert got, f"ngspice printed no mean powers:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    assert "too small" not in done.stdout + done.stderr, done.stdout[-2000:]
    return got


def short_window(netlist) -> tuple[float, float]:
    view = export_view(netlist, 1.0)           # any window: only the period is read here
    period = view.model.exo.period()
    if period is None or math.isinf(period):
        return APERIODIC_WINDOW, 0.0
    return 3 * period, 2 * period


def assert_agrees(got: dict[str, float], expected: dict[str, float], tolerance: float = TOLERANCE) -> None:
    scale = max(abs(v) for v in expected.values())
    assert set(got) == set(expected), f"names differ: {set(got) ^ set(expected)}"
    worst = max(abs(got[k] - v) for k, v in expected.items())
    bad = {k: (got[k], v) for k, v in expected.items() if abs(got[k] - v) > tolerance * scale}
    assert not bad, f"worst {worst:.3e} > {tolerance:g} x {scale:.4g} W: {bad}"


@needs_ngspice
@pytest.mark.parametrize("path", shipped_netlists() + corpus(), ids=lambda p: p.stem)
def test_ngspice_mean_powers_match_the_engine(path, tmp_path):
    nl = load_netlist(path)
    t_end, t0 = short_window(nl)
    view = export_view(nl, t_end, t0)
    got = run_ngspice(spice_deck(view, str(path)), tmp_path)
    result = simulate(view.model, t_end, average_from=t0, points=2)
    assert_agrees(got, {k: e / (t_end - t0) for k, e in result.element_energies().items()})


@needs_ngspice
def test_every_element_kind_runs_in_ngspice(tmp_path):
    """tests/netlists/export/every_element.yaml (one of each primitive kind but contacts) over
    a short window: ngspice and the engine agree element by element."""
    nl = load_netlist(NETLISTS / "export" / "every_element.yaml")
    view = export_view(nl, 0.1, 0.05)
    got = run_ngspice(spice_deck(view), tmp_path)
    result = simulate(view.model, 0.1, average_from=0.05, points=2)
    assert_agrees(got, {k: e / 0.05 for k, e in result.element_energies().items()})


@needs_ngspice
def test_table_waveforms_run_as_pwl(tmp_path):
    """A table on a velocity source and on a displacement source (its slope, a step PWL),
    over the netlist's own window."""
    view = export_view(load_netlist(NETLISTS / "export" / "tables.yaml"))
    got = run_ngspice(spice_deck(view), tmp_path)
    w = view.window
    result = simulate(view.model, w.t_end, average_from=w.t0, points=2)
    assert "PWL(" in spice_deck(view)
    assert_agrees(got, {k: e / (w.t_end - w.t0) for k, e in result.element_energies().items()})


@needs_ngspice
def test_elastic_contacts_run_in_ngspice(tmp_path):
    """A damped bump stop, an undamped rebound stop, rotational backlash and a tyre that lifts
    off, each hit several times in the netlist's window."""
    nl = load_netlist(NETLISTS / "export" / "contacts.yaml")
    view = export_view(nl)
    deck = spice_deck(view)
    assert deck.count("Cx") == 4 and deck.count("Fy") == 3          # a sensor where c > 0 only
    got = run_ngspice(deck, tmp_path)
    w = view.window
    result = simulate(view.model, w.t_end, average_from=w.t0, points=2)
    switched = {e.element for e in result.trajectory.events if w.t0 <= e.t <= w.t_end}
    assert switched == {"bump", "rebound", "play", "tyre"}               # every contact acts in the window
    assert_agrees(got, {k: e / (w.t_end - w.t0) for k, e in result.element_energies().items()}, CONTACT_TOLERANCE)


RIGID = """
regshock: 1
name: stop-rig
elements:
  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 10, frequency: 1}}
  - {name: body, type: mass, nodes: [x], m: 1}
  - {name: bump, type: end_stop, nodes: [x, ground], gap: 1 cm, restitution: 0.5}
  - {name: damp, type: damper, nodes: [x, ground], c: 5}
analyses: [{type: transient, t_end: 2}]
"""


def test_a_rigid_contact_is_refused_by_name():
    view = export_view(loads_netlist(RIGID))
    assert [r.split(" ", 1)[0] for r in refusals(view)] == ["bump"]
    with pytest.raises(ParameterError, match=r"bump \(end_stop, rigid: restitution\).*give it k") as err:
        spice_deck(view)
    assert err.value.element == "bump"


def test_deck_states_its_analogy_switches_and_names():
    """The header explains units and the analogy, r_on / r_off come from the network's own
    impedances, and every element and macro has its print line, named as simulate --json."""
    view = export_view(load_netlist(MODELS / "mmr_rig_torque.yaml"))
    deck = spice_deck(view, "models/mmr_rig_torque.yaml")
    assert "Force-current (mobility) analogy" in deck and "angular velocity [rad/s], torque [N m]" in deck
    sw = switch_scale(view)
    least = min(1 / 15, 1 / 1, 1 / (2 * math.pi * 10 * 0.105), 1 / (2 * math.pi * 10 * 0.221))
    assert 0 < sw.r_on <= 1e-6 * least and sw.r_off >= 1e6 * 1.0
    assert f"{sw.r_on:.3g}" in deck and f"{sw.r_off:.3g}" in deck
    names = [m.group(1) for m in re.finditer(r'^echo "(\S+)\.mean_power = ', deck, re.M)]
    assert names == [p.name for p in view.parts] + ["rectifier"]
    assert deck.count(" IC=") == 2 and ".tran" in deck and " uic" in deck
    assert view.window.steady and view.window.t_end - view.window.t0 == pytest.approx(0.1)
