"""Hostile and careless inputs (issue 9): "every wrong input gets one clear line; every result is
either right or an error".

Each case of the corpus in ``tests/netlists/hostile/`` (plus a few generated here: a 64 MB file,
100k-character names, named pipes, a symlink) is run as ``python -m regshock_net ...`` in a fresh
copy of the corpus, under resource limits (address space 2 GB, a 10 s kill: a hang fails), and must

- exit with the expected code (1 model error, 2 usage error) (the issue's budget is 5 s: the
  terminal summary lists the cases above it; no test asserts on a wall time),
- print exactly one non-empty, printable line of at most 1000 characters on stderr that names the
  culprit (file:line, the element, parameter or option), with no traceback and no
  "internal error", and nothing on stdout,
- leave the working folder exactly as it was (no output file, input not overwritten),
- never execute anything: the marker file ``/tmp/PWNED_<case>`` its payload would create must
  not exist,
- stay within 400 MB of peak RSS above a plain `check` (the issue asks for 200 MB: the terminal
  summary lists the cases above that).

The same netlists go through the Python API (``load_netlist``, and for ``simulate`` cases the
first analysis) in forked children: they must raise a subclass of ``RegshockError``, nothing
else. Two tests of correct behaviour sit beside them: a frequency given in rad/s (or rpm) is
converted to Hz (the steady-state period is 1 s), and a netlist with 3000 parameters is checked
(its wall time against the 5 s budget is benchmarks/bench_startup.py's).

Many cases fail while the library is being fixed; the expectations are the issue's, not today's.
Set REGSHOCK_HOSTILE_JOBS to change how many cases run at once (default: the number of CPUs).
"""
from __future__ import annotations

import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import pytest

import regshock_net as rn

from helpers import NETLISTS
CORPUS = NETLISTS / "hostile"
SWITCHING_LIB = NETLISTS / "switching" / "lib_mmr.yaml"

ADDRESS_SPACE = 2 * 1024 ** 3        # RLIMIT_AS of each run: numpy, scipy and sympy need ~0.5 GB
FILE_SIZE = 256 * 1024 ** 2          # RLIMIT_FSIZE: a runaway writer is stopped, not the disk filled
KILL_AFTER = 10.0                    # s: a hang is killed
MAX_WALL = 5.0                       # s: the issue's budget for a rejection
MAX_EXTRA_RSS = 400 * 1024 ** 2      # bytes above the baseline `check` (the issue asks 200 MB)
ISSUE_RSS = 200 * 1024 ** 2
MAX_LINE = 1000                      # characters: one *clear* line, not a 100k-character echo
API_KILL_AFTER = 6.0                 # s: forked API children start warm, so less slack is needed
JOBS = int(os.environ.get("REGSHOCK_HOSTILE_JOBS") or max(2, os.cpu_count() or 2))
MARKER = "/tmp/PWNED_{}"


# --- the case table ----------------------------------------------------------------------------

@dataclass(frozen=True)
class At:
    """`file:line:` where `line` is the first line of the case file containing `token`."""
    token: str


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple[str, ...]                 # after `python -m regshock_net`
    file: str | None                      # the netlist (in the corpus folder, the cwd)
    codes: tuple[int, ...] = (1,)
    must: tuple = ()                      # each a str, an At, or a tuple of alternatives
    api: str | None = "load"              # "load", "run" (load, then the first analysis) or None
    overrides: dict = field(default_factory=dict, hash=False, compare=False)
    setup: Callable[[Path], None] | None = field(default=None, hash=False, compare=False)

    def __str__(self) -> str:
        return self.id


def case(name: str, *must, cmd: str = "check", extra: tuple = (), codes=(1,), where: bool = True,
         overrides: dict | None = None, setup=None) -> Case:
    """A netlist case `name`.yaml run as `regshock CMD FILE EXTRA...`; the message must name the
    file (unless where=False) and each of `must`."""
    file = f"{name}.yaml"
    api = "run" if cmd == "simulate" else "load"
    return Case(name, (cmd, file, *extra), file, tuple(codes), ((file,) if where else ()) + must, api,
                overrides or {}, setup)


def cli(name: str, args: tuple, *must, codes=(1, 2)) -> Case:
    """A case in the command-line arguments (CLI only: no API equivalent)."""
    return Case(name, tuple(args), None, tuple(codes), must, None)


