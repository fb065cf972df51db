"""No command overwrites an input (issue 20 item 2): every output (--out, --plot, design's
--out) against every input of the run (the netlist, its include: and table files, --data,
--list, the design spec and catalogue) and the other outputs, links resolved; the suffixes each
option writes; a missing folder (--mkdir); and outputs that cannot be written (/sys, /proc,
/dev/full, a read-only folder, a full disk, ulimit -f): one line, no traceback, exit 1 or 2,
the inputs byte for byte as they were and no partial file."""
from __future__ import annotations

import errno
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from regshock_net.cli import main
from regshock_net.core.errors import RegshockError
from regshock_net.io.files import atomic_output, write_error
from regshock_net.io.netlist import load_netlist

from helpers import MODELS, NETLISTS

ROOT_USER = os.geteuid() == 0

TABLE_NETLIST = """regshock: 1
name: table-push
parameters:
  m0: 2 kg
  c0: 1 N*s/m
elements:
  - {name: body, type: mass, nodes: [x], m: m0}
  - {name: drag, type: damper, nodes: [x, ground], c: c0}
  - name: push
    type: force_source
    nodes: [x, ground]
    waveform: {shape: table, file: push.csv}
analyses:
  - {type: transient, t_end: 0.1 s}
"""


@pytest.fixture
def work(tmp_path, monkeypatch):
    """A folder holding a netlist, an include netlist and its library, a table netlist and its
    CSV, a record, a points list, a design spec and a catalogue; the working folder."""
    shutil.copy(MODELS / "mmr_rig_velocity.yaml", tmp_path / "n.yaml")
    for name in ("mmr_velocity_include.yaml", "lib_mmr.yaml"):
        shutil.copy(NETLISTS / "switching" / name, tmp_path / name)
    (tmp_path / "table.yaml").write_text(TABLE_NETLIST)
    (tmp_path / "push.csv").write_text("t,F\n0,0\n0.1,1\n")
    (tmp_path / "R.csv").write_text("t,load.flow\n0,0\n0.1,0.5\n0.2,1\n")
    (tmp_path / "P.csv").write_text("c_e\n1\n2\n")
    shutil.copy(MODELS / "design_spec_example.yaml", tmp_path / "spec.yaml")
    shutil.copy(MODELS / "catalogue_ch7.yaml", tmp_path / "cat.yaml")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and not p.is_symlink()}


def one_line(err: str) -> str:
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and "internal error" not in err, err
    return err.strip()


def refused(capsys, argv, code=2) -> str:
    """Run `regshock argv`: the exit code, and its one line of stderr."""
    capsys.readouterr()
    assert main(argv) == code
    captured = capsys.readouterr()
    assert captured.out == ""
    return one_line(captured.err)


def test_the_loaded_netlist_lists_the_files_it_read(work):
    assert load_netlist("mmr_velocity_include.yaml").files == (str(work / "lib_mmr.yaml"),)
    assert load_netlist("table.yaml").files == (str(work / "push.csv"),)
    assert load_netlist("n.yaml").files == ()


