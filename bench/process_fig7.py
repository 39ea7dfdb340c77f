#!/usr/bin/env python3
"""Whole-process timing of `delaystab simulate` on the Fig. 7 mismatch scenario (issue 8, item 9).

For each RTOL:ATOL the scenario bench/fig7_mismatch.toml is written with those tolerances to a
temporary folder and the release binary is timed with hyperfine (`-N`, no shell; start-up,
TOML parse, spectrum verdict, integration and output all included), twice:
  * `delaystab simulate F --csv OUT`  (the summary on stdout plus the 15 001-row table),
  * `delaystab simulate F --json`     (summary only: the table is computed but not printed).
The CSV's max |y - y_ref| against the method-of-steps reference is the run's error.
Prints JSON. Usage: process_fig7.py BIN REFERENCE.csv RTOL:ATOL...
"""
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def hyperfine(cmd, runs):
    with tempfile.NamedTemporaryFile(suffix=".json") as fh:
        subprocess.run(["hyperfine", "-N", "--warmup", "3", "--runs", str(runs), "--export-json",
                        fh.name, "--output", "null", cmd], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        r = json.load(open(fh.name))["results"][0]
    return {"min_s": r["min"], "median_s": r["median"], "mean_s": r["mean"],
            "cpu_mean_s": r["user"] + r["system"], "runs": len(r["times"])}


def main():
    binary, reference, tols = sys.argv[1], sys.argv[2], sys.argv[3:]
    base = open(os.path.join(HERE, "fig7_mismatch.toml")).read()
    runs = int(os.environ.get("PROCESS_RUNS", "40"))
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in tols:
            rtol, atol = spec.split(":")
            text = re.sub(r"(?m)^rtol = .*$", f"rtol = {rtol}", base)
            text = re.sub(r"(?m)^atol = .*$", f"atol = {atol}", text)
            toml = os.path.join(tmp, f"fig7_{rtol}.toml")
            csv = os.path.join(tmp, f"fig7_{rtol}.csv")
            open(toml, "w").write(text)
            summary = json.loads(subprocess.run([binary, "simulate", toml, "--json", "--csv", csv],
                                                check=True, capture_output=True, text=True).stdout)
            err = json.loads(subprocess.run([sys.executable, os.path.join(HERE, "max_err.py"),
                                             reference, csv], check=True, capture_output=True,
                                            text=True).stdout)
            out.append({
                "rtol": float(rtol), "atol": float(atol), "steps": summary["steps"],
                "rejected": summary["rejected_steps"], "rows": summary["rows"], **err,
                "process_csv": hyperfine(f"{binary} simulate {toml} --csv {csv}", runs),
                "process_json": hyperfine(f"{binary} simulate {toml} --json", runs),
            })
    json.dump({"command": "delaystab simulate bench/fig7_mismatch.toml --csv OUT (and --json)",
               "runs": out}, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
