"""The design (issue 12) command of `regshock`: thesis chapter 7's procedure on a design spec
and a component catalogue, printing every step and constraint and writing the netlist.

    regshock design SPEC.yaml [--catalogue FILE] [--out netlist.yaml [--overwrite]] [--verify N] [--json]

The netlist written starts with a comment line of its provenance (the spec's and the
catalogue's sha256, --verify, the engine version), which --json prints too; an existing --out
that is not the design of the same inputs is refused unless --overwrite.

Exit 0 with a design; 1 when the spec or catalogue is wrong or no combination meets the
constraints (the message names the constraint and by how much); 2 for usage errors.
"""
from __future__ import annotations

import argparse
import json

from .common import add_mkdir_argument, check_outputs, output_path


def _verify_count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if not 0 <= value <= 1000:
        raise argparse.ArgumentTypeError(f"must be from 0 to 1000, got {value}")
    return value


def cmd_design(args) -> int:
    from ..design.vehicle_design import DEFAULT_CATALOGUE, design
    out = output_path(args.out, "--out", args, (".yaml", ".yml"), "the design spec")
    check_outputs(args, [("--out", out)], [("the design spec", args.file),
                                           ("the catalogue (--catalogue)", args.catalogue or str(DEFAULT_CATALOGUE))])
    if args.overwrite and not out:
        raise UsageError("--overwrite goes with --out FILE")
    provenance = design_provenance(args.file, args.catalogue or str(DEFAULT_CATALOGUE), args.verify)
    if out:
        from ..io.study_files import check_replaceable, study_lock
        with study_lock(out, "design"):
            check_replaceable(out, provenance, args.overwrite)      # before the work
            result = design(args.file, args.catalogue or DEFAULT_CATALOGUE, verify=args.verify)
            result.write_netlist(out, provenance=provenance)
    else:
        result = design(args.file, args.catalogue or DEFAULT_CATALOGUE, verify=args.verify)
    if args.json:
        doc = result.to_json()
        doc["netlist"] = out
        doc["provenance"] = provenance
        print(json.dumps(doc, default=float))
        return 0
    print(f"{result.spec.name}: chapter 7 design procedure")
    print(result.report())
    e = result.expected
    kind = f"exact MMR {result.exact_kind()}" if result.exact is not None else "linear model"
    print(f"expected ({kind}): {e.p_load:.4g} W in the load, efficiency {100 * e.efficiency:.3g} %")
    print(f"netlist written to {out}" if out else "give --out FILE to write the netlist")
    return 0


def design_provenance(spec: str, catalogue: str, verify: int) -> dict:
    """What a design netlist comes from (io.study_files): the spec's and the catalogue's
    sha256, --verify and the engine version."""
    import os
    from ..io.study_files import FORMAT, engine_version, file_sha256
    if not os.path.isfile(spec) or not os.path.isfile(catalogue):
        return {"format": FORMAT, "kind": "design", "engine": engine_version()}     # design() says what is wrong
    return {"format": FORMAT, "kind": "design", "spec": {"path": spec, "sha256": file_sha256(spec)},
            "catalogue": {"path": catalogue, "sha256": file_sha256(catalogue)}, "verify": verify,
            "engine": engine_version()}


def add_design_commands(sub) -> None:
    """Register `design` on the `regshock` subparsers."""
    d = sub.add_parser("design", help="chapter 7 design procedure: pick parts, check constraints, write a netlist")
    d.add_argument("file", metavar="SPEC", help="design spec YAML (regshock_design: 1)")
    d.add_argument("--catalogue", help="component catalogue YAML (default: the shipped models/catalogue_ch7.yaml)")
    d.add_argument("--out", help="write the designed quarter-car netlist to this YAML file (.yaml or .yml; its first "
                                 "line records the inputs; an existing file of other inputs is refused)")
    add_mkdir_argument(d)
    d.add_argument("--overwrite", action="store_true", help="replace an --out written from other inputs, or "
                                                            "not by `regshock design`")
    d.add_argument("--verify", type=_verify_count, default=1, metavar="N",
                   help="simulate the N best linear designs exactly (MMR) and keep the first that meets every "
                        "limit (default 1; 0: the linear check alone, as the thesis does)")
    d.add_argument("--json", action="store_true", help="print the design as one JSON object")
    d.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    d.set_defaults(func=cmd_design)
