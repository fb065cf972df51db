"""io/waveform_reader.py: a source's waveform mapping read with its units (the source's
waveform unit, Hz for frequencies, rad for phases), tables from lists, and the unit errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from regshock_net.core.errors import NetlistError, ParameterError
from regshock_net.core.waveforms import Sine, Table
from regshock_net.io.netlist_context import Context
from regshock_net.io.waveform_reader import read_waveform, whole_number


def test_a_sine_is_read_in_si():
    w = read_waveform(Context("<test>", {}), {"shape": "sine", "amplitude": "25 mm", "frequency": "120 rpm",
                                              "phase": "90 deg"}, "src", unit="m")
    assert isinstance(w, Sine)
    (s,), _ = w.terms()
    assert s.amplitude == pytest.approx(0.025, rel=1e-15)
    assert s.omega == pytest.approx(4 * math.pi, rel=1e-15)         # 120 rpm = 2 Hz
    assert s.phase == pytest.approx(math.pi / 2, rel=1e-15)


def test_a_table_from_lists():
    w = read_waveform(Context("<test>", {}), {"shape": "table", "time": [0, "500 ms", 2], "value": [0, "1 km", 0]},
                      "src", unit="m")
    assert isinstance(w, Table)
    np.testing.assert_array_equal(w.times, [0.0, 0.5, 2.0])
    np.testing.assert_array_equal(w.values, [0.0, 1000.0, 0.0])


def test_unit_and_field_errors_name_the_element():
    ctx = Context("<test>", {})
    with pytest.raises(ParameterError, match=r"element 'src' waveform amplitude: '25 kg' has dimension \[mass\]"):
        read_waveform(ctx, {"shape": "sine", "amplitude": "25 kg", "frequency": 1}, "src", unit="m")
    with pytest.raises(NetlistError, match="waveform sine has no field 'period'"):
        read_waveform(ctx, {"shape": "sine", "amplitude": 1, "period": 1}, "src", unit="m")
    with pytest.raises(NetlistError, match="src"):
        read_waveform(ctx, {"shape": "square", "amplitude": 1}, "src", unit="m")


def test_whole_number_fields():
    ctx = Context("<test>", {})
    num = lambda key, default=None, unit=None: float(spec[key]) if key in spec else default  # noqa: E731
    spec = {"seed": 3}
    assert whole_number(ctx, spec, "seed", 0, "road", num) == 3
    assert whole_number(ctx, spec, "n_frequencies", 200, "road", num) == 200
    for bad in (2.5, -1):
        spec = {"seed": bad}
        with pytest.raises(NetlistError, match=f"seed must be a whole number >= 0, got {bad:g}"):
            whole_number(ctx, spec, "seed", 0, "road", num)
