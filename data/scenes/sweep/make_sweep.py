#!/usr/bin/env python3
"""Writes the paper's sweep: paper.toml with kc/k in {0, 1, 2, 5, 10, 20} x mu in {0, 0.5}.

Frictionless samples set mu_s = mu_d = 0 (then the engine carries no tangential state and no
rotation). Run from anywhere: python3 data/scenes/sweep/make_sweep.py
"""
import pathlib
import re

here = pathlib.Path(__file__).resolve().parent
base = (here.parent / "paper.toml").read_text()
for mu in ("0.0", "0.5"):
    for kc in ("0.0", "1.0", "2.0", "5.0", "10.0", "20.0"):
        text = re.sub(r"^kc_over_k = .*$", f"kc_over_k = {kc}", base, flags=re.M)
        text = re.sub(r"^mu_s = .*$", f"mu_s = {mu}", text, flags=re.M)
        text = re.sub(r"^mu_d = .*$", f"mu_d = {mu}", text, flags=re.M)
        text = re.sub(r"^# The paper's scene.*$",
                      f"# The paper's sweep: kc/k = {kc}, mu = {mu} (written by make_sweep.py from paper.toml).",
                      text, count=1, flags=re.M)
        (here / f"paper_mu{mu}_kc{kc}.toml").write_text(text)
