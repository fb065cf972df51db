"""Small things of issue 23: typed errors instead of KeyError, the elements that carry power,
the impedance label and unit at an electrical port, the pole and zero table, the Wd band only
for a horizontal axis."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.comfort import comfort_report
from regshock_net.analyses.frequency import FrequencyAnalysis
from regshock_net.analyses.frequency_format import format_pole_zero_table, pole_zero_table
from regshock_net.core.errors import AnalysisError

from helpers import MODELS

RC = """
regshock: 1
name: rc
parameters: {R: 1 kohm, C: 1 uF}
elements:
  - {name: src, type: current_source, nodes: [out, ground], waveform: {shape: sine, amplitude: 1 mA, frequency: 100 Hz}}
  - {name: r, type: resistor, nodes: [out, ground], R: R}
  - {name: c, type: capacitor, nodes: [out, ground], C: C}
"""


@pytest.fixture(scope="module")
def rig():
    return rn.simulate(rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network, 2.0, average_from=1.0)


def test_typed_errors_name_what_exists(rig):
    with pytest.raises(AnalysisError, match="'load.power' is not a linear quantity.*mean_power"):
        rig.rms("load.power")
    with pytest.raises(AnalysisError, match="no switch 'nope'; switches: rectifier.forward, rectifier.backward"):
        rig.switching_instants("nope")
    with pytest.raises(AnalysisError, match="available: "):
        rig.mean("damper.flow")


def test_the_elements_that_carry_power(rig):
    carriers = rig.power_carriers()
    assert carriers == ["shaft", "generator", "load"]        # the gears, clutches and the ideal MMR read p = 0
    energies = rig.element_energies()
    assert all(energies[n] == 0 for n in energies if n not in carriers)


def test_an_electrical_port_reads_admittance_and_impedance_by_name():
    fa = FrequencyAnalysis(rn.loads_netlist(RC))
    z, y = fa.mobility("out"), fa.impedance("out")
    assert (z.label, z.unit, y.label, y.unit) == ("Z_{out,ground}", "Ohm", "Y_{out,ground}", "S")
    f = np.array([10.0, 159.155, 1e4])
    expected = 1.0 / (1.0 / 1e3 + 2j * np.pi * f * 1e-6)                 # R parallel C, in ohms
    assert np.allclose(z.evaluate(f), expected, rtol=1e-12)
    car = FrequencyAnalysis(rn.load_netlist(MODELS / "quarter_car_2dof.yaml"))
    assert car.mobility("body").unit == "m/(N s)" and car.impedance("body").unit == "N s/m"
    assert car.mobility("body").label == "Y_{body,ground}"


def test_the_pole_zero_table_gives_natural_frequency_and_damping():
    car = FrequencyAnalysis(rn.load_netlist(MODELS / "quarter_car_2dof.yaml"))
    h = car.transfer("road", "body")
    rows = pole_zero_table(h)
    poles = [r for r in rows if r["kind"] == "pole"]
    assert len(poles) == 2 and all(r["im_hz"] > 0 for r in poles)       # two conjugate pairs, one row each
    for r in poles:                                                      # f_n and zeta rebuild the root
        s = r["re_hz"] + 1j * r["im_hz"]
        assert abs(s) == pytest.approx(r["f_n_hz"], rel=1e-14) and r["zeta"] == pytest.approx(-s.real / abs(s))
    lam = np.linalg.eigvals(np.array([[0, 0, 1, 0], [0, 0, 0, 1], *np.hstack([
        -np.linalg.solve(np.array([[536.0, -500.0], [-500.0, 740.0]]), np.array([[176e3, -16e3], [-16e3, 16e3]])),
        -np.linalg.solve(np.array([[536.0, -500.0], [-500.0, 740.0]]), np.array([[980.0, -980.0], [-980.0, 980.0]]))])]))
    assert sorted(r["f_n_hz"] for r in poles) == pytest.approx(sorted(set(np.round(np.abs(lam) / 2 / np.pi, 9))),
                                                               rel=1e-8)
    assert format_pole_zero_table(rows)[0].split() == ["re", "[Hz]", "im", "[Hz]", "f_n", "[Hz]", "zeta"]


def test_the_wd_band_is_only_for_a_horizontal_axis():
    run = rn.steady_state(rn.load_netlist(MODELS / "quarter_car_mmr.yaml").network)
    vertical, horizontal = comfort_report(run, "body"), comfort_report(run, "body", axis="horizontal")
    assert vertical.wk_band and vertical.wd_band is None and vertical.axis == "vertical"
    assert horizontal.wd_band and horizontal.wk_band is None
    assert vertical.wd_rms == horizontal.wd_rms and math.isfinite(vertical.wd_rms)
    with pytest.raises(AnalysisError, match="axis must be"):
        comfort_report(run, "body", axis="lateral")


def _car_eigenvalues() -> np.ndarray:
    """Eigenvalues of the Table 6-1 car with its inerter from its own mass, damping, stiffness."""
    M = np.array([[536.0, -500.0], [-500.0, 740.0]])
    K = np.array([[176e3, -16e3], [-16e3, 16e3]])
    C = np.array([[980.0, -980.0], [-980.0, 980.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return np.linalg.eigvals(A)


def test_state_equations_to_a_named_python_control_system():
    pytest.importorskip("control")
    from regshock_net.analyses.equations import state_equations
    nl = rn.load_netlist(MODELS / "quarter_car_2dof.yaml")
    eqs = state_equations(nl.network)
    sys = eqs.to_control(nl.parameters)
    assert sys.input_labels == ["u_road_d1"]
    assert sys.state_labels == ["unsprung__across", "sprung__across", "tyre__flow", "suspension__flow"]
    assert np.allclose(np.sort_complex(sys.poles()), np.sort_complex(_car_eigenvalues()), rtol=1e-10)
    with pytest.raises(rn.ParameterError, match="bind the parameters"):       # the typed error
        eqs.to_control({})


def test_notebook_views_of_result_and_network():
    nl = rn.load_netlist(MODELS / "mmr_rig_velocity.yaml")
    html = nl.network._repr_html_()
    assert html.count("<tr>") == 1 + len(nl.network.elements) and "rotational_damper" in html
    latex = nl.network._repr_latex_()
    assert latex.startswith("$$\\begin{array}") and "c = c_{e}" in latex and "$" not in latex[2:-2]
    run = rn.simulate(nl.network, 1.0)
    assert run._repr_html_().count("<tr>") == 1 + len(run.power_carriers())
    assert "\\text{load}" in run._repr_latex_() and "rectifier.forward" not in run._repr_latex_()
