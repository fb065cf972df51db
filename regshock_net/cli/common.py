"""Helpers shared by the command modules: the usage error (exit 2), option parsers and
netlist loading. Imports nothing heavy at module level, so `regshock --help` stays fast."""
from __future__ import annotations

import argparse
import contextlib
import math
import re
import sys
from typing import Iterator, Sequence

from ..core.errors import RegshockError


class UsageError(Exception):
    """A command-line usage error (exit 2)."""


def parse_overrides(pairs: Sequence[str] | None) -> dict[str, str]:
    """--set NAME=VALUE pairs -> {name: value text}; the netlist reader converts each value and
    checks its unit against the parameter it replaces."""
    out = {}
    for pair in pairs or []:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise UsageError(f"--set expects name=value, got '{pair}'")
        out[name.strip()] = value.strip()
    return out


def parse_time(text: str | None, flag: str) -> float | None:
    """A time option ('10', '10 s', '200 ms') in seconds, or None."""
    if text is None:
        return None
    value = plain_seconds(text)
    if value is None:
        from ..core.units import to_si
        try:
            value = float(to_si(text, "s"))
        except RegshockError as exc:
            raise UsageError(f"{flag} {text}: {exc.message}") from None
    from ..core.limits import MAX_T_END, MIN_DURATION
    if not 0 <= value <= MAX_T_END:
        raise UsageError(f"{flag} {text}: a time must be from 0 to 1e9 s")
    if flag == "--t-end" and value < MIN_DURATION:
        raise UsageError(f"{flag} {text}: the run must last at least {MIN_DURATION:g} s (the engine's time "
                         f"resolution)")
    return value


_PLAIN_TIME = re.compile(r"\s*([0-9]{1,30}(?:\.[0-9]{1,30})?(?:[eE][-+]?[0-9]{1,3})?)(\s+s)?\s*\Z")
_FLOAT_BITS = 60        # sympy's Float(text, 17), which the expression parser makes of a literal


def plain_seconds(text: str) -> float | None:
    """The float core.units.to_si(text, "s") gives, read without sympy or pint, for a decimal
    number ('10', '0.3', '2e-3': the parser's Float of 17 digits, the decimal rounded to 60 bits,
    then to a double, both to nearest) or a decimal with ' s' (a coherent unit: float(number)
    times 1); None for anything else (to_si reads it)."""
    m = _PLAIN_TIME.match(text)
    if m is None:
        return None
    if m.group(2) is not None:
        value = float(m.group(1))
    else:
        number = m.group(1)
        if number[0] == "0" and number.strip("0") and number.isdigit():
            return None                     # '0673': Python's (and the parser's) error, worded by to_si
        from fractions import Fraction
        exact = Fraction(number)
        if exact == 0:
            return 0.0
        if not Fraction(1, 2 ** 1000) < exact < 2 ** 1000:
            return None                     # subnormal or huge: to_si's own roundings
        shift = _FLOAT_BITS - (exact.numerator.bit_length() - exact.denominator.bit_length())
        scaled = exact * Fraction(2) ** shift                  # its integer part has 60 or 61 bits
        if scaled >= 2 ** _FLOAT_BITS:
            shift, scaled = shift - 1, scaled / 2
        try:
            value = float(Fraction(round(scaled)) / Fraction(2) ** shift)     # round(): ties to even
        except OverflowError:
            return None
    return value if math.isfinite(value) else None


def parse_mode(text: str | None) -> dict[str, str] | None:
    """--mode NAME=state,... -> {name: state}, or None (core.switch.parse_mode; a malformed
    part is a usage error)."""
    from ..core.switch import parse_mode as parse
    try:
        return parse(text) or None
    except RegshockError as exc:
        raise UsageError(f"--mode: {exc.message}") from None