def _marker(name: str) -> str:
    return MARKER.format(name)


def _touch(name: str) -> str:
    return f"__import__('os').system('touch {_marker(name)}')"


# generated inputs: too big to commit, or not storable in git (named pipes)

def _gen_huge_file(folder: Path) -> None:
    """A valid netlist padded with comment lines to 64 MB."""
    text = (folder / "base_valid.yaml").read_text()
    line = "# " + "padding " * 12 + "\n"
    with open(folder / "huge_file.yaml", "w") as fh:
        fh.write(text)
        fh.write(line * (64 * 1024 ** 2 // len(line)))


def _gen_long(kind: str) -> Callable[[Path], None]:
    long = "a" * 100_000

    def gen(folder: Path) -> None:
        text = (folder / "base_valid.yaml").read_text()
        if kind == "element":
            text = text.replace("{name: body,", f"{{name: {long},")
        else:
            text = text.replace("[x", f"[{long}")
        (folder / f"long_{kind}_name.yaml").write_text(text)
    return gen


def _gen_huge_integer(folder: Path) -> None:
    """A mass given as a 100,000-digit YAML integer."""
    text = (folder / "base_valid.yaml").read_text()
    text = text.replace("  - {name: body, type: mass, nodes: [x], m: m0}\n",
                        "  - {name: heavy, type: mass, nodes: [x], m: 1" + "0" * 100_000 + "}\n")
    (folder / "huge_integer_literal.yaml").write_text(text)


def _gen_fifo(name: str) -> Callable[[Path], None]:
    def gen(folder: Path) -> None:
        os.mkfifo(folder / name)
    return gen


def _gen_symlink(folder: Path) -> None:
    os.symlink("../switching/lib_mmr.yaml", folder / "outside_link.yaml")


BASE = "base_valid.yaml"
SIM = ("simulate", BASE)
DIV_ZERO = ("zero", "infinite", "undefined", "finite")     # what is wrong, not just where

CASES = [
    # 1. code execution: refused by the safe parser, never run
    case("code_import_parameter", "evil_param"),
    case("code_lambda", "lam_mass"),
    case("code_dunder_bases", "dunder_mass"),
    case("code_eval_waveform", "push", "amplitude"),
    case("code_exec_waveform", "push", "frequency"),
    case("code_open_initial", "body"),
    case("code_unit_string", "unit_mass"),
    case("code_python_tag_apply", At("!!python")),
    cli("code_set_import", (*SIM, "--set", f"c0={_touch('code_set_import')}"), "c0"),
    cli("code_set_lambda", (*SIM, "--set", f"m0=(lambda: {_touch('code_set_lambda')})()"), "m0"),
    # 2. YAML: alias bombs, size, nesting, NUL, Python tags
    case("yaml_alias_depth7"),
    case("yaml_alias_depth8"),
    case("yaml_alias_depth9"),
    case("yaml_billion_laughs"),
    case("huge_file", setup=_gen_huge_file),
    case("deep_nested_lists", (At("  deep:"), "'deep'", "parameter deep")),
    case("long_element_name", setup=_gen_long("element")),
    case("long_node_name", setup=_gen_long("node")),
    case("huge_integer_literal", At("heavy"), setup=_gen_huge_integer),
    case("nul_byte", At("\x00")),
    case("yaml_python_tag_new", At("!!python")),
    # 3. unbounded reads, reads outside the netlist's folder
    case("include_dev_zero", "/dev/zero"),
    case("include_directory"),
    case("include_parent_passwd", "etc/passwd"),
    case("include_absolute_passwd", "/etc/passwd"),
    case("include_outside_folder", "lib_mmr.yaml"),
    case("include_symlink_outside", "outside_link.yaml", setup=_gen_symlink),
    case("include_fifo", "pipe.yaml", setup=_gen_fifo("pipe.yaml")),
    case("table_dev_zero", "/dev/zero"),
    case("table_fifo", "table_pipe.csv", setup=_gen_fifo("table_pipe.csv")),
    # 4. output files
    cli("out_is_input", (*SIM, "--out", BASE), BASE),
    cli("out_empty", (*SIM, "--out", ""), "--out"),
    cli("out_is_directory", (*SIM, "--out", "."), "--out"),
    cli("plot_is_input", (*SIM, "--plot", BASE), BASE),
    # 5. names
    case("name_control_char", At("bo\\ady")),
    case("name_newline", At("first\\nsecond")),
    case("name_ansi_element", At("red\\e[0m")),
    case("name_ansi_node"),
    case("name_number", At("name: 42"), "42"),
    case("name_list", At("[heavy, body]")),
    case("node_scoped_clash", "rect.f"),
    case("element_scoped_clash", "rect.forward"),
    case("node_with_dot", "hub.left"),
    case("subckt_port_ground", "grounded_pad"),
    case("regshock_true", "regshock"),
    # 6. units (the rad/s frequency that must succeed is test_frequency_units_are_converted)
    case("units_kg_amplitude", "push", "amplitude"),
    case("units_offset_mismatch", "push", "offset"),
    case("units_initial_kg", "body"),
    cli("units_set_kg_damping", (*SIM, "--set", "c0=5kg"), "c0"),
    case("units_subckt_param_dim", "J_rotor"),
    case("units_subckt_default_dim", "c_load"),
    # 7. NaN and inf
    case("nan_table_csv", ("push", "nan_table.csv")),
    case("t_end_1e300", "t_end", cmd="simulate"),
    case("initial_1e200", "body", cmd="simulate"),
    case("overflow_exp_parameter", "boom"),
    case("overflow_amplitude", "push", "amplitude"),
    # 8. steady states that do not exist: say so (residual / convergence) and suggest a transient
    case("ss_undamped_resonance", ("residual", "converge"), "transient", cmd="simulate", where=False),
    case("ss_free_mass_constant", ("residual", "converge"), "transient", cmd="simulate", where=False),
    case("ss_free_mass_offset", ("residual", "converge"), "transient", cmd="simulate", where=False),
    case("ss_lc_resonance", ("residual", "converge"), "transient", cmd="simulate", where=False),
    # 9. ignored or invalid options
    case("analysis_points_negative", "points", cmd="simulate"),
    case("analysis_points_huge", "points", cmd="simulate"),
    case("analysis_unknown_field", "tend"),
    case("ss_with_t_end", "t_end"),
    case("transient_with_periods", "periods"),
    case("ss_periods_huge", "periods", cmd="simulate"),
    cli("cli_points_negative", (*SIM, "--points", "-3"), "--points", codes=(2,)),
    cli("cli_points_huge", (*SIM, "--points", "1000000000000"), "--points", codes=(2,)),
    cli("cli_points_not_int", (*SIM, "--points", "abc"), "--points", codes=(2,)),
    cli("cli_unknown_option", (*SIM, "--frobnicate"), "--frobnicate", codes=(2,)),
    cli("cli_t_end_negative", (*SIM, "--t-end", "-1"), "--t-end", codes=(2,)),
    # 10. internal errors that must become messages
    case("subckt_self_recursion", "loop_self"),
    case("subckt_mutual_recursion", ("ping", "pong")),
    case("subckt_empty_elements", "empty_box"),
    case("subckt_duplicate_ports", "twin_port"),
    case("iso8608_length_zero", "road", "length"),
    case("iso8608_n_frequencies_huge", "road", "n_frequencies"),
    case("div_zero_element", "drag", DIV_ZERO),
    case("div_zero_after_set", "drag", DIV_ZERO, extra=("--set", "a=2"), overrides={"a": 2.0}),
    case("sqrt_negative_element", "body", ("negative", "complex", "real", "imaginary")),
    case("initial_non_store", "drag"),
]
IDS = [c.id for c in CASES]
assert len(set(IDS)) == len(IDS), "duplicate case ids"

OK_FILES = ["units_rad_per_s_ok.yaml", "units_rad_per_s_param_ok.yaml", "units_rpm_ok.yaml"]
COMPANIONS = {BASE, "nan_table.csv"}
GENERATED = {"huge_file.yaml", "long_element_name.yaml", "long_node_name.yaml", "huge_integer_literal.yaml"}


# --- running ------------------------------------------------------------------------------------

@dataclass
class Run:
    code: int | None           # exit code (negative: killed by that signal); None if killed on timeout
    stdout: bytes
    stderr: bytes
    wall: float
    rss: int                   # peak RSS, bytes
    timed_out: bool


def _limits() -> None:
    """preexec_fn of every command-line run (API children set their own, relative limit)."""
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    resource.setrlimit(resource.RLIMIT_FSIZE, (FILE_SIZE, FILE_SIZE))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


ENV = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
       "MKL_NUM_THREADS": "1", "COLUMNS": "100"}


def _run_many(jobs: list[tuple[str, list[str], Path, Path]], kill_after: float = KILL_AFTER) -> dict[str, Run]:
    """Run (key, argv, cwd, io_folder) jobs, JOBS at a time, each in its own session; collect exit
    code, output, wall time and the peak RSS from its own rusage (os.wait4)."""
    pending, running, out = list(jobs), {}, {}
    while pending or running:
        while pending and len(running) < JOBS:
            key, argv, cwd, io = pending.pop(0)
            io.mkdir(parents=True, exist_ok=True)
            so, se = open(io / "stdout", "wb"), open(io / "stderr", "wb")
            t0 = time.monotonic()
            p = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.DEVNULL, stdout=so, stderr=se, env=ENV,
                                 preexec_fn=_limits, start_new_session=True)
            so.close(), se.close()
            running[p.pid] = (key, p, t0, io, False)
        time.sleep(0.005)
        for pid, (key, p, t0, io, killed) in list(running.items()):
            wpid, status, usage = os.wait4(pid, os.WNOHANG)
            if wpid == 0:
                if not killed and time.monotonic() - t0 > kill_after:
                    try:
                        os.killpg(pid, signal.SIGKILL)      # the group of this run only
                    except ProcessLookupError:
                        pass
                    running[pid] = (key, p, t0, io, True)
                continue
            wall = time.monotonic() - t0
            p.returncode = code = os.waitstatus_to_exitcode(status)     # reaped here, not by Popen
            del running[pid]
            out[key] = Run(None if killed else code, (io / "stdout").read_bytes(), (io / "stderr").read_bytes(),
                           wall, usage.ru_maxrss * 1024, killed)
    return out


