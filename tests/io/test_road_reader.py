"""io/road_reader.py: the `road:` shorthand read into a RoadSpec in SI, the source it drives
given a placeholder waveform until the network is built, then the ISO 8608 road put on it
(a displacement source its height, a velocity source the road's exact derivative)."""
from __future__ import annotations

import pytest

import regshock_net as rn
from regshock_net.core.errors import NetlistError
from regshock_net.core.waveforms import ISO8608_BAND, RoadProfile
from regshock_net.io.netlist_context import Context
from regshock_net.io.road_reader import RoadSpec, apply_road, prepare_road

ELEMENTS = [{"name": "tyre", "type": "displacement_source", "nodes": ["w", "ground"]},
            {"name": "k", "type": "spring", "nodes": ["w", "ground"], "k": 1}]


def test_prepare_road_reads_the_spec_in_si_and_puts_a_placeholder_on_the_source():
    ctx = Context("<test>", {})
    road, elements = prepare_road(ctx, {"road": {"class": "c", "speed": "72 km/h", "seed": 3, "length": "0.2 km"}},
                                  ELEMENTS)
    assert road == RoadSpec("C", pytest.approx(20.0, rel=1e-15), "tyre", 3, 200, pytest.approx(200.0), "adaptive",
                            ISO8608_BAND, None)
    assert elements[0]["waveform"] == {"shape": "constant", "value": 0} and elements[1] == ELEMENTS[1]
    assert "waveform" not in ELEMENTS[0]                              # the input list is not changed
    assert prepare_road(ctx, {}, ELEMENTS) == (None, ELEMENTS)


@pytest.mark.parametrize("spec,words", [
    ({"class": "C", "speed": "-1 m/s"}, "road speed must be > 0"),
    ({"class": "Z", "speed": 20}, "road:"),
    ({"speed": 20}, "needs 'class:'"),
    ({"class": "C", "speed": 20, "source": "k"}, "is a spring; the road drives a displacement_source"),
    ({"class": "C", "speed": 20, "spacing": "odd"}, "road spacing must be one of"),
    ({"class": "C", "speed": 20, "colour": 1}, "road: no field 'colour'"),
])
def test_bad_road_specs_are_netlist_errors(spec, words):
    with pytest.raises(NetlistError, match=words):
        prepare_road(Context("<test>", {}), {"road": spec}, ELEMENTS)


def test_apply_road_puts_the_iso8608_road_on_the_source():
    ctx = Context("<test>", {})
    road = RoadSpec("B", 10.0, "tyre", seed=1, n_frequencies=20, spacing="linear")
    net = rn.Network("car")
    net.add(rn.components.DisplacementSource("tyre", ["w", "ground"], waveform=rn.Constant(level=0)),
            rn.components.Spring("k", ["w", "body"], k=2e4), rn.components.Mass("m", ["body"], m=300))
    apply_road(ctx, road, net)
    profile = net.elements["tyre"].waveform
    assert isinstance(profile, RoadProfile)
    assert (profile.road_class, profile.speed, profile.seed, profile.n_frequencies) == ("B", 10.0, 1, 20)
    assert not profile.derivative                                   # a displacement source: the height
    vnet = rn.Network("car-v")
    vnet.add(rn.components.VelocitySource("tyre", ["w", "ground"], waveform=rn.Constant(level=0)),
             rn.components.Damper("c", ["w", "ground"], c=1e3))
    apply_road(ctx, road, vnet)
    velocity = vnet.elements["tyre"].waveform
    assert isinstance(velocity, RoadProfile) and velocity.derivative   # a velocity source: d(height)/dt
