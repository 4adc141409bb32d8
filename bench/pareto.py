#!/usr/bin/env python3
"""Summarise bench/results/accuracy.tsv (envmap-bench accuracy) per output size:
  1. every method's median time and error over the conversion pairs it ran, and on how many of
     those pairs it is on the error/time Pareto frontier of that pair (like with like: a
     frontier is computed among the methods that ran the same pair);
  2. each peer against libenvmap on exactly the pairs the peer supports: median ratios of time
     and of error to the envmap CLI's bilinear and area filters, both timed as processes with
     their EXR file I/O and scored on their own texel grids (like with like; the kernel-only
     rows of libenvmap's back-ends are in table 1, marked `kernel`).
    python3 bench/pareto.py [bench/results/accuracy.tsv] > summary.md"""
import csv
import statistics
import sys
from collections import defaultdict

path = sys.argv[1] if len(sys.argv) > 1 else "bench/results/accuracy.tsv"
with open(path) as f:
    header = f.readline().strip()
    rows = list(csv.DictReader(f, delimiter="\t"))

OURS = ("cpu", "gpu")  # libenvmap's back-ends, timed in-process: the kernel only


def timing(r):
    return r.get("timing") or ("kernel" if r["device"] in OURS else "process")


def label(r):
    if r["device"] == "gpu":
        return f"{r['filter']} (gpu)"
    t = r["threads"]
    return f"{r['filter']} ({r['device']}, {t} thread{'s' if t != '1' else ''})"


def dominated(a, b):
    """b dominates a: no slower and no less accurate, errors within 1% counting as equal (the
    GPU's float sums differ from the CPU's in the sixth digit, which is no accuracy gain)."""
    same_e = abs(b["e"] - a["e"]) <= 0.01 * max(a["e"], b["e"])
    return b["s"] <= a["s"] and (b["e"] <= a["e"] or same_e) and (b["s"] < a["s"] or (b["e"] < a["e"] and not same_e))


med = statistics.median
print(f"Summary of `{path}` ({header.lstrip('# ')}).\n")
print("Times are medians of each case's runs: `kernel` rows time libenvmap's conversion in-process, "
      "`process` rows a whole process with its EXR file I/O (the envmap CLI and the peers); `rmse` is the solid-angle-weighted relative RMSE against the "
      "true texel averages; `sun` and `energy` are relative errors of the energy within 10 degrees of the "
      "sun and over the sphere. `frontier` counts the pairs on which the method is on the error/time "
      "Pareto frontier among all methods that ran that pair (errors within 1% count as equal).\n")
maxthreads = max(int(r["threads"]) for r in rows if r["device"] == "cpu")
for size in sorted({int(r["size"]) for r in rows}):
    at = [r for r in rows if int(r["size"]) == size]
    by_pair = defaultdict(list)
    for r in at:
        by_pair[(r["from"], r["to"])].append(dict(m=label(r), s=float(r["seconds"]), e=float(r["rmse_avg"])))
    frontier = defaultdict(int)
    for cases in by_pair.values():
        for c in cases:
            if not any(dominated(c, o) for o in cases):
                frontier[c["m"]] += 1
    methods = defaultdict(list)
    for r in at:
        methods[label(r)].append(r)
    print(f"### Output size {size} (cube-face equivalent)\n")
    print("| method | timing | pairs | ms | Mtexel/s | rmse | |sun| | |energy| | frontier |")
    print("|---|---|---|---|---|---|---|---|---|")
    summary = []
    for m, rs in methods.items():
        summary.append((med(float(r["seconds"]) for r in rs), m, rs))
    for ms, m, rs in sorted(summary, key=lambda x: x[0]):
        print(f"| {m} | {timing(rs[0])} | {len(rs)} | {ms * 1e3:.3g} | {med(float(r['mtexel_per_s']) for r in rs):.3g} | "
              f"{med(float(r['rmse_avg']) for r in rs):.3g} | {med(abs(float(r['lobe_energy_err'])) for r in rs):.2g} | "
              f"{med(abs(float(r['energy_err'])) for r in rs):.2g} | {frontier[m]}/{len(rs)} |")
    print()
    # Peers against the envmap CLI on the same pairs: processes against a process.
    ours = {}
    for r in at:
        base = r["filter"].split(" ")[0]
        if r["device"] == "envmap" and base in ("bilinear", "area"):
            ours[(r["from"], r["to"], base)] = r
    peers = defaultdict(list)
    for r in at:
        if r["device"] not in OURS and r["device"] != "envmap":
            peers[label(r)].append(r)
    if peers and ours:
        print("Peers against the envmap CLI on the pairs each peer ran (ratios > 1: the peer is slower or less "
              "accurate). Both sides are whole processes with their EXR file I/O, scored on their own texel "
              "grids; the `note` column of accuracy.tsv says more.\n")
        print("| peer | pairs | time / envmap bilinear | rmse / envmap bilinear | time / envmap area | "
              "rmse / envmap area | note |")
        print("|---|---|---|---|---|---|---|")
        for m, rs in sorted(peers.items()):
            tb, eb, ta, ea = [], [], [], []
            for r in rs:
                b = ours.get((r["from"], r["to"], "bilinear"))
                a = ours.get((r["from"], r["to"], "area"))
                if b:
                    tb.append(float(r["seconds"]) / float(b["seconds"]))
                    eb.append(float(r["rmse_avg"]) / float(b["rmse_avg"]))
                if a:
                    ta.append(float(r["seconds"]) / float(a["seconds"]))
                    ea.append(float(r["rmse_avg"]) / float(a["rmse_avg"]))
            note = rs[0]["note"].split(";")[0] if rs[0]["note"] else ""
            fmt = lambda v: f"{med(v):.3g}" if v else "-"
            print(f"| {m} | {len(rs)} | {fmt(tb)} | {fmt(eb)} | {fmt(ta)} | {fmt(ea)} | {note} |")
        print()
