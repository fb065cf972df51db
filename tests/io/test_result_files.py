"""Files by name (issue 23 item 1): --out writes CSV, Parquet or JSON by its suffix, with the
units beside the data; --plot writes PNG, PDF or SVG by its suffix, at --dpi. Every file is read
back with another library (pandas, pyarrow, json, the PNG header) and compared with the Result."""
from __future__ import annotations

import json
import struct

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.cli import main
from regshock_net.cli.common import PLOT_SUFFIXES, TABLE_SUFFIXES
from regshock_net.io.plotting import FIGURE_FORMATS, mathtext_name, mathtext_unit
from regshock_net.io.quantity_units import header, metric_unit, parameter_units, split_header
from regshock_net.io.tables import TABLE_SUFFIXES as WRITTEN, write_result

from helpers import MODELS, csv_rows

pd = pytest.importorskip("pandas")
pq = pytest.importorskip("pyarrow.parquet")
RIG = str(MODELS / "mmr_rig_velocity.yaml")
QUARTER = str(MODELS / "quarter_car_2dof.yaml")


@pytest.fixture(scope="module")
def result():
    return rn.simulate(rn.load_netlist(RIG).network, 2.0, average_from=1.0, points=401)


def test_the_cli_offers_what_the_writers_write():
    assert TABLE_SUFFIXES == WRITTEN and PLOT_SUFFIXES == tuple(FIGURE_FORMATS)


def test_the_three_formats_hold_the_same_numbers_and_units(result, tmp_path):
    expected = result.series()
    for suffix in WRITTEN:
        write_result(result, tmp_path / f"r{suffix}")
    csv_text = (tmp_path / "r.csv").read_text()
    first = csv_text.splitlines()[0].split(",")
    assert first[:2] == ["t [s]", "w_in [rad/s]"] and "load.power [W]" in first and "shaft.flow [N m]" in first
    rows = csv_rows(csv_text)
    table = pd.read_parquet(tmp_path / "r.parquet")
    doc = json.loads((tmp_path / "r.json").read_text())
    assert list(table.columns) == list(expected) == doc["columns"] == list(rows[0])
    for name, values in expected.items():
        assert np.allclose([float(r[name]) for r in rows], values, rtol=1e-11, atol=1e-300)
        assert np.array_equal(table[name].to_numpy(), values)             # Parquet keeps the doubles
        assert np.array_equal(np.array(doc["data"][name], float), values)
    schema = pq.read_schema(tmp_path / "r.parquet")
    assert schema.field("w_g.x").metadata == {b"unit": b"rad", b"quantity": b"angle"}
    assert schema.field("load.flow").metadata[b"unit"] == b"N m"
    assert doc["units"]["t"] == "s" and doc["units"]["load.power"] == "W" and doc["model"] == "mmr-rig-velocity"
    assert json.loads(schema.metadata[b"regshock"])["window"] == [1.0, 2.0]


def test_an_unknown_table_suffix_is_an_error_and_writes_nothing(result, tmp_path):
    with pytest.raises(rn.RegshockError, match=r"unknown suffix '\.xlsx'; a table is \.csv or \.parquet or \.json"):
        write_result(result, tmp_path / "r.xlsx")
    assert not list(tmp_path.iterdir())


def test_simulate_out_parquet_is_read_by_pandas_and_the_grid_is_uniform(tmp_path, capsys):
    assert main(["simulate", RIG, "--t-end", "2", "--points", "201", "--out", str(tmp_path / "r.parquet")]) == 0
    t = pd.read_parquet(tmp_path / "r.parquet")["t"].to_numpy()
    assert np.array_equal(t, np.linspace(0, 2, 201))                     # for an FFT: no event rows
    assert main(["simulate", RIG, "--t-end", "2", "--points", "201", "--events", "--out",
                 str(tmp_path / "e.parquet"), "--json"]) == 0
    events = [e["t"] for e in json.loads(capsys.readouterr().out.splitlines()[-1])["events"]]
    t_e = pd.read_parquet(tmp_path / "e.parquet")["t"].to_numpy()
    assert len(events) > 0 and t_e.size == 201 + len(events) and set(events) <= set(t_e.tolist())


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_plot_writes_the_format_its_suffix_names_at_the_dpi(tmp_path):
    base = ["simulate", RIG, "--t-end", "1"]
    assert main([*base, "--plot", str(tmp_path / "a.png"), "--dpi", "50"]) == 0
    assert main([*base, "--plot", str(tmp_path / "b.png"), "--dpi", "100"]) == 0
    assert main([*base, "--plot", str(tmp_path / "c.pdf")]) == 0
    assert main([*base, "--plot", str(tmp_path / "d.SVG")]) == 0
    (w1, h1), (w2, h2) = _png_size((tmp_path / "a.png").read_bytes()), _png_size((tmp_path / "b.png").read_bytes())
    assert (w2, h2) == (2 * w1, 2 * h1)
    assert (tmp_path / "c.pdf").read_bytes()[:5] == b"%PDF-"
    assert b"<svg" in (tmp_path / "d.SVG").read_bytes()[:400]
    for port_plot in ("m.pdf", "m.svg"):
        assert main(["mobility", QUARTER, "--port", "body", "--plot", str(tmp_path / port_plot)]) == 0
    assert (tmp_path / "m.pdf").read_bytes()[:5] == b"%PDF-"


