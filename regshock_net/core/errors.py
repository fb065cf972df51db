"""Typed exceptions. Every message is one line that names the culprit and says what to do."""
from __future__ import annotations


class RegshockError(Exception):
    """Base class of every error the library raises for a user's mistake."""

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 element: str | None = None):
        self.message = message
        self.file = file
        self.line = line
        self.element = element
        super().__init__(self.one_line())

    def one_line(self) -> str:
        where = ""
        if self.file:
            where = f"{self.file}:{self.line}: " if self.line else f"{self.file}: "
        elif self.line:
            where = f"line {self.line}: "
        who = f"element '{self.element}': " if self.element else ""
        return f"{where}{who}{self.message}"

    def located(self, file: str | None = None, line: int | None = None) -> "RegshockError":
        """Attach a file/line if none is set yet; returns self."""
        if file and not self.file:
            self.file = file
        if line and not self.line:
            self.line = line
        self.args = (self.one_line(),)
        return self


class NetlistError(RegshockError):
    """Malformed netlist: YAML syntax, unknown type, bad field, unsafe or undefined expression."""


class ParameterError(RegshockError):
    """A parameter is missing, has the wrong dimension or lies outside its declared range."""


class TopologyError(RegshockError):
    """The network cannot be solved as connected: floating node, source loop or cut-set, ..."""


class SimulationError(RegshockError):
    """Simulation failed: inconsistent switching mode, Zeno/chattering, impact, ..."""


class AnalysisError(RegshockError):
    """A frequency-domain or post-processing request that does not fit the network."""


class LimitError(RegshockError):
    """A request whose work or size is over a documented limit (docs/reference.md, "Limits and
    safety"), refused before it is done; the message names the limit."""
