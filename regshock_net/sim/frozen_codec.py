"""Plain data for the numeric snapshot of a model (sim.frozen_model): arrays, branches, labels,
waveforms and errors as JSON-ready values, and back.

Nothing read is executed: arrays are little-endian float64 (or int64) bytes in base64 with
their shape (NaN and infinities survive, every bit is kept); a waveform is the name of a class
of core.waveforms or core.road_tracks, checked to be a Waveform dataclass, and its fields,
built by calling that class (which validates them again); an error is the name of a class of
core.errors and its message. Whatever does not fit raises ``Unfreezable`` (writing) or
``ValueError`` (reading), and the caller then keeps no snapshot or ignores it.
"""
from __future__ import annotations

import base64
import dataclasses
from typing import Any

import numpy as np

from ..core import errors, road_tracks, waveforms
from ..core.elements import Branch, Coupling, Kind, Signal


class Unfreezable(ValueError):
    """A value the snapshot has no plain form for (the model is then not kept)."""


_DTYPES = {"f8": "<f8", "i8": "<i8"}


def array_data(a: Any) -> dict:
    """A numpy array (float or integer) as {"dtype", "shape", "data": base64 bytes}."""
    a = np.asarray(a)
    if a.dtype.kind == "f":
        tag = "f8"
    elif a.dtype.kind in "iub":
        tag = "i8"
    else:
        raise Unfreezable(f"an array of {a.dtype}")
    raw = np.ascontiguousarray(a, dtype=_DTYPES[tag]).tobytes()
    return {"dtype": tag, "shape": list(a.shape), "data": base64.b64encode(raw).decode("ascii")}


def array_of(doc: Any) -> np.ndarray:
    """The array of ``array_data``; ValueError for anything else."""
    if not isinstance(doc, dict) or doc.get("dtype") not in _DTYPES or not isinstance(doc.get("shape"), list):
        raise ValueError("not an array")
    shape = tuple(int(n) for n in doc["shape"])
    raw = base64.b64decode(doc["data"].encode("ascii"), validate=True)
    flat = np.frombuffer(raw, dtype=_DTYPES[doc["dtype"]])
    if flat.size != int(np.prod(shape, dtype=np.int64)):
        raise ValueError("array size does not fit its shape")
    out = flat.reshape(shape).astype(float if doc["dtype"] == "f8" else int)     # native, writable
    return out


def number(value: Any) -> float | None:
    """A coefficient already made numeric (float or None) as stored."""
    if value is None:
        return None
    if type(value) is not float:
        raise Unfreezable(f"a coefficient that is not a float: {value!r}")
    return value


def branch_data(b: Branch) -> list:
    """A branch whose coefficients are floats (``FrozenModel``'s) as a list."""
    signal = None if b.signal is None else [b.signal.channel, int(b.signal.order), number(b.signal.scale)]
    return [b.name, b.element, b.a, b.b, None if b.kind is None else b.kind.value, number(b.coef), signal,
            bool(b.dissipative)]


def branch_of(doc: Any) -> Branch:
    name, element, a, b, kind, coef, signal, dissipative = doc
    for text in (name, element, a, b):
        if not isinstance(text, str):
            raise ValueError("a branch name or node that is not text")
    if coef is not None and type(coef) is not float:
        raise ValueError("a branch coefficient that is not a number")
    sig = None
    if signal is not None:
        channel, order, scale = signal
        if not isinstance(channel, str) or type(order) is not int or type(scale) is not float:
            raise ValueError("a malformed branch signal")
        sig = Signal(channel, order, scale)
    return Branch(name, element, a, b, None if kind is None else Kind(kind), coef, sig, bool(dissipative))


def coupling_data(c: Coupling) -> list:
    return [c.port1, c.port2, number(c.ratio)]


def coupling_of(doc: Any) -> Coupling:
    p1, p2, ratio = doc
    if not isinstance(p1, str) or not isinstance(p2, str) or type(ratio) is not float:
        raise ValueError("a malformed coupling")
    return Coupling(p1, p2, ratio)


def label_of(doc: Any) -> tuple:
    """A label of a mode's unknowns or knowns (('x', 0), ('w', channel, order), ('e', node)...)."""
    if not isinstance(doc, list) or not doc or not all(isinstance(x, (str, int)) and type(x) is not bool
                                                         for x in doc):
        raise ValueError("a malformed label")
    return tuple(doc)


# --- waveforms -------------------------------------------------------------------------------------

def _waveform_classes() -> dict[str, type]:
    found = {}
    for module in (waveforms, road_tracks):
        for name, cls in vars(module).items():
            if isinstance(cls, type) and dataclasses.is_dataclass(cls) and \
                    (issubclass(cls, waveforms.Waveform) or cls in (waveforms.Sinusoid, waveforms.Polynomial)):
                found[f"{module.__name__.rsplit('.', 1)[1]}.{name}"] = cls
    return found


_CLASSES: dict[str, type] = {}


def value_data(v: Any) -> Any:
    """A waveform (or a field of one) as plain data: numbers, text, lists, tuples, arrays, dataclasses."""
    if v is None or isinstance(v, (bool, str)) or type(v) is int:
        return v
    if isinstance(v, (float, np.floating)):
        return {"f": repr(float(v))} if not np.isfinite(v) else float(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, np.ndarray):
        return {"array": array_data(v)}
    if isinstance(v, (list, tuple)):
        return {"list" if isinstance(v, list) else "tuple": [value_data(x) for x in v]}
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        classes = _CLASSES or _CLASSES.update(_waveform_classes()) or _CLASSES
        name = next((k for k, c in classes.items() if type(v) is c), None)
        if name is None:
            raise Unfreezable(f"a waveform of class {type(v).__name__}")
        fields = {f.name: value_data(getattr(v, f.name)) for f in dataclasses.fields(v) if f.init}
        return {"class": name, "fields": fields}
    raise Unfreezable(f"a waveform field of type {type(v).__name__}")


def value_of(doc: Any) -> Any:
    """The value of ``value_data``; ValueError (or TypeError) for anything else."""
    if doc is None or isinstance(doc, (bool, str, int, float)):
        return doc
    if not isinstance(doc, dict) or len(doc) not in (1, 2):
        raise ValueError("a malformed waveform value")
    if "f" in doc:
        if doc["f"] not in ("inf", "-inf", "nan"):
            raise ValueError("a malformed non-finite number")
        return float(doc["f"])
    if "array" in doc:
        return array_of(doc["array"])
    if "list" in doc:
        return [value_of(x) for x in doc["list"]]
    if "tuple" in doc:
        return tuple(value_of(x) for x in doc["tuple"])
    classes = _CLASSES or _CLASSES.update(_waveform_classes()) or _CLASSES
    cls = classes.get(doc.get("class"))
    if cls is None or not isinstance(doc.get("fields"), dict):
        raise ValueError("not a known waveform class")
    return cls(**{str(k): value_of(x) for k, x in doc["fields"].items()})


# --- errors ----------------------------------------------------------------------------------------

def error_data(exc: errors.RegshockError) -> list:
    return [type(exc).__name__, exc.message, exc.element, exc.file, exc.line]


def error_of(doc: Any) -> errors.RegshockError:
    name, message, element, file, line = doc
    cls = getattr(errors, str(name), None)
    if not (isinstance(cls, type) and issubclass(cls, errors.RegshockError)) or not isinstance(message, str):
        raise ValueError("not a known error")
    return cls(message, element=element, file=file, line=line)
