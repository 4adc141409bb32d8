#!/usr/bin/env python3
"""Summarise bench/results/accuracy.tsv: per output size, each method's median time and error
over the conversion pairs, and which methods are on the error/time Pareto frontier.
    python3 bench/pareto.py [bench/results/accuracy.tsv] > summary.md"""
import csv
import statistics
import sys

path = sys.argv[1] if len(sys.argv) > 1 else "bench/results/accuracy.tsv"
with open(path) as f:
    header = f.readline().strip()
    rows = list(csv.DictReader(f, delimiter="\t"))

print(f"Summary of `{path}` ({header.lstrip('# ')}): medians over the conversion pairs.\n")
for size in sorted({int(r["size"]) for r in rows}):
    methods = {}
    for r in rows:
        if int(r["size"]) != size:
            continue
        key = (r["filter"], r["device"], r["threads"])
        methods.setdefault(key, []).append(r)
    summary = []
    for (flt, dev, thr), rs in methods.items():
        summary.append(dict(
            method=f"{flt} ({dev}, {thr} thread{'s' if thr != '1' else ''})", pairs=len(rs),
            ms=statistics.median(float(r["seconds"]) * 1e3 for r in rs),
            rate=statistics.median(float(r["mtexel_per_s"]) for r in rs),
            rmse=statistics.median(float(r["rmse_avg"]) for r in rs),
            sun=statistics.median(abs(float(r["lobe_energy_err"])) for r in rs),
            energy=statistics.median(abs(float(r["energy_err"])) for r in rs)))
    for m in summary:
        m["pareto"] = not any(o["ms"] <= m["ms"] and o["rmse"] <= m["rmse"] and (o["ms"] < m["ms"] or o["rmse"] < m["rmse"])
                              for o in summary)
    print(f"### Output size {size} (cube-face equivalent)\n")
    print("| method | pairs | ms | Mtexel/s | rmse vs texel averages | |sun energy err| | |energy err| | Pareto |")
    print("|---|---|---|---|---|---|---|---|")
    for m in sorted(summary, key=lambda m: m["ms"]):
        print(f"| {m['method']} | {m['pairs']} | {m['ms']:.3g} | {m['rate']:.3g} | {m['rmse']:.3g} | {m['sun']:.3g} | "
              f"{m['energy']:.3g} | {'yes' if m['pareto'] else ''} |")
    print()