CLASHES = [      # argv, the words of the message
    (["fit", "n.yaml", "--data", "R.csv", "--params", "c_e", "--plot", "R.csv"],
     "--plot R.csv: is the --data record R.csv"),
    (["sweep", "n.yaml", "--list", "P.csv", "--plot", "P.csv"], "--plot P.csv: is the --list points file P.csv"),
    (["sweep", "n.yaml", "--list", "P.csv", "--out", "P.csv"], "--out P.csv: is the --list points file P.csv"),
    (["simulate", "n.yaml", "--out", "R.csv", "--plot", "R.csv"], "--plot R.csv: is also the --out file R.csv"),
    (["sweep", "n.yaml", "--grid", "c_e=1,2", "--out", "R.csv", "--plot", "R.csv"],
     "--plot R.csv: is also the --out file R.csv"),
    (["simulate", "n.yaml", "--out", "n.yaml"], "--out n.yaml: is the input netlist n.yaml"),
    (["mobility", "n.yaml", "--port", "w_g", "--plot", "n.yaml"], "--plot n.yaml: is the input netlist n.yaml"),
    (["simulate", "mmr_velocity_include.yaml", "--out", "lib_mmr.yaml"],
     "--out lib_mmr.yaml: is a file the netlist reads (include: or table file:) "),
    (["simulate", "table.yaml", "--out", "push.csv"], "--out push.csv: is a file the netlist reads"),
    (["sweep", "table.yaml", "--grid", "c0=1,2", "--out", "push.csv"], "--out push.csv: is a file the netlist reads"),
    (["sir", "table.yaml", "--isolator", "drag", "--plot", "push.csv"], "--plot push.csv: is a file the netlist reads"),
    (["design", "spec.yaml", "--out", "spec.yaml"], "--out spec.yaml: is the design spec spec.yaml"),
    (["design", "spec.yaml", "--catalogue", "cat.yaml", "--out", "cat.yaml"],
     "--out cat.yaml: is the catalogue (--catalogue) cat.yaml"),
    (["design", "spec.yaml", "--out", str(MODELS / "catalogue_ch7.yaml")], "is the catalogue (--catalogue) "),
]


@pytest.mark.parametrize("argv, words", CLASHES, ids=[" ".join(a[:1] + a[-2:]) for a, _ in CLASHES])
def test_an_output_over_an_input_or_another_output_is_refused(work, capsys, argv, words):
    before = snapshot(work)
    shipped = (MODELS / "catalogue_ch7.yaml").read_bytes()
    line = refused(capsys, argv)
    assert line.startswith(f"regshock {argv[0]}: error: ") and words in line
    assert "overwritten" in line or "its own name" in line
    assert snapshot(work) == before and (MODELS / "catalogue_ch7.yaml").read_bytes() == shipped


@pytest.mark.parametrize("link, argv, words", [
    ("plot.png", ["fit", "n.yaml", "--data", "R.csv", "--params", "c_e", "--plot", "plot.png"],
     "--plot plot.png: is the --data record R.csv"),
    ("plot.png", ["sweep", "n.yaml", "--list", "P.csv", "--plot", "plot.png"], "is the --list points file P.csv"),
    ("out.csv", ["simulate", "n.yaml", "--out", "out.csv"], "--out out.csv: is the input netlist n.yaml"),
    ("out.csv", ["simulate", "mmr_velocity_include.yaml", "--out", "out.csv"], "is a file the netlist reads"),
    ("out.yaml", ["design", "spec.yaml", "--catalogue", "cat.yaml", "--out", "out.yaml"], "is the catalogue"),
    ("plot.png", ["simulate", "n.yaml", "--out", "r.csv", "--plot", "plot.png"], "is also the --out file r.csv"),
])
@pytest.mark.parametrize("kind", ["symlink", "hard link", "linked folder"])
def test_a_link_to_an_input_is_the_input(work, capsys, link, argv, words, kind):
    target = {"plot.png": "R.csv" if "--data" in argv else "P.csv" if "--list" in argv else "r.csv",
              "out.csv": "lib_mmr.yaml" if "mmr_velocity_include.yaml" in argv else "n.yaml",
              "out.yaml": "cat.yaml"}[link]
    if target == "r.csv":
        (work / "r.csv").write_text("t\n0\n")
    if kind == "symlink":
        os.symlink(target, work / link)
    elif kind == "hard link":
        os.link(work / target, work / link)
    else:                                   # the input named through a link to its folder
        os.symlink(".", work / "here")
        argv = [a if a != link else f"here/{target}" for a in argv]
        words = words.split(": ", 1)[-1]
    before = snapshot(work)
    line = refused(capsys, argv)
    assert words in line
    assert snapshot(work) == before


