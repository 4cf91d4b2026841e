#!/usr/bin/env python3
"""Calibrating a material's size effect (E_inf, d0, phi of eq. 3) to measured breakage fractions.

The "measurements" are generated here from a known material, so that the fit can be checked:
for each size class and energy, `--particles` particles get their fracture energies sampled from
the model (P0^-1 of a seeded uniform variate, as the simulation samples them), and the fraction
whose fracture energy lies below the test energy is the measured breakage fraction. The fit then
maximises the binomial likelihood of those fractions over (E_inf, d0, phi) with scipy, starting
from a deliberately wrong guess, and prints the recovered parameters beside the true ones.

    PYTHONPATH=build/python python3 examples/calibrate.py [--particles 2000] [--plot fit.png]

Exit code 0 when every parameter is recovered within --tolerance (relative), 1 otherwise.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy import optimize

import breaksim as bs

# Size classes around the material's d0: far below d0, E50 = E_inf (d0/L)^phi only fixes the
# product E_inf d0^phi, so tests must reach sizes near and above d0 to separate the three.
SIZE_FACTORS = np.array([1 / 8, 1 / 4, 1 / 2, 1.0, 2.0, 4.0])  # times d0
PROBABILITIES = np.array([0.05, 0.2, 0.4, 0.6, 0.8, 0.95])      # energies at these true P0


def measure(material, particles: int, seed: int):
    """Breakage fractions of `particles` virtual drop tests at each (size, energy)."""
    rng = np.random.default_rng(seed)
    rows = []
    for L in SIZE_FACTORS * material.d0:
        energies = bs.energy_at_probability(material, L, PROBABILITIES)
        for E in energies:
            u = rng.uniform(np.nextafter(0.0, 1.0), 1.0, particles)
            fracture = bs.fracture_energy_from_uniform(material, L, u)  # one particle each
            rows.append((L, float(E), int(np.sum(fracture < E)), particles))
    return np.array(rows)


def with_size_effect(base, E_inf, d0, phi):
    return bs.material(base.name, E_inf=E_inf, d0=d0, phi=phi)


def fit(base, data, guess):
    L, E, k, n = data.T

    def nll(x):
        E_inf, d0, phi = np.exp(x[0]), np.exp(x[1]), x[2]
        try:
            m = with_size_effect(base, E_inf, d0, phi)
        except bs.InputError:
            return 1e30  # outside the material's accepted ranges
        p = np.clip(bs.breakage_probability(m, L, E), 1e-12, 1 - 1e-12)
        return -float(np.sum(k * np.log(p) + (n - k) * np.log1p(-p)))

    x0 = np.array([np.log(guess[0]), np.log(guess[1]), guess[2]])
    r = optimize.minimize(nll, x0, method="Nelder-Mead",
                          options=dict(xatol=1e-7, fatol=1e-9, maxiter=4000, maxfev=8000))
    return np.exp(r.x[0]), np.exp(r.x[1]), r.x[2], r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--material", default="copper_ore", help="the known material the data are generated from")
    ap.add_argument("--particles", type=int, default=2000, help="particles per size and energy")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tolerance", type=float, default=0.15, help="accepted relative error of each parameter")
    ap.add_argument("--plot", help="PNG of the measured fractions and the fitted P0 (needs matplotlib)")
    a = ap.parse_args(argv)
    if a.particles < 10:
        ap.error("--particles: at least 10")
    true = bs.material(a.material)
    data = measure(true, a.particles, a.seed)
    guess = (true.E_inf * 2.0, true.d0 * 0.4, true.phi * 0.6)
    E_inf, d0, phi, r = fit(true, data, guess)
    got = {"E_inf": E_inf, "d0": d0, "phi": phi}
    want = {"E_inf": true.E_inf, "d0": true.d0, "phi": true.phi}
    units = {"E_inf": "J/kg", "d0": "m", "phi": ""}
    print(f"{a.material}: {len(data)} tests x {a.particles} particles, fit {'converged' if r.success else 'FAILED'} "
          f"after {r.nfev} evaluations")
    print(f"{'parameter':>10} {'true':>12} {'guess':>12} {'fitted':>12} {'error':>8}")
    ok = r.success
    for key, g in zip(got, guess):
        err = abs(got[key] - want[key]) / abs(want[key])
        ok &= err <= a.tolerance
        print(f"{key:>10} {want[key]:12.5g} {g:12.5g} {got[key]:12.5g} {100 * err:7.2f}% {units[key]}")
    if a.plot:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("--plot: matplotlib is not installed (apt-get install python3-matplotlib); no plot", file=sys.stderr)
        else:
            fitted = with_size_effect(true, E_inf, d0, phi)
            fig, ax = plt.subplots(figsize=(6, 4))
            for i, L in enumerate(SIZE_FACTORS * true.d0):
                sel = data[:, 0] == L
                ax.plot(data[sel, 1], data[sel, 2] / data[sel, 3], "o", color=f"C{i}", label=f"{L * 1e3:g} mm")
                e = np.geomspace(data[sel, 1].min() / 2, bs.emax(fitted, L) * 0.999, 200)
                ax.plot(e, bs.breakage_probability(fitted, L, e), "-", color=f"C{i}")
            ax.set_xscale("log")
            ax.set_xlabel("specific energy (J/kg)")
            ax.set_ylabel("breakage fraction")
            ax.legend(title="size")
            fig.tight_layout()
            fig.savefig(a.plot + ".tmp.png")
            import os
            os.replace(a.plot + ".tmp.png", a.plot)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