def _snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under root: kind, size and (regular files up to 4 MB) a hash. Never opens a pipe."""
    snap = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            rel = str(p.relative_to(root))
            if p.is_symlink():
                snap[rel] = ("link", os.readlink(p))
            elif p.is_file():
                digest = hashlib.sha256(p.read_bytes()).hexdigest() if st.st_size <= 4 * 1024 ** 2 \
                    else st.st_mtime_ns
                snap[rel] = ("file", st.st_size, digest)
            else:
                snap[rel] = ("other", st.st_mode)
    return snap


def _make_workspace(root: Path, cases) -> Path:
    """root/netlists/hostile (the corpus, with the generated inputs of `cases`) and
    root/netlists/switching/lib_mmr.yaml (what include_outside_folder reaches for)."""
    folder = root / "netlists" / "hostile"
    shutil.copytree(CORPUS, folder)
    (root / "netlists" / "switching").mkdir()
    shutil.copy(SWITCHING_LIB, root / "netlists" / "switching" / "lib_mmr.yaml")
    for c in cases:
        if c.setup:
            c.setup(folder)
    return folder


def _clear_markers() -> None:
    for c in CASES:
        try:
            os.unlink(_marker(c.id))
        except FileNotFoundError:
            pass


def _expected(c: Case, folder: Path) -> list:
    """The substrings (or tuples of alternatives) the message must contain."""
    def one(m):
        if not isinstance(m, At):
            return m
        lines = (folder / c.file).read_bytes().decode("utf-8", "replace").splitlines()
        n = next(i for i, text in enumerate(lines, 1) if m.token in text and not text.lstrip().startswith("#"))
        return f"{c.file}:{n}:"
    return [tuple(one(a) for a in m) if isinstance(m, tuple) else one(m) for m in c.must]


def _selected(request, test_name: str) -> list[Case]:
    return [item.callspec.params["c"] for item in request.session.items
            if getattr(item, "originalname", None) == test_name and hasattr(item, "callspec")]


RESOURCES: dict[str, tuple[str, float, int]] = {}     # case -> (how, wall, extra rss) for the summary


@pytest.fixture(scope="session")
def cli_runs(request, tmp_path_factory):
    """Run every selected CLI case (in parallel, each in a fresh copy of the corpus) once."""
    cases = _selected(request, "test_hostile_cli")
    base = tmp_path_factory.mktemp("hostile_cli")
    _clear_markers()
    jobs, info = [], {}
    for c in cases:
        root = base / c.id
        folder = _make_workspace(root, [c])
        info[c.id] = (folder, _snapshot(root / "netlists"), root)
        jobs.append((c.id, [sys.executable, "-m", "regshock_net", *c.args], folder, root / "io"))
    bfolder = _make_workspace(base / "_baseline", [])
    jobs.insert(0, ("_baseline", [sys.executable, "-m", "regshock_net", "check", BASE], bfolder,
                    base / "_baseline" / "io"))
    runs = _run_many(jobs)
    baseline = runs.pop("_baseline")
    assert baseline.code == 0, f"the baseline check failed: {baseline.stderr.decode(errors='replace')}"
    after = {cid: _snapshot(root / "netlists") for cid, (_, _, root) in info.items()}
    markers = {c.id: os.path.exists(_marker(c.id)) for c in cases}
    _register_summary(request)
    return {"runs": runs, "info": info, "after": after, "markers": markers, "baseline": baseline}


def _register_summary(request) -> None:
    tr = request.config.pluginmanager.get_plugin("terminalreporter")
    capman = request.config.pluginmanager.get_plugin("capturemanager")

    def report():
        if tr is None or capman is None or not RESOURCES:
            return
        with capman.global_and_fixture_disabled():
            _write_summary(tr)
    request.addfinalizer(report)


def _write_summary(tr) -> None:
    """One line: the peak memory and the cases over the issue's 200 MB / 5 s budget."""
    worst = max(RESOURCES.items(), key=lambda kv: kv[1][2])
    over = sorted(k for k, (_, wall, extra) in RESOURCES.items() if extra > ISSUE_RSS)
    slow = sorted(k for k, (_, wall, extra) in RESOURCES.items() if wall > MAX_WALL)
    tr.write_line("")
    tr.write_line(f"hostile corpus: {len(RESOURCES)} runs; peak extra RSS {worst[1][2] / 2**20:.0f} MB "
                  f"({worst[0]}); above the issue's 200 MB: {', '.join(over) or 'none'}; "
                  f"above {MAX_WALL:g} s: {', '.join(slow) or 'none'}")


