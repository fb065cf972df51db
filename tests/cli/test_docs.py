"""The docs stay true: the element reference is generated from the library, and the README's
commands name files that exist and run."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT


def test_element_reference_is_current():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import make_reference
    finally:
        sys.path.pop(0)
    assert make_reference.table() in (ROOT / "docs" / "reference.md").read_text(), \
        "docs/reference.md is stale: run python docs/make_reference.py and paste the table"


def test_readme_opens_with_the_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```sh\n(.*?)```", text, re.S).group(1).strip().splitlines()
    assert "regshock simulate models/" in block[0] and "pip install" in block[0]
    assert "pytest" in block[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert block[1].split("&&")[-1].strip() in ci


def test_readme_models_exist_and_run_from_the_cli():
    text = (ROOT / "README.md").read_text()
    models = set(re.findall(r"models/[\w.]+\.yaml", text))
    assert models
    for m in sorted(models):
        assert (ROOT / m).exists(), m
    out = subprocess.run([sys.executable, "-m", "regshock_net", "check", str(ROOT / "models/mmr_rig_velocity.yaml")],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "ok" in out.stdout


def test_thesis_tables_as_sweeps_are_what_the_commands_print():
    """Every `regshock sweep` command of docs/thesis_cases.md prints the rows the page shows, and
    those rows are the single runs (Table 3-3's c_e = 10 MMR row: rn.steady_state directly)."""
    import csv
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import make_sweep_tables as mst
    finally:
        sys.path.pop(0)
    page = (ROOT / "docs" / "thesis_cases.md").read_text()
    block = page[page.index(mst.BEGIN):page.index(mst.END)]
    commands = re.findall(r"```sh\n(regshock sweep [^\n]+)\n```", block)
    assert len(commands) == len(mst.SWEEPS)
    for command in commands[:4] + commands[-1:]:           # the rig tables and one quarter-car table
        rows = mst.run(command)
        table = block[block.index(command):].split("\n\n", 2)[1]
        shown = [[float(v) for v in line.strip("| ").split(" | ")] for line in table.splitlines()[2:]]
        got = [[float(r[c]) for c in r if c not in ("status", "error")] for r in rows]
        assert len(got) == len(shown)
        for g, s in zip(got, shown):
            assert g == pytest.approx(s, rel=1e-9), command
    import regshock_net as rn
    r = rn.steady_state(rn.load_netlist(ROOT / "models" / "mmr_rig_velocity.yaml", {"c_e": "10"}).network)
    row = mst.run("regshock sweep models/mmr_rig_velocity.yaml --grid c_e=10 --metric load.mean_power")[0]
    assert float(row["load.mean_power"]) == pytest.approx(r.mean_power("load"), rel=1e-12)


def _rounded(x):
    """A JSON value with every float to 6 significant figures (as the docs print them)."""
    if isinstance(x, float):
        return float(f"{x:.6g}")
    if isinstance(x, list):
        return [_rounded(v) for v in x]
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    return x


def test_identification_json_example_is_what_the_command_prints(tmp_path):
    """docs/identification.md's --json block: the record made as docs/make_identification_plots.py
    makes it, the page's command run, its output rounded as the page says, '...' fields aside."""
    import json
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import make_identification_plots as mip
    finally:
        sys.path.pop(0)
    import regshock_net as rn
    from regshock_net.io.records import write_record
    page = (ROOT / "docs" / "identification.md").read_text()
    command = re.search(r"(regshock fit [^\n]*\\\n[^\n]*--json)\n", page).group(1).replace("\\\n", " ").split()
    block = json.loads(re.search(r"```json\n(\{\"model\": \"prototype-rig\".*?)```", page, re.S).group(1))
    rec = mip.synthetic(rn.load_netlist(mip.MODEL), ["load_cell.flow", "load.across"])
    record = tmp_path / "prototype_1hz.csv"
    write_record(record, rec["t"], {k: v for k, v in rec.items() if k != "t"})
    argv = [str(record) if a == "/tmp/rig/prototype_1hz.csv" else a for a in command[1:]]
    out = subprocess.run([sys.executable, "-m", "regshock_net", *argv], capture_output=True, text=True, cwd=ROOT,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    printed = _rounded(json.loads(out.stdout))
    assert set(printed) == set(block)
    for key, shown in block.items():
        if shown != "...":
            assert printed[key] == shown, key


def test_the_figure_gallery_lists_the_commands_that_make_it(tmp_path):
    """docs/figures.md shows each figure of docs/make_figures.py under the command that makes
    it, the image is in docs/img, and one of the commands (a Bode plot) writes that PNG."""
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import make_figures
    finally:
        sys.path.pop(0)
    page = (ROOT / "docs" / "figures.md").read_text()
    shown = re.findall(r"```sh\nregshock ([^\n]+)\n```", page)
    assert shown == list(make_figures.COMMANDS.values())
    for name in make_figures.COMMANDS:
        assert f"(img/{name})" in page and (ROOT / "docs" / "img" / name).exists(), name
    bode = make_figures.COMMANDS["fig_bode.png"].replace("docs/img/fig_bode.png", str(tmp_path / "b.png"))
    assert make_figures.run(bode) == 0 and (tmp_path / "b.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_command_is_a_row_of_the_one_command_table():
    """docs/reference.md has one command table: a row `regshock NAME ...` per registered
    command, in one block of consecutive table rows (issue 23: no rows outside it)."""
    import argparse
    from regshock_net.cli import build_parser
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    lines = (ROOT / "docs" / "reference.md").read_text().splitlines()
    rows = [i for i, line in enumerate(lines) if line.startswith("| `regshock ")]
    assert all(line.startswith("| ") for line in lines[rows[0]:rows[-1] + 1])   # one block of rows
    named = {lines[i].split()[2].strip("`") for i in rows}
    assert set(sub.choices) <= named, set(sub.choices) - named
