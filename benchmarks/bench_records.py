"""Records at library speed (issue 22, item 6): `rn.read_record` of a CSV of 999,999 samples
(t and two quantities, 17 significant digits; with its header, the 1,000,000 lines a record
may have) against `pandas.read_csv` of the same file, taken in turn repeat after repeat (each
one's best, CPU time of this process), both warm (pandas imported). Accuracy: the samples against pandas' bit for bit
(the number of cells that differ).

    python benchmarks/bench_records.py [--repeats 5] [--rows 999999]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

import regshock_net as rn


def write(path: str, rows: int) -> None:
    rng = np.random.default_rng(1)
    data = np.column_stack([np.arange(rows) * 1e-4, rng.normal(size=rows), 1e3 * rng.normal(size=rows)])
    with open(path, "w") as fh:
        fh.write("t,load_cell.flow,load.across\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.17g")


def main() -> None:
    import pandas as pd
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rows", type=int, default=999_999)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "record.csv")
        write(path, args.rows)
        rec, frame = rn.read_record(path), pd.read_csv(path)           # warm: imports, page cache
        best = {"pandas": float("inf"), "regshock": float("inf")}
        for _ in range(args.repeats):
            for name, fn in (("pandas", lambda: pd.read_csv(path)), ("regshock", lambda: rn.read_record(path))):
                t0 = time.process_time()            # CPU (user + system): the machine may be shared
                fn()
                best[name] = min(best[name], time.process_time() - t0)
        size = os.path.getsize(path)
    ours = np.column_stack([rec.times, rec.columns["load_cell.flow"], rec.columns["load.across"]])
    differ = int(np.sum(ours != frame.to_numpy(dtype=float)))
    print(f"{args.rows} rows, {size / 1e6:.1f} MB: pandas.read_csv {best['pandas']:.3f} s, "
          f"rn.read_record {best['regshock']:.3f} s")
    print(f"ratio {best['regshock'] / best['pandas']:.2f} target 2 cells differing from pandas {differ}")


if __name__ == "__main__":
    main()
