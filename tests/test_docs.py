"""The docs stay true: the element reference is generated from the library, and the README's
commands name files that exist and run."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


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