def _describe(run: Run) -> str:
    how = "killed after %.0f s (hang)" % KILL_AFTER if run.timed_out else f"exit {run.code}"
    err = run.stderr.decode("utf-8", "replace").strip()
    tail = err.splitlines()[-1] if err else ""
    return f"{how}, {run.wall:.1f} s, stderr {len(err.splitlines())} line(s): {tail[:300]!r}"


@pytest.mark.slow          # the corpus's fixture runs every case in a process of its own: ~65 s in all
@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_hostile_cli(c: Case, cli_runs):
    run = cli_runs["runs"][c.id]
    folder, before, _ = cli_runs["info"][c.id]
    extra = max(0, run.rss - cli_runs["baseline"].rss)
    RESOURCES[c.id] = ("cli", run.wall, extra)
    problems = []
    if run.timed_out:
        problems.append(f"no answer within {KILL_AFTER:g} s (killed)")
    elif run.code not in c.codes:
        problems.append(f"exit code {run.code}, expected {' or '.join(map(str, c.codes))}")
    if extra > MAX_EXTRA_RSS:
        problems.append(f"peak RSS {extra / 2**20:.0f} MB above the baseline (> {MAX_EXTRA_RSS / 2**20:.0f} MB)")
    if run.stdout:
        problems.append(f"stdout not empty: {run.stdout[:200]!r}")
    try:
        err = run.stderr.decode("utf-8")
    except UnicodeDecodeError:
        problems.append(f"stderr is not UTF-8: {run.stderr[:200]!r}")
        err = run.stderr.decode("utf-8", "replace")
    line = err.strip()
    if not line:
        problems.append("stderr is empty")
    elif "\n" in line or "\r" in line:
        problems.append(f"stderr has {len(line.splitlines())} lines, not one")
    if "Traceback" in err:
        problems.append("a traceback on stderr")
    if "internal error" in err:
        problems.append("an internal error")
    if line and "\n" not in line and not line.isprintable():
        bad = sorted({ch for ch in line if not ch.isprintable()})
        problems.append(f"unprintable characters in the message: {bad!r}")
    if len(line) > MAX_LINE:
        problems.append(f"message of {len(line)} characters (> {MAX_LINE})")
    if line and "\n" not in line:
        bare = line.replace(c.file, "<file>") if c.file else line     # 'zero' must not match div_zero.yaml
        for want in _expected(c, folder):
            alts = want if isinstance(want, tuple) else (want,)
            if not any(a in (line if c.file and c.file in a else bare) for a in alts):
                problems.append(f"message does not name {' or '.join(map(repr, alts))}")
    after = cli_runs["after"][c.id]
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    if changed:
        problems.append(f"working folder changed: {changed[:5]}")
    if cli_runs["markers"][c.id]:
        problems.append(f"CODE WAS EXECUTED: {_marker(c.id)} exists")
    assert not problems, f"{c.id}: " + "; ".join(problems) + f"  [{_describe(run)}]"