@pytest.mark.parametrize("argv, words", [
    (["simulate", "n.yaml", "--out", "r.xlsx"], "--out r.xlsx: unknown suffix '.xlsx'; --out writes .csv or .parquet "
                                                "or .json"),
    (["simulate", "n.yaml", "--out", "results"], "--out results: no suffix; --out writes .csv or .parquet or .json"),
    (["simulate", "n.yaml", "--plot", "fig.jpg"], "--plot fig.jpg: unknown suffix '.jpg'; --plot writes .png or .pdf "
                                                  "or .svg"),
    (["mobility", "n.yaml", "--port", "w_g", "--plot", "b.eps"],
     "--plot b.eps: unknown suffix '.eps'; --plot writes .png or .pdf or .svg"),
    (["sweep", "n.yaml", "--grid", "c_e=1,2", "--out", "s.xml"], "--out s.xml: unknown suffix '.xml'; --out writes "
                                                                  ".csv or .parquet or .json"),
    (["sweep", "n.yaml", "--grid", "c_e=1,2", "--plot", "s.jpg"],
     "--plot s.jpg: unknown suffix '.jpg'; --plot writes .png or .pdf or .svg"),
    (["fit", "n.yaml", "--data", "R.csv", "--params", "c_e", "--plot", "f.eps"],
     "unknown suffix '.eps'; --plot writes .png or .pdf or .svg"),
    (["design", "spec.yaml", "--out", "d.csv"], "--out d.csv: unknown suffix '.csv'; --out writes .yaml or .yml"),
])
def test_an_unknown_suffix_is_refused_listing_the_accepted_ones(work, capsys, argv, words):
    before = snapshot(work)
    assert words in refused(capsys, argv)
    assert snapshot(work) == before


def test_suffixes_are_matched_without_case(work, capsys):
    assert main(["simulate", "n.yaml", "--t-end", "0.01", "--out", "R1.CSV"]) == 0
    assert (work / "R1.CSV").read_text().startswith("t [s],")


def test_a_missing_folder_is_refused_unless_mkdir_creates_it(work, capsys):
    before = snapshot(work)
    line = refused(capsys, ["simulate", "n.yaml", "--t-end", "0.01", "--out", "new/deep/r.csv"])
    assert f"--out new/deep/r.csv: the folder {work / 'new' / 'deep'} does not exist; create it or pass --mkdir" in line
    line = refused(capsys, ["design", "spec.yaml", "--out", "new/d.yaml"])
    assert "pass --mkdir" in line
    assert not (work / "new").exists() and snapshot(work) == before
    assert main(["simulate", "n.yaml", "--t-end", "0.01", "--out", "new/deep/r.csv", "--plot", "figs/r.png",
                 "--mkdir"]) == 0
    assert (work / "new" / "deep" / "r.csv").read_text().startswith("t [s],")
    assert (work / "figs" / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["sweep", "n.yaml", "--grid", "c_e=1,2", "--workers", "1", "--out", "s/r.csv", "--mkdir"]) == 0
    assert (work / "s" / "r.csv").read_text().startswith("c_e [N m s/rad],")


def test_mkdir_creates_nothing_when_another_check_fails(work, capsys):
    refused(capsys, ["simulate", "n.yaml", "--out", "new/r.csv", "--plot", "n.yaml", "--mkdir"])
    refused(capsys, ["simulate", "n.yaml", "--out", "new/r.xlsx", "--mkdir"])
    assert not (work / "new").exists()


def test_a_path_through_a_file_is_refused(work, capsys):
    line = refused(capsys, ["simulate", "n.yaml", "--out", "R.csv/r.csv", "--mkdir"])
    assert f"--out R.csv/r.csv: {work / 'R.csv'} is not a folder" in line