def load_with_snapshot(args: argparse.Namespace, command) -> int:
    """``command(netlist, model)`` on the numeric snapshot of args.file kept in the disk cache
    (io.netlist_snapshot: no netlist reader, sympy or pint); where there is none, or the run needs
    what it does not hold (``ModeNotCached``) or ends in any error (worded by the full path), on
    the netlist read afresh and its symbolic Model, whose snapshot is then kept. `command`
    computes everything before it prints or writes anything."""
    from ..io.netlist_snapshot import cached, keep
    overrides = parse_overrides(getattr(args, "set", None))
    outside = bool(getattr(args, "allow_outside", False))
    hit = cached(args.file, overrides, outside)
    if hit is not None:
        try:
            return command(hit, hit.model)
        except Exception:       # noqa: BLE001  ModeNotCached, a user error or anything else: the full
            pass                # path runs (and words the error, or reports a bug, itself)
    from ..sim.model import Model
    nl = load(args)
    model = Model(nl.network)
    code = command(nl, model)
    keep(args.file, overrides, outside, nl, model)
    return code


def load(args: argparse.Namespace):
    """The netlist named by args.file, with the --set overrides."""
    from ..io.netlist import load_netlist
    with absent("dask"):
        return load_netlist(args.file, parse_overrides(getattr(args, "set", None)),
                            allow_outside=bool(getattr(args, "allow_outside", False)))


@contextlib.contextmanager
def absent(module: str) -> Iterator[None]:
    """Inside the block `import module` fails as if it were not installed, unless it is already
    imported. For "dask" around the netlist reader: pint, imported on the first unit, imports
    dask whenever it is installed (for dask-array quantities, which no netlist makes); the
    [dask] extra made that about a tenth of `regshock simulate`'s start-up. pint then keeps no
    dask support for the rest of the process, which regshock never uses (cli.main called
    inside another program passes that on to it)."""
    if module in sys.modules:
        yield
        return
    sys.modules[module] = None          # type: ignore[assignment]  # the import system's 'not installed'
    try:
        yield
    finally:
        if sys.modules.get(module, "") is None:
            del sys.modules[module]


PLOT_SUFFIXES = (".png", ".pdf", ".svg")        # io.plotting.FIGURE_FORMATS (a test keeps them equal)
TABLE_SUFFIXES = (".csv", ".parquet", ".json")  # io.tables.TABLE_SUFFIXES
DPI_RANGE = (10.0, 1200.0)


def dots_per_inch(text: str) -> float:
    """argparse type of --dpi: a number from 10 to 1200."""
    value = finite_positive(text)
    if not DPI_RANGE[0] <= value <= DPI_RANGE[1]:
        raise argparse.ArgumentTypeError(f"must be from {DPI_RANGE[0]:g} to {DPI_RANGE[1]:g}, got {text}")
    return value


def add_plot_arguments(p: argparse.ArgumentParser, what: str) -> None:
    """--plot FILE (.png, .pdf or .svg, by its suffix) and --dpi (of a PNG)."""
    p.add_argument("--plot", metavar="FIG.png|.pdf|.svg", help=f"write {what}; the suffix names the format "
                                                                 f"(PNG, or vector PDF or SVG)")
    p.add_argument("--dpi", type=dots_per_inch, default=None, help="resolution of a PNG --plot (default 150)")


def output_path(text: str | None, flag: str, args: argparse.Namespace,
                suffixes: Sequence[str] = (".csv",), input_what: str = "the input netlist") -> str | None:
    """An output file option, checked before anything is read or run: not empty, not a folder,
    not an input file named on the command line (FILE, called `input_what`, --data, --list,
    --catalogue) nor an output checked before it, links resolved. ``check_outputs``, once the
    inputs are read, checks the rest: against every input (a netlist's include: and table
    files), then one of the `suffixes` the option writes (case aside), not a device, pipe or
    socket (`/dev/full`, `/dev/null`: the atomic rename would replace it) nor a read-only file,
    and its folder."""
    import os
    if text is None:
        return None
    if not text.strip():
        raise UsageError(f"{flag}: empty file name")
    if os.path.isdir(text):
        raise UsageError(f"{flag} {text}: is a folder; give a file name")
    me = _identity(text)
    for what, other in _direct_inputs(args, input_what):
        if _same_file(me, _identity(other)):
            raise UsageError(f"{flag} {text}: is {what} {other}; it would be overwritten; give another name")
    for other_flag, other in getattr(args, "_outputs", ()):
        if _same_file(me, _identity(other)):
            raise UsageError(f"{flag} {text}: is also the {other_flag} file {other}; give each output its own name")
    args._outputs = [*getattr(args, "_outputs", ()), (flag, text)]
    args._suffixes = {**getattr(args, "_suffixes", {}), flag: tuple(suffixes)}
    return text