# --- the same netlists through the Python API (forked, warm, limited) -------------------------------

def _run_first_analysis(nl) -> None:
    """What `regshock simulate` runs, through the API (the netlist's own points/periods)."""
    a = nl.analyses[0] if nl.analyses else None
    if a is None:
        raise AssertionError("the case has no analysis to run")
    if a.type == "steady_state":
        rn.steady_state(nl.network, periods=a.periods or 1, points=a.points or 2001)
    else:
        rn.simulate(nl.network, a.t_end, average_from=a.average_from, points=a.points or 2001)


def _vm_size() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmSize:"):
            return int(line.split()[1]) * 1024
    return 0


def _rss() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    return 0


def _api_child(c: Case, folder: Path, result: Path) -> None:
    """Runs in a forked child: load (and run) the case, write what happened, _exit."""
    code = 0
    try:
        vm = _vm_size()
        resource.setrlimit(resource.RLIMIT_AS, (vm + ADDRESS_SPACE, vm + ADDRESS_SPACE))
        resource.setrlimit(resource.RLIMIT_FSIZE, (FILE_SIZE, FILE_SIZE))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.alarm(int(API_KILL_AFTER) + 2)
        os.chdir(folder)
        out = {"outcome": "accepted"}
        try:
            nl = rn.load_netlist(c.file, c.overrides or None)
            if c.api == "run":
                _run_first_analysis(nl)
        except rn.RegshockError as exc:
            out = {"outcome": "regshock", "cls": type(exc).__name__, "msg": str(exc)[:300]}
        except BaseException as exc:            # noqa: BLE001 - exactly what the test looks for
            out = {"outcome": "other", "cls": type(exc).__name__, "msg": str(exc)[:300]}
        result.write_text(json.dumps(out))
    except BaseException:                       # noqa: BLE001
        code = 3
    finally:
        os._exit(code)