@pytest.mark.parametrize("path, words", [
    ("/dev/full", "--out /dev/full: no suffix"),
    ("/sys/r.csv", "--out /sys/r.csv: cannot create a file in /sys"),
    ("/proc/r.csv", "--out /proc/r.csv: cannot create a file in /proc"),
])
def test_pseudo_files_and_folders_are_refused_before_the_run(work, capsys, path, words):
    if not os.path.exists(os.path.dirname(path)) or (path == "/dev/full" and not os.path.exists(path)):
        pytest.skip(f"no {path} here")
    before = snapshot(work)
    assert words in refused(capsys, ["simulate", "n.yaml", "--out", path])
    assert snapshot(work) == before


def test_a_device_under_an_accepted_name_is_refused(work, capsys):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    os.symlink("/dev/full", work / "full.csv")
    line = refused(capsys, ["simulate", "n.yaml", "--out", "full.csv"])
    assert "--out full.csv: is not a regular file (a device, pipe or socket)" in line
    os.mkfifo(work / "pipe.png")
    line = refused(capsys, ["mobility", "n.yaml", "--port", "w_g", "--plot", "pipe.png"])
    assert "--plot pipe.png: is not a regular file" in line
    assert os.path.islink(work / "full.csv") and os.path.exists("/dev/full")


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder no file can be created in: chmod 0o500, or as root (who ignores the mode) a
    read-only bind mount of it (skipped where mounting is not allowed)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    (folder / "old.csv").write_text("kept\n")
    if not ROOT_USER:
        folder.chmod(0o500)
        yield folder
        folder.chmod(0o700)
        return
    bound = subprocess.run(["mount", "--bind", str(folder), str(folder)], capture_output=True)
    if bound.returncode != 0:
        pytest.skip("root, and no bind mount here: chmod would not stop root")
    try:
        if subprocess.run(["mount", "-o", "remount,ro,bind", str(folder)], capture_output=True).returncode != 0:
            pytest.skip("cannot remount read-only here")
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], capture_output=True)


def test_a_read_only_folder_is_refused_before_the_run(work, capsys, read_only_folder):
    before = snapshot(work)
    for argv in (["simulate", "n.yaml", "--out", str(read_only_folder / "r.csv")],
                 ["simulate", "n.yaml", "--out", str(read_only_folder / "old.csv")],
                 ["sweep", "n.yaml", "--grid", "c_e=1,2", "--plot", str(read_only_folder / "s.png")],
                 ["design", "spec.yaml", "--out", str(read_only_folder / "d.yaml")]):
        line = refused(capsys, argv)
        assert f"cannot create a file in {read_only_folder} (" in line or "read-only" in line, line
        assert line.endswith("choose a folder you may write to") or "read-only" in line
    assert snapshot(work) == before
    assert sorted(os.listdir(read_only_folder)) == ["old.csv"]
    assert (read_only_folder / "old.csv").read_text() == "kept\n"


def test_atomic_output_in_a_read_only_folder_is_one_line(read_only_folder):
    with pytest.raises(RegshockError) as exc:
        with atomic_output(read_only_folder / "r.csv", ".csv") as tmp:
            Path(tmp).write_text("x")
    assert str(exc.value).startswith(f"cannot write '{read_only_folder / 'r.csv'}': ")
    assert "read-only" in str(exc.value) or "permission denied" in str(exc.value)
    assert sorted(os.listdir(read_only_folder)) == ["old.csv"]


@pytest.mark.skipif(ROOT_USER, reason="root may write a file whatever its mode")
def test_a_read_only_results_file_is_refused(work, capsys):
    (work / "r.csv").write_text("c_e,status\n")
    (work / "r.csv").chmod(0o400)
    line = refused(capsys, ["sweep", "n.yaml", "--grid", "c_e=1,2", "--out", "r.csv"])
    assert "--out r.csv: the file is read-only; make it writable or give another name" in line


