"""Names are exact (issue 20 item 3): identifiers are compared as written; NFKC and confusable
(TR 39 skeleton) pairs are refused with their line; labels are printable; reserved columns."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.core.errors import NetlistError, RegshockError
from regshock_net.core.expressions import parse_expression
from regshock_net.core.names import check_distinct, check_identifier, check_label, nfkc_stable, skeleton
from regshock_net.io.netlist import loads_netlist
from regshock_net.io.netlist_checks import RESERVED_COLUMNS

CONFUSABLE = [("c", "с"),        # Latin c, Cyrillic es
              ("c", "ｃ"),       # fullwidth
              ("o", "ο"),        # Greek omicron
              ("k_a", "k_а"),    # Cyrillic a inside a name
              ("P", "Р"), ("x0", "х0"), ("B", "Β")]


@pytest.mark.parametrize("a, b", CONFUSABLE)
def test_confusable_pairs_share_a_skeleton(a, b):
    assert a != b and skeleton(a) == skeleton(b)
    with pytest.raises(RegshockError, match="looks like"):
        check_distinct([(a, 1), (b, 2)], "parameter")


@pytest.mark.parametrize("a, b", [("k1", "kl"), ("O", "0"), ("c", "C"), ("m_1", "m_2"), ("ω", "w")])
def test_distinct_names_are_kept(a, b):
    check_distinct([(a, 1), (b, 2), (a, 3)], "parameter")       # the same name twice is not a clash


def test_the_error_carries_the_second_place():
    with pytest.raises(RegshockError) as info:
        check_distinct([("c", 4), ("d", 5), ("с", 6)], "parameter")
    assert info.value.where == 6 and "U+0441" in str(info.value)


@pytest.mark.parametrize("name", ["ｃ", "ﬁ", "x²", "\u212b"])      # fullwidth, ligature, superscript, angstrom
def test_names_that_nfkc_changes_are_refused(name):
    assert not nfkc_stable(name)
    with pytest.raises(RegshockError, match="NFKC"):
        check_identifier(name, "parameter name")


def test_expressions_compare_names_as_written():
    names = {"c": sp.Symbol("c")}
    assert parse_expression("2*c", names) == 2 * sp.Symbol("c")
    with pytest.raises(NetlistError, match="NFKC.*read it as 'c'"):
        parse_expression("2*ｃ", names)          # ast would have read it as c
    with pytest.raises(NetlistError, match="undefined name 'с'"):
        parse_expression("2*с", names)           # Cyrillic: a name of its own, undefined here


NETLIST = """regshock: 1
parameters:
  c: 1 N*s/m
  {second}: 1000 N*s/m
elements:
  - {{name: push, type: force_source, nodes: [x, ground], waveform: {{shape: sine, amplitude: 1, frequency: 1}}}}
  - {{name: body, type: mass, nodes: [x], m: 1}}
  - {{name: drag, type: damper, nodes: [x, ground], c: {use}}}
"""


@pytest.mark.parametrize("second, match", [("ｃ", "NFKC"), ("с", "looks like"), ("status", "column"),
                                            ("error", "column")])
def test_netlist_parameters_are_refused_at_their_line(second, match):
    with pytest.raises(NetlistError, match=match) as info:
        loads_netlist(NETLIST.format(second=second, use="c"), path="n.yaml")
    assert info.value.file == "n.yaml" and info.value.line == 4


def test_a_distinct_unicode_name_is_accepted_and_used_as_written():
    nl = loads_netlist(NETLIST.format(second="ω", use="ω"))
    assert nl.parameters == {"c": 1.0, "ω": 1000.0}
    assert rn.Model(nl.network).structure is not None


def test_subcircuit_names_and_parameters():
    text = """regshock: 1
parameters:
  c: 1 N*s/m
subcircuits:
  pad:
    ports: [a]
    parameters: {{{p}: 2 N*s/m}}
    elements: [{{name: d, type: damper, nodes: [a, ground], c: {p}}}]
elements:
  - {{name: push, type: force_source, nodes: [x, ground], waveform: {{shape: sine, amplitude: 1, frequency: 1}}}}
  - {{name: body, type: mass, nodes: [x], m: 1}}
  - {{name: p1, type: pad, nodes: [x]}}
"""
    loads_netlist(text.format(p="c_p"))
    with pytest.raises(NetlistError, match="looks like") as info:
        loads_netlist(text.format(p="с"), path="s.yaml")
    assert info.value.line == 7
    with pytest.raises(NetlistError, match="NFKC"):
        loads_netlist(text.format(p="ｃ_p"))


@pytest.mark.parametrize("bad", ["car\u202eevil", "a\x1b[31mred", "two\nlines", "tab\there", "zw\u200bj",
                                 "nul\x00", "\u2066iso"])
def test_labels_refuse_control_and_bidi_characters(bad):
    with pytest.raises(RegshockError, match="U\\+") as info:
        check_label(bad, "catalogue generators name")
    assert str(info.value).isprintable()


@pytest.mark.parametrize("good", ["Maxon EC-4pole 30", "générateur", "Ω-drive", "screw 16x5"])
def test_labels_accept_printable_text(good):
    assert check_label(good, "name") == good


def test_reserved_columns_are_the_sweep_table_status_columns():
    from regshock_net.io.sweep_table import STATUS_COLUMNS
    assert tuple(RESERVED_COLUMNS) == tuple(STATUS_COLUMNS)


def test_spec_and_catalogue_names_follow_the_label_rules(tmp_path):
    from regshock_net.design.spec import DesignError, load_catalogue, load_spec
    from regshock_net.design.vehicle_design import DEFAULT_CATALOGUE
    with pytest.raises(DesignError, match="U\\+202E") as info:
        load_spec('regshock_design: 1\nname: "car\\u202eevil"\n')
    assert info.value.line == 2
    import yaml
    data = yaml.safe_load(DEFAULT_CATALOGUE.read_text())
    data["generators"][0]["name"] = "gen\x1b[31m"
    with pytest.raises(DesignError, match="U\\+001B"):
        load_catalogue(data)


def test_record_and_points_headers_follow_the_label_rules(tmp_path):
    from regshock_net.io.records import read_record
    from regshock_net.io.sweep_table import read_points
    (tmp_path / "r.csv").write_text("t,load\u202e.flow\n0,1\n1,2\n")
    with pytest.raises(RegshockError, match="U\\+202E") as info:
        read_record(tmp_path / "r.csv")
    assert info.value.line == 1
    (tmp_path / "p.csv").write_text("c0,\x1bm0\n1,2\n")
    with pytest.raises(RegshockError, match="U\\+001B"):
        read_points(tmp_path / "p.csv")
    (tmp_path / "d.csv").write_text("c0,c0\n1,2\n")
    with pytest.raises(RegshockError, match="twice"):
        read_points(tmp_path / "d.csv")
