"""The run folders of a sweep (analysis/scripts/paper_sweep.py), for the figure and claim scripts.

A run folder is named paper_mu{MU}_kc{KC}[_n{N}]_r{RATE} and holds observables.csv and, once the
run has finished, fit.json (micromacro jam).
"""
import csv
import json
import pathlib
import re

NAME = re.compile(r"paper_mu(?P<mu>[0-9.]+)_kc(?P<kc>[0-9.]+)(?:_n(?P<n>[0-9]+))?_r(?P<rate>[0-9.]+)$")


def find_runs(folder):
    """Finished runs only (a running one has no fit.json yet), sorted by name."""
    out = []
    for d in sorted(pathlib.Path(folder).iterdir()):
        m = NAME.match(d.name)
        if d.is_dir() and m and (d / "observables.csv").exists() and (d / "fit.json").exists():
            out.append({"dir": d, "mu": float(m["mu"]), "kc": float(m["kc"]), "rate": float(m["rate"])})
    return out


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def widest_phase(rows, kind):
    """Rows of the phase of this kind spanning the widest nu range ('compress': the main
    compression, not the preparation); empty when there is none."""
    phases = {}
    for r in rows:
        if r["phase_kind"] == kind:
            phases.setdefault(r["phase"], []).append(r)
    span = lambda rs: max(float(r["nu"]) for r in rs) - min(float(r["nu"]) for r in rs)
    return max(phases.values(), key=span) if phases else []


def estimator(run, name):
    """The estimator `name` of a run's fit.json (run: a dict with its "dir") if it succeeded, else None."""
    fit = pathlib.Path(run["dir"]) / "fit.json"
    if not fit.exists():
        return None
    for e in json.loads(fit.read_text())["estimators"]:
        if e["name"] == name and e["status"] == "ok":
            return e
    return None
