#!/usr/bin/env python3
"""Independent reference values for tests/model/test_tavares.cpp.

Computed with mpmath (50 digits) straight from the paper's equations as read in
shared/reference/model-notes.md, without using any breaksim code. Run:
    python3 tests/model/reference_values.py
and paste the printed table into the test if the equations' reading ever changes.
"""
from mpmath import mp, mpf, erf, erfinv, exp, log, sqrt, betainc

mp.dps = 50
MATS = {
    "copper_ore": dict(g=5, s2=mpf("0.638"), A=mpf("67.71"), b=mpf("0.0294"), Einf=mpf("213.5"),
                       d0=mpf("8.073e-3"), phi=mpf("1.219"),
                       al=["0.51", "1.07", "1.01", "1.08", "1.01", "1.03", "1.03"],
                       be=["11.95", "13.87", "8.09", "3.03", "0.53", "0.36", "0.30"]),
    "limestone": dict(g=mpf("5.4"), s2=mpf("0.642"), A=mpf("53.3"), b=mpf("0.033"), Einf=mpf("7"),
                      d0=mpf("0.1"), phi=mpf("0.8"),
                      al=["0.19", "0.56", "0.78", "1.12", "1.17", "1.43", "1.92"],
                      be=["7.78", "7.51", "5.55", "3.01", "0.54", "0.40", "0.42"]),
}
L = mpf("5.47e-3")
for name, m in MATS.items():
    E50 = m["Einf"] * (1 + (m["d0"] / L) ** m["phi"])
    Emax = 4 * E50
    print(f"// {name}: E50 = {mp.nstr(E50, 17)}  Emax = {mp.nstr(Emax, 17)}")
    for E in [mpf(50) * E50 / 556, mpf(1) * E50 / 4, E50 / 2, E50, 2 * E50, 3 * E50]:
        Es = Emax * E / (Emax - E)
        P = (1 + erf((log(Es) - log(E50)) / sqrt(2 * m["s2"]))) / 2
        x = E50 * exp(sqrt(2 * m["s2"]) * erfinv(P - 1))
        E50b = x * Emax / (Emax + x)
        t10 = m["A"] * (1 - exp(-m["b"] * E / E50b))
        t10lit = m["A"] * (1 - exp(-m["b"] * E / x))
        tn = [100 * betainc(mpf(a), mpf(b), 0, t10 / 100, regularized=True) for a, b in zip(m["al"], m["be"])]
        print("{" + ", ".join(mp.nstr(v, 17) for v in [E, P, E50b, x, t10, t10lit] + tn) + "},")
