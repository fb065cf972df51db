"""Regenerate the element tables of docs/reference.md from the component library:
python docs/make_reference.py > docs/_elements.md (then paste), or --check to compare."""
from __future__ import annotations

import inspect
import sys

import regshock_net.components  # noqa: F401  (registers the library)
from regshock_net.core.elements import REGISTRY, Element
from regshock_net.core.network import Macro

RANGE = {"positive": "> 0", "nonnegative": ">= 0", "nonzero": "!= 0", "any": "any"}


def table() -> str:
    rows = ["| type | Python class | nodes | parameters | description |", "|---|---|---|---|---|"]
    for name in sorted(REGISTRY, key=lambda n: (issubclass(REGISTRY[n], Macro), REGISTRY[n].__module__, n)):
        cls: type[Element] = REGISTRY[name]
        params = "; ".join(f"`{p.name}` [{p.unit}] {RANGE[p.check]}" + (f", default {p.default}" if p.default is not None else "")
                           for p in cls.params) or ("waveform" if cls.has_waveform else "-")
        doc = " ".join((inspect.getdoc(cls) or "").split())
        rows.append(f"| `{name}` | `{cls.__name__}` | [{', '.join(cls.terminals)}] | {params} | {doc} |")
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    text = table()
    if "--check" in sys.argv:
        ref = open("docs/reference.md").read()
        sys.exit(0 if text in ref else 1)
    print(text, end="")
