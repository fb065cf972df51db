"""The engine's layers (issue 7): core <- symbolic <- sim <- analyses <- io <- cli, each a
folder importing only the layers below it; no two modules import each other; components use
the vocabulary (core) alone; `import regshock_net` loads nothing heavy."""
from __future__ import annotations

import ast
import os
import pathlib
import subprocess
import sys

import grimp
import networkx as nx
import pytest

import regshock_net as rn

from helpers import ROOT
LAYERS = ["core", "symbolic", "sim", "analyses", "io", "design", "cli"]
HEAVY = ("sympy", "pint", "matplotlib", "networkx", "scipy.optimize")


def _python(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          cwd=ROOT, env=env).stdout.strip()


def test_import_linter_layers_contract_is_kept():
    exe = pathlib.Path(sys.executable).with_name("lint-imports")
    out = subprocess.run([str(exe) if exe.exists() else "lint-imports", "--config", str(ROOT / "pyproject.toml")],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "2 kept, 0 broken" in out.stdout


def test_layer_contract_would_catch_an_upward_import():
    """The contract is not vacuous: grimp sees every layer and the imports between them."""
    graph = grimp.build_graph("regshock_net")
    modules = graph.modules
    for layer in LAYERS:
        assert any(m.startswith(f"regshock_net.{layer}.") for m in modules), layer
    assert graph.direct_import_exists(importer="regshock_net.sim.model",
                                      imported="regshock_net.symbolic.reduction")
    assert graph.find_shortest_chain(importer="regshock_net.core.network",
                                     imported="regshock_net.symbolic.reduction") is None


def test_no_import_cycles_between_modules():
    graph = grimp.build_graph("regshock_net")
    g = nx.DiGraph()
    for m in graph.modules:
        for imported in graph.find_modules_directly_imported_by(m):
            if imported.startswith("regshock_net") and m != "regshock_net":
                g.add_edge(m, imported)
    # the top package only names the public API for type checkers (resolved lazily at run time)
    assert list(nx.simple_cycles(g)) == []


def test_every_layer_folder_says_what_it_is_and_may_import():
    pkg = ROOT / "regshock_net"
    for i, layer in enumerate(LAYERS):
        doc = ast.get_docstring(ast.parse((pkg / layer / "__init__.py").read_text()))
        assert doc and doc.lower().startswith(layer), layer
        if layer == "core":
            assert "no other layer" in doc
        elif layer == "cli":
            assert "nothing imports it" in doc
        else:
            assert "Imports " in doc and LAYERS[i - 1] in doc, layer


def test_components_import_only_the_core_layer():
    for path in (ROOT / "components").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module.startswith("regshock_net"):
                    assert node.module.startswith("regshock_net.core"), (path.name, node.module)


def test_engine_below_io_knows_no_particular_device():
    for layer in ("core", "symbolic", "sim", "analyses"):
        for path in (ROOT / "regshock_net" / layer).glob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom):
                    mod = ("." * node.level) + (node.module or "")
                    names = [a.name for a in node.names]
                    assert "components" not in mod and "models" not in mod, (path, mod)
                    assert "components" not in names and "models" not in names, (path, names)


def test_import_regshock_net_loads_nothing_heavy():
    out = _python("import regshock_net, sys; print(sorted(m for m in %r if m in sys.modules))" % (HEAVY,))
    assert out == "[]"


def test_help_parser_loads_no_numerics():
    out = _python("import sys; from regshock_net.cli import build_parser; build_parser(); "
                  "print(sorted(m for m in ('numpy', 'yaml') + %r if m in sys.modules))" % (HEAVY,))
    assert out == "[]"


@pytest.mark.parametrize("name", rn.__all__)
def test_public_names_resolve_from_the_top_level(name):
    assert getattr(rn, name) is not None


def test_unknown_top_level_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nosuch'"):
        rn.nosuch  # noqa: B018


def test_no_engine_file_is_much_over_500_lines():
    for path in (ROOT / "regshock_net").rglob("*.py"):
        assert len(path.read_text().splitlines()) <= 520, path


def test_import_regshock_net_does_not_load_the_design_layer():
    out = _python("import regshock_net as rn, sys; rn.simulate; rn.sweep; "
                  "print([m for m in sys.modules if m.startswith('regshock_net.design')])")
    assert out == "[]"


def test_design_is_one_name_as_function_and_as_package():
    """``rn.design(...)`` runs the chapter 7 procedure whether the package was imported first."""
    out = _python("import regshock_net.design.spec, regshock_net as rn; "
                  "from regshock_net.design.vehicle_design import design as run; "
                  "print(callable(rn.design), rn.design is __import__('sys').modules['regshock_net.design'])")
    assert out == "True True"


def test_components_contract_would_catch_an_import_above_core(tmp_path):
    """The forbidden contract on components/ is not vacuous: a copy of the tree in which a
    component imports sim breaks it."""
    import shutil
    for part in ("regshock_net", "components", "pyproject.toml"):
        src = ROOT / part
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / part)
    with open(tmp_path / "components" / "macros.py", "a") as f:
        f.write("\nfrom regshock_net.sim import model as _model  # noqa\n")
    exe = pathlib.Path(sys.executable).with_name("lint-imports")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")} | {"PYTHONPATH": str(tmp_path)}
    out = subprocess.run([str(exe) if exe.exists() else "lint-imports", "--config", str(tmp_path / "pyproject.toml")],
                         capture_output=True, text=True, cwd=tmp_path, env=env)
    assert out.returncode != 0 and "Components use the vocabulary (core) alone BROKEN" in out.stdout, out.stdout
