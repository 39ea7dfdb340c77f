#!/usr/bin/env python3
"""max |y - y_ref| and max |u - u_ref| of a `delaystab simulate --csv` table (or any CSV with
t, y, u columns) against the reference CSV of fig7_reference.py. Prints JSON."""
import json
import sys

import numpy as np


def load(path):
    with open(path) as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    head = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(head)}


ref, run = load(sys.argv[1]), load(sys.argv[2])
if len(ref["t"]) != len(run["t"]) or np.max(np.abs(ref["t"] - run["t"])) > 1e-9:
    sys.exit(f"grids differ: {len(ref['t'])} vs {len(run['t'])} rows")
print(json.dumps({"max_err_y": float(np.max(np.abs(run["y"] - ref["y"]))),
                  "max_err_u": float(np.max(np.abs(run["u"] - ref["u"])))}))