def _check_kind(flag: str, text: str, suffixes: Sequence[str], read_only_ok: bool = False) -> None:
    """One of the suffixes the option writes; not a device, pipe, socket or (unless
    `read_only_ok`: a finished study is read, not written) a read-only file."""
    import os
    import stat
    suffix = os.path.splitext(text)[1]
    if suffix.lower() not in suffixes:
        said = f"unknown suffix '{suffix}'" if suffix else "no suffix"
        raise UsageError(f"{flag} {text}: {said}; {flag} writes {' or '.join(suffixes)}")
    if os.path.exists(text):
        if not stat.S_ISREG(os.stat(text).st_mode):
            raise UsageError(f"{flag} {text}: is not a regular file (a device, pipe or socket); give a file name")
        if not read_only_ok and not os.access(text, os.W_OK):
            raise UsageError(f"{flag} {text}: the file is read-only; make it writable or give another name")


def finite_positive(text: str) -> float:
    """argparse type: a finite number > 0 (a usage error otherwise)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(value) or not value > 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


_INPUT_OPTIONS = (("data", "the --data record"), ("list", "the --list points file"),
                  ("catalogue", "the catalogue (--catalogue)"))


def _direct_inputs(args: argparse.Namespace, input_what: str) -> list[tuple[str, str]]:
    """The input files named on the command line: FILE, --data, --list, --catalogue."""
    named = [(input_what, getattr(args, "file", None))] + [(what, getattr(args, key, None))
                                                           for key, what in _INPUT_OPTIONS]
    return [(what, path) for what, path in named if isinstance(path, str) and path]


def _identity(path: str) -> tuple[str, tuple[int, int] | None]:
    """A file's path with every link resolved (its folder's, for a file not yet there) and,
    when it exists, its device and inode (a hard link is the same file)."""
    import os
    real = os.path.realpath(path)
    try:
        st = os.stat(real)
    except OSError:
        return real, None
    return real, (st.st_dev, st.st_ino)


def _same_file(a: tuple[str, tuple[int, int] | None], b: tuple[str, tuple[int, int] | None]) -> bool:
    return a[0] == b[0] or (a[1] is not None and a[1] == b[1])


def netlist_inputs(args: argparse.Namespace, nl) -> list[tuple[str, str]]:
    """The files a loaded netlist was read from: the netlist, its include: and table file: files."""
    return [("the input netlist", args.file)] + [
        ("a file the netlist reads (include: or table file:)", f) for f in getattr(nl, "files", ())]


def check_outputs(args: argparse.Namespace, outputs: Sequence[tuple[str, str | None]],
                  inputs: Sequence[tuple[str, str | None]]) -> None:
    """Before anything runs: no output (flag, path) is an input (what, path) or another output,
    links resolved; each has a suffix its option writes (``output_path``'s) and is not a device
    or a read-only file; each output's folder exists (or, with --mkdir, is created once everything
    else is checked) and a file can be created in it (not /sys, /proc, a read-only folder).
    Each fault is a UsageError of one line naming both options and the file."""
    import os
    import tempfile
    outputs = [(flag, path) for flag, path in outputs if path is not None]
    known = [(what, path, _identity(path)) for what, path in inputs if path is not None]
    seen: list[tuple[str, str, tuple]] = []
    for flag, path in outputs:
        me = _identity(path)
        for what, other, it in known:
            if _same_file(me, it):
                raise UsageError(f"{flag} {path}: is {what} {other}; it would be overwritten; give another name")
        for other_flag, other, it in seen:
            if _same_file(me, it):
                raise UsageError(f"{flag} {path}: is also the {other_flag} file {other}; give each output its "
                                 f"own name")
        seen.append((flag, path, me))
    for flag, path in outputs:
        _check_kind(flag, path, getattr(args, "_suffixes", {}).get(flag, (".csv",)),
                    flag in getattr(args, "_read_only_ok", ()))
    missing = []
    for flag, path in outputs:
        folder = os.path.dirname(os.path.abspath(path))
        if os.path.isdir(folder):
            continue
        if os.path.exists(folder) or os.path.lexists(folder):
            raise UsageError(f"{flag} {path}: {folder} is not a folder; check the path")
        if not getattr(args, "mkdir", False):
            raise UsageError(f"{flag} {path}: the folder {folder} does not exist; create it or pass --mkdir")
        missing.append((flag, path, folder))
    for flag, path, folder in missing:
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"{flag} {path}: cannot create the folder {folder} ({exc.strerror}); "
                             f"choose another folder") from None
    for flag, path in outputs:
        folder = os.path.dirname(os.path.abspath(path))
        try:                        # the atomic writer's temporary file must be possible there
            fd, probe = tempfile.mkstemp(dir=folder, prefix=".tmp-")
        except OSError as exc:
            raise UsageError(f"{flag} {path}: cannot create a file in {folder} ({exc.strerror}); "
                             f"choose a folder you may write to") from None
        os.close(fd)
        os.unlink(probe)


def add_mkdir_argument(p: argparse.ArgumentParser) -> None:
    """--mkdir, on the commands that write files."""
    p.add_argument("--mkdir", action="store_true", help="create the folder of an output file when it is missing")


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (a usage error otherwise)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if not 1 <= value <= 10_000_000:
        raise argparse.ArgumentTypeError(f"must be from 1 to 10000000, got {value}")
    return value


def seed_number(text: str) -> int:
    """argparse type of a random seed: a whole number from 0 to 2**63 - 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if not 0 <= value < 2 ** 63:
        raise argparse.ArgumentTypeError(f"must be from 0 to 2**63 - 1, got {value}")
    return value


