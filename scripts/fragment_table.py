#!/usr/bin/env python3
"""Markdown table of `breaksim fragment-study` outputs (the README's fragmenter accuracy table).

usage: fragment_table.py STUDY_200.csv STUDY_200_RANDOM_IMPACT.csv STUDY_20.csv
"""
import csv
import sys


def rows(path):
    with open(path) as f:
        return {(r["material"], r["P"] or ("t10=" + r["t10_target"][:4])): r for r in csv.DictReader(f)}


def f(x, d=2):
    return f"{float(x):+.{d}f}" if x not in ("", None) else "-"


def gap(r):
    if not r:
        return "-"
    return "%.2f (%.3f)" % (float(r["max_mean_error_points"]), float(r["at_size_over_L"]))


a, b, c = (rows(p) for p in sys.argv[1:4])
print("| material | P0 | t10 target | 200 seeds: largest gap (at s/L) | L/1.2 | L/1.5 | L/2 | L/4 | t10 gap | spread (sd) "
      "| random impact, 200 seeds: largest gap (at s/L) | 20 seeds: largest gap | tess. equiv. | CPU ms (median) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for k, r in a.items():
    ri, r20 = b.get(k), c.get(k)
    print(f"| {r['material']} | {r['P'] or '-'} | {float(r['t10_target']):.3f} "
          f"| {float(r['max_mean_error_points']):.2f} ({float(r['at_size_over_L']):.3f}) "
          f"| {f(r['err_L1.2'])} | {f(r['err_L1.5'])} | {f(r['err_L2'])} | {f(r['err_L4'])} "
          f"| {float(r['mean_t10_error_points']):.2f} | {float(r['max_spread_sd_points']):.1f} "
          f"| {gap(ri)} | {gap(r20)} "
          f"| {float(r['mean_tessellation_equivalents']):.2f} | {float(r['median_cpu_ms']):.1f} |")
