#!/usr/bin/env python3
"""Prints the README's validation tables (markdown) from a `breaksim validate` summary.json.

    python3 scripts/validation_table.py results/validate/summary.json
"""
import json
import sys

j = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "results/validate/summary.json"))
t = j["targets"]
print(f"Targets: model inside the 95 % interval at {t['model_inside_ci95']} of {t['energies']} energies; "
      f"t10 within 0.5 points at {t['t10_within_0.5_points']}; PSD within 2 points at {t['psd_within_2_points']}"
      + (f", within max(2 points, 1.96 standard errors) at {t['psd_consistent_with_model']}" if 'psd_consistent_with_model' in t else "")
      + "; " + (f"PSD pooled over the energies within {t['pooled_psd_gap_points']:.2f} points; " if 'pooled_psd_gap_points' in t else "")
      + f"wall {j['wall_seconds']:.1f} s.\n")
worst_t10 = max((abs(r["t10"] - r["model_t10"]), m["material"], r["nominal_energy_J_per_kg"])
                for m in j["materials"] for r in m["energies"] if r["broken"] > 0)
worst_psd = max((r["max_psd_error_points"], m["material"], r["nominal_energy_J_per_kg"], r["broken"])
                for m in j["materials"] for r in m["energies"] if r["broken"] > 0)
worst_mass = max(r["mass_error_relative"] for m in j["materials"] for r in m["energies"])
print(f"Largest t10 gap {worst_t10[0]:.2f} points ({worst_t10[1]} at {worst_t10[2]:.1f} J/kg); largest PSD gap "
      f"{worst_psd[0]:.2f} points ({worst_psd[1]} at {worst_psd[2]:.1f} J/kg, {worst_psd[3]} broken); "
      f"largest mass error {worst_mass:.1e}.\n")
for m in j["materials"]:
    print(f"{m['material']} (E50 = {m['E50_J_per_kg']:.2f} J/kg):\n")
    if "pooled_psd_gap_points" in m:
        print(f"Progeny of all {m['pooled_broken']} broken particles pooled over the energies: largest gap to the model "
              f"{m['pooled_psd_gap_points']:.2f} points on the fine grid.\n")
    print("| nominal J/kg | absorbed J/kg | broken | fraction [95 %] | P0 nominal | P0 absorbed | t10 | t10 fragments only | model t10 | PSD gap | PSD consistent |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in m["energies"]:
        print("| %.1f | %.1f ± %.1f | %d/%d | %.3f [%.3f, %.3f] | %.4f | %.3f | %.2f | %.2f | %.2f | %.2f | %s |" % (
            r["nominal_energy_J_per_kg"], r["absorbed_energy_mean_J_per_kg"], r["absorbed_energy_sd_J_per_kg"],
            r["broken"], r["particles"], r["fraction_broken"], r["ci95_low"], r["ci95_high"], r["model_P0_nominal"],
            r["model_P0_absorbed"], r["t10"], r["t10_resolved"], r["model_t10"], r["max_psd_error_points"],
            ("-" if r["broken"] == 0 else ("yes" if r.get("psd_consistent", True) else "no"))))
    print()
