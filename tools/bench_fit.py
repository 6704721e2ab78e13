"""Held-out error of the rational fits `splane fit` gives by default, before and after the lag
roots are optimised by default: fixed geometric roots (`--geometric-roots`, the plain start),
the default (roots optimised from that start), and the default with more lags.

Data: `splane gaf CASE --ray 90:1.2:25` (25 points 0 <= k <= 1.2, step 0.05) plus three points
that are held out of every fit: p = 0.325i and 0.775i (between the grid points) and
p = -0.15 + 0.45i (off the axis the fit sees). The error at a point is the largest relative
element error of fit.json (|Q_fit,ij - Q_ij| / s_ij, s_ij = max(max_k |Q_ij|, 0.01 max |Q|)
over the fit points; docs/formats.md).

Usage: python tools/bench_fit.py [--cases modes/ueda_ar3.json,modes/binary_wing.json]
[--splane BIN] (BIN defaults to $SPLANE_BIN, else target/release/splane)
"""
import argparse
import json
import re
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
HELD = [(0.0, 0.325), (0.0, 0.775), (-0.15, 0.45)]
FITS = [
    ("roger", 4, ["--geometric-roots"]),
    ("roger", 4, []),
    ("roger", 6, []),
    ("minimum-state", 4, ["--geometric-roots"]),
    ("minimum-state", 4, []),
    ("minimum-state", 6, []),
]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def held_errors(fit_json):
    f = json.load(open(fit_json))
    err = {}
    for pt in f["points"]:
        if pt["set"] == "holdout":
            err[(round(pt["p"][0], 6), round(pt["p"][1], 6))] = max(max(r) for r in pt["error"])
    return [err[(round(a, 6), round(b, 6))] for a, b in HELD]


def fit_time(stdout):
    """The fit's wall seconds as `splane fit` prints them (fit.json holds no timings)."""
    m = re.search(r"^\s*time ([0-9.]+) s", stdout, re.M)
    return float(m.group(1)) if m else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", default="modes/ueda_ar3.json,modes/binary_wing.json")
    ap.add_argument("--splane", default=os.environ.get(
        "SPLANE_BIN", os.path.join(HERE, "..", "target", "release", "splane")))
    a = ap.parse_args()
    print("held-out error (max relative element error) at p = 0.325i | 0.775i | -0.15+0.45i; "
          "fit time (s)")
    print(f"{'case':<14} | {'method':<13} | {'lags':>4} | {'roots':<9} | {'0.325i':>7} | "
          f"{'0.775i':>7} | {'-0.15+0.45i':>11} | {'time':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for case in a.cases.split(","):
            gaf = os.path.join(tmp, "gaf.json")
            pts = sum([["--p", f"{re},{im}"] for re, im in HELD], [])
            run([a.splane, "gaf", case, "--ray", "90:1.2:25", *pts, "--out", gaf])
            hold = sum([["--holdout", f"{re},{im}"] for re, im in HELD], [])
            for method, lags, extra in FITS:
                out = os.path.join(tmp, "fit.json")
                log = run([a.splane, "fit", gaf, "--method", method, "--lags", str(lags),
                           *hold, *extra, "--out", out])
                e, t = held_errors(out), fit_time(log)
                roots = "geometric" if extra else "optimised"
                name = os.path.splitext(os.path.basename(case))[0]
                print(f"{name:<14} | {method:<13} | {lags:>4} | {roots:<9} | "
                      f"{100 * e[0]:>6.2f}% | {100 * e[1]:>6.2f}% | {100 * e[2]:>10.2f}% | "
                      f"{t:>6.3f}")


if __name__ == "__main__":
    main()