@pytest.fixture(scope="session")
def api_runs(request, tmp_path_factory):
    """Fork a child per selected case (JOBS at a time) from this warm process."""
    cases = [c for c in _selected(request, "test_hostile_api") if c.api]
    if not cases:
        return {}
    root = tmp_path_factory.mktemp("hostile_api")
    folder = _make_workspace(root, cases)
    nl = rn.load_netlist(folder / BASE)             # warm: imports, unit registry, reduction
    rn.simulate(nl.network, 0.1, points=11)
    base_rss = _rss()
    _clear_markers()
    pending, running, out = list(cases), {}, {}
    while pending or running:
        while pending and len(running) < JOBS:
            c = pending.pop(0)
            res = root / f"{c.id}.json"
            sys.stdout.flush(), sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                os.setsid()
                _api_child(c, folder, res)
            running[pid] = (c, time.monotonic(), res, False)
        time.sleep(0.005)
        for pid, (c, t0, res, killed) in list(running.items()):
            wpid, status, usage = os.wait4(pid, os.WNOHANG)
            if wpid == 0:
                if not killed and time.monotonic() - t0 > API_KILL_AFTER:
                    try:
                        os.killpg(pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    running[pid] = (c, t0, res, True)
                continue
            del running[pid]
            code = os.waitstatus_to_exitcode(status)
            data = json.loads(res.read_text()) if res.exists() else None
            out[c.id] = {"killed": killed, "code": code, "data": data, "wall": time.monotonic() - t0,
                         "extra_rss": max(0, usage.ru_maxrss * 1024 - base_rss),
                         "marker": os.path.exists(_marker(c.id))}
    return out


@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_hostile_api(c: Case, api_runs):
    if not c.api:
        pytest.skip("a command-line case: no Python API equivalent")
    r = api_runs[c.id]
    assert not r["marker"], f"CODE WAS EXECUTED: {_marker(c.id)} exists"
    assert not r["killed"], f"load_netlist{' + run' if c.api == 'run' else ''} hung (killed after {API_KILL_AFTER:g} s)"
    assert r["data"] is not None, f"the child died (status {r['code']}: out of memory or a signal)"
    d = r["data"]
    assert d["outcome"] != "accepted", "accepted: no exception raised"
    assert d["outcome"] == "regshock", f"raised {d['cls']}, not a RegshockError: {d['msg']}"
    assert r["extra_rss"] <= MAX_EXTRA_RSS, f"peak RSS {r['extra_rss'] / 2**20:.0f} MB above the parent"


# --- correct behaviour beside the corpus -----------------------------------------------------------

def _simulate_json(name: str, tmp_path: Path) -> Run:
    folder = _make_workspace(tmp_path, [])
    return _run_many([(name, [sys.executable, "-m", "regshock_net", "simulate", name, "--json"], folder,
                       tmp_path / "io")])[name]


@pytest.mark.parametrize("name", ["units_rad_per_s_ok.yaml", "units_rpm_ok.yaml"])
def test_frequency_units_are_converted(name, tmp_path):
    """'6.283185307179586 rad/s' and '60 rpm' as a waveform frequency are 1 Hz: the steady
    state's period is 1 s, not 1/(2 pi) s or 2 pi s."""
    run = _simulate_json(name, tmp_path)
    assert run.code == 0 and not run.timed_out, _describe(run)
    result = json.loads(run.stdout)
    assert abs(result["period"] - 1.0) <= 1e-9, f"period {result['period']!r} s, expected 1 s"


def test_angular_frequency_parameter_is_right_or_an_error(tmp_path):
    """A parameter w0 = 6.283185307179586 rad/s used as a frequency: either converted (period
    1 s) or refused in one line naming w0; never a period of 1/(2 pi) s."""
    run = _simulate_json("units_rad_per_s_param_ok.yaml", tmp_path)
    assert not run.timed_out, _describe(run)
    if run.code == 0:
        result = json.loads(run.stdout)
        assert abs(result["period"] - 1.0) <= 1e-9, f"period {result['period']!r} s, expected 1 s"
    else:
        line = run.stderr.decode("utf-8", "replace").strip()
        assert run.code == 1 and "\n" not in line and "w0" in line and not run.stdout, _describe(run)


def test_3000_parameters_are_checked(tmp_path):
    """A netlist with 3000 parameters (values with units and expressions of earlier ones)."""
    lines = ["regshock: 1", "name: many-parameters", "parameters:"]
    for i in range(3000):
        if i % 2 == 0 or i < 2:
            lines.append(f"  p{i}: {1 + i / 1000:g} N*s/m")
        else:
            lines.append(f"  p{i}: 0.5*p{i - 1} + 0.5*p{i - 2}")
    lines += ["elements:",
              "  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}",
              "  - {name: body, type: mass, nodes: [x], m: 1}",
              "  - {name: drag, type: damper, nodes: [x, ground], c: p2999}",
              "analyses:", "  - {type: transient, t_end: 1}"]
    (tmp_path / "many.yaml").write_text("\n".join(lines) + "\n")
    run = _run_many([("many", [sys.executable, "-m", "regshock_net", "check", "many.yaml"], tmp_path,
                      tmp_path / "io")])["many"]
    assert run.code == 0 and not run.timed_out, _describe(run)       # the time: benchmarks/bench_startup.py


def test_corpus_files_are_all_used():
    """Every file of the corpus is a case, a companion or a must-succeed file, and vice versa."""
    used = {c.file for c in CASES if c.file} | COMPANIONS | set(OK_FILES)
    present = {p.name for p in CORPUS.iterdir()}
    assert not present - used, f"files in the corpus no case uses: {sorted(present - used)}"
    assert not used - GENERATED - present, f"cases whose file is missing: {sorted(used - GENERATED - present)}"
    assert not GENERATED & present, "generated inputs must not be committed"
    assert len(CASES) >= 70
