"""`io.draw` (issue 24 item 4): the schematic of a netlist on schemdraw (the `draw` extra).

Every element (or macro box) of each shipped netlist is drawn once, labelled with its name and
values with units; ground is the bottom bus; a macro is one box unless expanded; the three
formats are written. Skipped, with the reason, where schemdraw is not installed."""
from __future__ import annotations

import pytest
import yaml

from helpers import MODELS
from regshock_net.io.draw import DRAW_SUFFIXES, items, layout
from regshock_net.io.netlist import load_netlist

schemdraw = pytest.importorskip("schemdraw", reason="schemdraw is not installed (pip install 'regshock_net[draw]')")
from regshock_net.io.draw import draw  # noqa: E402


def shipped() -> list:
    return sorted(p for p in MODELS.glob("*.yaml") if "elements" in (yaml.safe_load(p.read_text()) or {}))


@pytest.mark.parametrize("path", shipped(), ids=lambda p: p.stem)
def test_every_shipped_model_draws_each_element_with_its_label(path, tmp_path):
    nl = load_netlist(path)
    env = nl.network.environment()
    out = tmp_path / "net.svg"
    assert draw(nl.network, env, str(out)) == len(nl.network.elements)
    svg = out.read_text()
    for it in items(nl.network, env):
        assert it.name in svg, f"{it.name} is not labelled"


def test_labels_carry_values_with_units_and_macros_are_boxes_unless_expanded(tmp_path):
    nl = load_netlist(MODELS / "mmr_rig_torque.yaml")
    env = nl.network.environment()
    boxed = {it.name: it for it in items(nl.network, env)}
    assert boxed["rectifier"].macro and boxed["rectifier"].label.startswith("rectifier (mmr)")
    assert boxed["primary"].label == "primary\nJ = 0.105 kg m²"
    assert boxed["torque"].label == "torque\nsine 1 N m, 10 Hz"
    opened = [it.name for it in items(nl.network, env, expand=True)]
    assert "rectifier.forward" in opened and "rectifier" not in opened
    rows, columns = layout(items(nl.network, env))
    assert rows["ground"] == max(rows.values()) and len(set(columns)) == len(columns)


@pytest.mark.parametrize("suffix", DRAW_SUFFIXES)
def test_each_format_is_written(suffix, tmp_path):
    nl = load_netlist(MODELS / "rectifier_bridge.yaml")
    out = tmp_path / f"net{suffix}"
    assert draw(nl.network, nl.network.environment(), str(out), expand=True) == 7
    head = out.read_bytes()[:8]
    assert {".svg": b"<?xml", ".pdf": b"%PDF", ".png": b"\x89PNG"}[suffix] in head or head.startswith(b"<svg")


def test_columns_leave_room_for_labels_and_contacts_have_symbols():
    """Each column is at least as wide as its label (no label runs into the next element), and
    the stops, backlash and tyre have their own symbols (not an empty gap)."""
    from regshock_net.io.draw import _symbols, column_width
    nl = load_netlist(MODELS / "half_car_mmr.yaml")
    drawn = items(nl.network, nl.network.environment())
    rows, columns = layout(drawn)
    for it, x, nxt in zip(drawn, columns, columns[1:]):
        assert nxt - x >= column_width(it) * (2 if len(it.nodes) == 4 else 1) - 1e-9, it.name
    symbols = _symbols()
    kinds = {"end_stop": "Stop", "backlash": "Backlash", "tyre_contact": "Tyre"}
    assert {k: type(symbols[k]()).__name__ for k in kinds} == kinds
