"""Tests mirror the code (issue 19 item 6): every module of regshock_net/ and components/ is
imported by name by some test file (``import regshock_net.analyses.sweep``, ``from
regshock_net.sim import mode_selection`` or ``from regshock_net.sim.mode_selection import ...``;
a package counts when a module inside it is imported), and the test files' basenames are unique
(they are imported by basename: tests/conftest.py)."""
from __future__ import annotations

import ast
from collections import Counter

from helpers import ROOT, TESTS

# where each source folder is installed (pyproject: package-dir)
PACKAGES = {"regshock_net": "regshock_net", "components": "regshock_net.components"}

# Modules no test imports by name today: each is reached only through the public API (rn.simulate,
# regshock_net.components, the regshock command line run as `python -m regshock_net`). This list
# may only shrink: a module in it that a test comes to import must leave it (checked below), and a
# new module must be imported by a test of its own.
NOT_YET_IMPORTED_BY_NAME = {
    "regshock_net.__main__",                                   # run as `python -m regshock_net`
    "regshock_net.analyses.equations", "regshock_net.analyses.exact_signals",
    "regshock_net.analyses.frequency_format", "regshock_net.analyses.frequency_response",
    "regshock_net.analyses.results",
    "regshock_net.cli.comfort_commands", "regshock_net.cli.common", "regshock_net.cli.design_commands",
    "regshock_net.cli.fit_commands", "regshock_net.cli.model_commands", "regshock_net.cli.road_commands",
    "regshock_net.cli.study_commands",
    "regshock_net.components.linear", "regshock_net.components.macros",
    "regshock_net.components.transducers",
    "regshock_net.design.constraints", "regshock_net.design.netlist",
    "regshock_net.io.files", "regshock_net.io.road_reader", "regshock_net.io.sweep_plots",
    "regshock_net.io.waveform_reader",
    "regshock_net.sim.exosystem", "regshock_net.sim.flux_balance", "regshock_net.sim.interaction",
    "regshock_net.symbolic.state_equations",
}


def source_modules() -> set[str]:
    """Every module of the engine and the element library, by its installed dotted name."""
    out = set()
    for folder, package in PACKAGES.items():
        for path in (ROOT / folder).rglob("*.py"):
            parts = [package, *path.relative_to(ROOT / folder).with_suffix("").parts]
            out.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def imported_names(tree: ast.AST) -> set[str]:
    """Dotted names a file imports: `import a.b` -> a.b; `from a.b import c` -> a.b and a.b.c
    (c may be a module or a name in it); relative imports are the tests' own."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


def _test_files() -> list:
    return sorted(TESTS.rglob("test_*.py"))


def imported_by_tests() -> set[str]:
    """The modules some test file imports, with the packages that import goes through."""
    out = set()
    for path in _test_files():
        for name in imported_names(ast.parse(path.read_text(), str(path))):
            parts = name.split(".")
            out.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return out


def test_the_source_walk_sees_every_layer():
    modules = source_modules()
    for layer in ("core", "symbolic", "sim", "analyses", "io", "design", "cli"):
        assert f"regshock_net.{layer}" in modules
    assert {"regshock_net.sim.mode_selection", "regshock_net.analyses.sweep",
            "regshock_net.components.macros"} <= modules
    assert len(modules) > 80


def test_every_module_is_imported_by_a_test():
    missing = source_modules() - imported_by_tests() - NOT_YET_IMPORTED_BY_NAME
    assert not missing, f"modules that no test imports: {sorted(missing)} (write a test of each, in its layer's folder)"


def test_the_list_of_modules_not_yet_imported_only_shrinks():
    modules, imported = source_modules(), imported_by_tests()
    gone = NOT_YET_IMPORTED_BY_NAME - modules
    assert not gone, f"no longer modules: {sorted(gone)}: remove them from NOT_YET_IMPORTED_BY_NAME"
    now = NOT_YET_IMPORTED_BY_NAME & imported
    assert not now, f"now imported by a test: {sorted(now)}: remove them from NOT_YET_IMPORTED_BY_NAME"


def test_the_walk_catches_a_module_no_test_imports():
    """Not vacuous: a test importing a module by each of the three forms counts it, and a
    module without one is reported."""
    tree = ast.parse("import regshock_net.analyses.sweep\nfrom regshock_net.sim import mode_selection\n"
                     "from regshock_net.core.units import to_si\n")
    names = imported_names(tree)
    assert {"regshock_net.analyses.sweep", "regshock_net.sim.mode_selection", "regshock_net.core.units"} <= names
    assert "regshock_net.sim.exosystem" not in names


def test_test_files_have_unique_basenames():
    """Test folders have no __init__.py, so pytest imports each test file by its basename."""
    counts = Counter(p.name for p in _test_files())
    assert not [n for n, k in counts.items() if k > 1], f"test files sharing a basename: {counts.most_common(3)}"
    packages = sorted({p.parent.name for p in _test_files() if (p.parent / "__init__.py").exists()})
    assert not packages, f"test folders with an __init__.py (they would import as packages): {packages}"


def test_every_test_file_is_in_a_layer_folder():
    """tests/<layer>/test_*.py, the layers of regshock_net/ plus components/ and thesis/."""
    folders = {"core", "symbolic", "sim", "analyses", "io", "design", "cli", "components", "thesis"}
    misplaced = [str(p.relative_to(TESTS)) for p in _test_files() if p.parent.name not in folders
                 or p.parent.parent != TESTS]
    assert not misplaced, f"test files outside tests/<layer>/: {misplaced}"