def test_a_full_disk_inside_the_atomic_writer_is_one_line_and_leaves_nothing(tmp_path):
    """ENOSPC at a write (the writer's data going to /dev/full), at the rename, or at the
    temporary file's creation: a RegshockError naming the file and what to do; the old file kept."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    out = tmp_path / "r.csv"
    out.write_text("old")
    with pytest.raises(RegshockError) as exc:
        with atomic_output(out, ".csv") as tmp, open("/dev/full", "w") as full:
            Path(tmp).write_text("partial")
            full.write("x" * 100_000)
            full.flush()
    assert str(exc.value) == f"cannot write '{out}': no space left on the device; free some space or write elsewhere"
    assert out.read_text() == "old" and os.listdir(tmp_path) == ["r.csv"]


@pytest.mark.parametrize("code, words", [
    (errno.ENOSPC, "no space left on the device; free some space or write elsewhere"),
    (errno.EDQUOT, "quota"),
    (errno.EFBIG, "file-size limit (ulimit -f)"),
    (errno.EACCES, "permission denied; choose a folder you may write to"),
    (errno.EROFS, "read-only; write elsewhere"),
    (errno.ENOENT, "--mkdir"),
    (errno.EIO, "input/output error; check the path and the folder"),
])
def test_write_error_says_what_happened_and_what_to_do(code, words):
    message = str(write_error("r.csv", OSError(code, os.strerror(code))))
    assert message.startswith("cannot write 'r.csv': ") and words in message and "\n" not in message
    assert words in str(write_error("r.parquet", OSError(f"[Errno {code}] {os.strerror(code)}"))) or code == errno.EIO


def _limited(argv, limit: int, cwd: Path) -> subprocess.CompletedProcess:
    """`regshock argv` with a file-size limit (Python ignores SIGXFSZ, so a write past it is EFBIG)."""
    def limit_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return subprocess.run([sys.executable, "-m", "regshock_net", *argv], cwd=cwd, capture_output=True, text=True,
                          preexec_fn=limit_files, timeout=300)


@pytest.mark.parametrize("argv, name", [
    (["simulate", "n.yaml", "--t-end", "0.05", "--points", "5000", "--out", "big.csv"], "big.csv"),
    (["simulate", "n.yaml", "--t-end", "0.05", "--points", "5000", "--plot", "big.png"], "big.png"),
    (["sweep", "n.yaml", "--grid", "c_e=1:10:300", "--workers", "1", "--analysis", "transient", "--t-end", "0.001",
      "--out", "big.csv"], "big.csv"),
])
def test_the_file_size_limit_is_one_line(work, argv, name):
    before = snapshot(work)
    done = _limited(argv, 20_000, work)
    assert done.returncode == 1, done.stderr
    line = (f"error: cannot write '{name}': the file is larger than the file-size limit "
            f"(ulimit -f) or the file system allows; raise the limit or write elsewhere")
    if argv[0] == "sweep":              # a study also says what it kept
        assert one_line(done.stderr).startswith(line + "; its ") and "complete rows are kept" in done.stderr
    else:
        assert one_line(done.stderr) == line
    after = snapshot(work)
    if argv[0] == "sweep":              # the finished rows stay, with what they hold, to resume from
        assert after.pop(name).startswith(b"c_e [N m s/rad],")
        assert b'"kind": "sweep"' in after.pop(name + ".meta.json")
    assert after == before
    assert not [p for p in os.listdir(work) if p.startswith(".tmp-")]


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs (root only; skipped where mounting is not allowed)."""
    folder = tmp_path / "small"
    folder.mkdir()
    if not ROOT_USER or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)],
                                       capture_output=True).returncode != 0:
        pytest.skip("no small file system to fill here (needs root and mount)")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], capture_output=True)


def test_a_full_disk_is_one_line_and_leaves_no_partial_file(work, capsys, full_disk):
    before = snapshot(work)
    out = full_disk / "big.csv"
    line = refused(capsys, ["simulate", "n.yaml", "--t-end", "0.05", "--points", "20000", "--out", str(out)], 1)
    assert line == f"error: cannot write '{out}': no space left on the device; free some space or write elsewhere"
    assert os.listdir(full_disk) == [] and snapshot(work) == before