def sample_count(text: str) -> int:
    """argparse type of --points: the samples of a run, both ends included, 2 to 10^7."""
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be from 2 to 10000000 (the run's samples, both ends included), "
                                         f"got {value}")
    return value


def add_file_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments every command that reads a netlist takes."""
    p.add_argument("file", help="YAML netlist")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--allow-outside", action="store_true",
                   help="let include: and table file: read files outside the netlist's folder")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")


class progress_bar:
    """A progress bar of simulated time on stderr when it is a terminal (tqdm), silent
    otherwise; use as a context manager whose value is the callback ``progress(t)``."""
    FORMAT = "{desc}: {percentage:3.0f}%|{bar}| t = {n:.4g} of {total:.4g} s [{elapsed}]"

    def __init__(self, t_end: float, label: str):
        self.t_end, self.label, self.bar = t_end, label, None

    def __enter__(self):
        if not sys.stderr.isatty():
            return None
        try:
            from tqdm import tqdm
        except ImportError:
            return None
        self.bar = tqdm(total=self.t_end, desc=self.label, unit="s", file=sys.stderr, leave=False,
                        bar_format=self.FORMAT)
        return self.update

    def update(self, t: float) -> None:
        self.bar.n = min(t, self.t_end)
        self.bar.refresh()

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.close()


class fraction_bar(progress_bar):
    """``progress_bar`` of the work after a run (a report's parts): ``progress(fraction)``,
    0 to 1."""
    FORMAT = "{desc}: {percentage:3.0f}%|{bar}| [{elapsed}]"

    def __init__(self, label: str):
        super().__init__(1.0, label)


def run_first_analysis(args: argparse.Namespace, nl, model, points: int | None = None):
    """The Result of the analysis the netlist and --t-end / --average-from ask for
    (``AnalysisRequest.resolve``); a transient shows a progress bar."""
    from ..analyses.results import simulate, steady_state
    from ..analyses.sweep import AnalysisRequest
    from ..core.errors import AnalysisError
    request = AnalysisRequest(None, parse_time(args.t_end, "--t-end"), parse_time(args.average_from, "--average-from"))
    declared = nl.analyses[0] if nl.analyses else None
    try:
        spec = request.resolve(declared, model.exo.periodic(), points)
    except AnalysisError as exc:
        if request.t_end is not None or request.average_from is not None:
            raise UsageError(exc.message) from None       # the flags do not fit the netlist
        raise exc.located(args.file, declared.line if declared else None) from None
    if spec.type == "steady_state":
        return steady_state(model, periods=spec.periods, points=spec.points)
    with progress_bar(spec.t_end, nl.network.name) as progress:
        return simulate(model, spec.t_end, average_from=spec.average_from, points=spec.points, progress=progress)