@pytest.mark.parametrize("dpi", ["0", "5", "5000", "nan"])
def test_a_dpi_out_of_range_is_a_usage_error(tmp_path, dpi, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", RIG, "--plot", str(tmp_path / "a.png"), "--dpi", dpi])
    assert exc.value.code == 2 and not (tmp_path / "a.png").exists()


def test_sweep_json_and_parquet_carry_units_and_resume(tmp_path, capsys):
    base = ["sweep", RIG, "--grid", "c_e=1,2,3", "--metric", "load.mean_power", "--metric",
            "rectifier.forward.on_fraction", "--workers", "1"]
    for suffix in (".json", ".parquet"):
        out = str(tmp_path / f"s{suffix}")
        assert main([*base, "--out", out]) == 0
        assert main([*base, "--out", out]) == 0
        assert "3 points: 3 ok" in capsys.readouterr().err
        table = pd.read_parquet(out) if suffix == ".parquet" else pd.DataFrame(json.load(open(out))["data"])
        assert table["c_e"].tolist() == [1.0, 2.0, 3.0] and (table["status"] == "ok").all()
        assert table["load.mean_power"].tolist()[0] == pytest.approx(0.2339402263113461, rel=1e-15)
    doc = json.load(open(tmp_path / "s.json"))
    assert doc["units"] == {"c_e": "N m s/rad", "load.mean_power": "W", "rectifier.forward.on_fraction": "1"}
    assert doc["provenance"]["kind"] == "sweep"
    fields = pq.read_schema(tmp_path / "s.parquet")
    assert fields.field("c_e").metadata == {b"unit": b"N m s/rad"} and fields.field("status").metadata is None


def test_a_json_sweep_of_another_study_is_refused(tmp_path, capsys):
    out = str(tmp_path / "s.json")
    assert main(["sweep", RIG, "--grid", "c_e=1,2", "--workers", "1", "--out", out]) == 0
    assert main(["sweep", RIG, "--grid", "J_g=1,2", "--workers", "1", "--out", out]) == 1
    assert "holds a study over c_e, not J_g" in capsys.readouterr().err
    (tmp_path / "x.json").write_text("[1, 2]")
    assert main(["sweep", RIG, "--grid", "c_e=1,2", "--workers", "1", "--out", str(tmp_path / "x.json")]) == 1
    assert "not a JSON file of a sweep" in capsys.readouterr().err


def test_a_record_written_by_simulate_is_read_back_with_its_units(tmp_path):
    from regshock_net.io.records import read_record
    assert main(["simulate", RIG, "--t-end", "1", "--points", "11", "--out", str(tmp_path / "r.csv")]) == 0
    rec = read_record(tmp_path / "r.csv")
    assert "load.flow" in rec.columns and np.allclose(rec.times, np.linspace(0, 1, 11))


def test_headers_units_and_mathtext():
    assert header("c_e", "N m s/rad") == "c_e [N m s/rad]" and header("status", "") == "status"
    assert split_header("load.flow [N m]") == ("load.flow", "N m") and split_header("t") == ("t", None)
    assert mathtext_unit("m/s^2") == "m/s$^{2}$" and mathtext_unit("kg*m^2") == "kg m$^{2}$"
    assert mathtext_name("Y_{body,ground}") == "$Y_{\\mathrm{body,ground}}$"
    assert mathtext_name("H_{load.flow/src}") == "$H_{\\mathrm{load.flow/src}}$"
    nl = rn.load_netlist(RIG)
    assert parameter_units(nl.network) == {"J_g": "kg m^2", "c_e": "N m s/rad"}
    model = rn.Model(nl.network)
    assert metric_unit(model, "w_g.rms") == ("rms angular velocity", "rad/s")
    assert metric_unit(model, "w_g.wk_rms")[1] == "m/s^2"
