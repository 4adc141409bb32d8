#!/usr/bin/env python3
"""Batch overhead: `envmap batch` against one `envmap convert` process per conversion.

1000 small conversions (20 lat-long 64x32 inputs made from data/forest.exr and
data/courtyard.exr at ten rotations, to cube, lat-long, sphere, paraboloid and octahedral at
sizes 8 to 26, bilinear, --threads 1, float EXR out), each measured REPS times (medians):
  process, sequential      each conversion its own `envmap convert` process, one after another
  batch, one process       `envmap batch MANIFEST --force`: every job in one process
  process, parallel -j J   each conversion its own process, J at a time (GNU parallel)
  batch-parallel -j J      scripts/batch-parallel: 4 J shards, J at a time, then --report
  batch, all up to date    `envmap batch MANIFEST` again: 1000 skip checks, no conversion
Per-job overhead is (sequential process wall - batch wall) / 1000. The scheduler's share is
the part of the wall time x the slots (1 or J) not spent inside a job's own work, that sum
taken from the logs' "seconds" (which time each job from its arguments to its output's
rename): process start-up, manifest parsing, skip checks, records and logs, GNU parallel,
the report.

Probe grids: 16 probes (a 4x2x2 grid) in a generated box room whose six walls are 100x100 quad
grids (120000 triangles, so that loading and the BVH cost something), one point light, Embree,
--size 32, all cores,
  bake --probes           one process, one scene load and BVH (its --json seconds reported)
  bake jobs in batch      `envmap batch` of 16 `bake --at` jobs: one process, a load and a BVH each
  bake processes          16 `envmap bake --at` processes, one after another

    python3 bench/batch/run.py [--build build] [--reps 3] [--jobs 2] [--out FILE]

It says how long it will take before it starts (about 2 minutes a repetition on 2 cores).
Without --out the Markdown goes to stdout and nothing under bench/results/ changes.
"""
import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FORMATS = "cube,latlong,sphere,paraboloid,octahedral"
SIZES = ",".join(str(s) for s in range(8, 27, 2))
LIGHT = "point:0,1.5,0:40,40,40"


def run(cmd, ok=(0,), **kw):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    dt = time.perf_counter() - t0
    if r.returncode not in ok:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr[-2000:]}")
    return dt, r.stdout


def job_seconds(logs):
    total, n = 0.0, 0
    for path in logs:
        with open(path) as f:
            for line in f:
                rec = json.loads(line)
                if rec["status"] == "ok":
                    total += rec["seconds"]
                    n += 1
    return total, n


def write_room(path, n):
    """A closed box [-2, 2]^3 whose six walls are n x n grids of quads (12 n^2 triangles)."""
    with open(path, "w") as f:
        base = 1
        for axis in range(3):
            for side in (-2.0, 2.0):
                for i in range(n + 1):
                    for j in range(n + 1):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = side
                        p[(axis + 1) % 3] = -2.0 + 4.0 * i / n
                        p[(axis + 2) % 3] = -2.0 + 4.0 * j / n
                        f.write(f"v {p[0]:.5f} {p[1]:.5f} {p[2]:.5f}\n")
                for i in range(n):
                    for j in range(n):
                        a = base + i * (n + 1) + j
                        b, c, d = a + 1, a + n + 1, a + n + 2
                        f.write(f"f {a} {c} {d}\nf {a} {d} {b}\n")
                base += (n + 1) ** 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--out", help="write the Markdown here (e.g. bench/results/batch.md)")
    a = ap.parse_args()
    envmap = os.path.join(a.build, "bin", "envmap")
    if not os.access(envmap, os.X_OK):
        sys.exit(f"{envmap} not found: build the envmap_cli target first")
    have_parallel = shutil.which("parallel") is not None
    print(f"bench/batch: 1000 conversions 5 ways and 16 probes 3 ways, {a.reps} repetitions: about "
          f"{2 * a.reps:.0f} minutes on 2 cores", file=sys.stderr)
    work = tempfile.mkdtemp(prefix="envmap-batch-bench.")
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")
    try:
        os.makedirs(f"{work}/in")
        for src in ("forest", "courtyard"):
            for k in range(10):
                run([envmap, "convert", f"{ROOT}/data/{src}.exr", f"{work}/in/{src}{k}.exr", "--to", "latlong",
                     "--size", "64", "--rotate", f"{36 * k},0,0", "--quiet"])
        _, listing = run([envmap, "batch", "--glob", f"{work}/in/*.exr", "--out", f"{work}/out/{{stem}}_{{format}}_{{size}}.exr",
                          "--to", FORMATS, "--size", SIZES, "--threads", "1", "--list"])
        manifest = f"{work}/manifest.jsonl"
        with open(manifest, "w") as f:
            f.write(listing)
        jobs = [json.loads(l) for l in listing.splitlines()]
        assert len(jobs) == 1000, len(jobs)
        os.makedirs(f"{work}/out")
        with open(f"{work}/commands.txt", "w") as f:  # one convert command a line, for parallel
            for j in jobs:
                f.write(" ".join([envmap] + j["args"] + ["--quiet"]) + "\n")

        rows = {k: [] for k in ("seq", "batch", "batch_jobs", "par", "bpar", "bpar_jobs", "skip",
                                "pgrid", "pbatch", "pproc", "p_load", "p_setup", "p_first", "p_rest")}
        room = f"{work}/room.obj"
        write_room(room, 100)
        with open(f"{work}/grid.json", "w") as f:
            json.dump({"grid": {"min": [-1.2, 0.3, -1.2], "max": [1.2, 1.7, 1.2], "count": [4, 2, 2]}}, f)
        os.makedirs(f"{work}/probes")
        _, grid_json = run([envmap, "bake", room, f"{work}/probes/p{{i}}.exr", "--probes", f"{work}/grid.json",
                            "--size", "32", "--light", LIGHT, "--json"], env=env)
        positions = [p["position"] for p in json.loads(grid_json)["probes"]]
        bake_jobs = [["bake", room, f"{work}/probes/b{i}.exr", "--at", ",".join(repr(c) for c in pos), "--size", "32",
                      "--light", LIGHT] for i, pos in enumerate(positions)]
        with open(f"{work}/bakes.jsonl", "w") as f:
            for i, args in enumerate(bake_jobs):
                f.write(json.dumps({"id": f"probe{i}", "args": args}) + "\n")
        for rep in range(a.reps):
            print(f"bench/batch: repetition {rep + 1} of {a.reps}", file=sys.stderr)
            t0 = time.perf_counter()
            for j in jobs:
                run([envmap] + j["args"] + ["--quiet"], env=env)
            rows["seq"].append(time.perf_counter() - t0)

            log = f"{work}/batch-{rep}.jsonl"
            dt, out = run([envmap, "batch", manifest, "--force", "--log", log, "--json"], env=env)
            rows["batch"].append(dt)
            rows["batch_jobs"].append(job_seconds([log])[0])

            if have_parallel:
                dt, _ = run(["parallel", "--will-cite", "-j", str(a.jobs)], input=open(f"{work}/commands.txt").read(),
                            env=env)
                rows["par"].append(dt)
                logdir = f"{work}/logs-{rep}"
                dt, _ = run([f"{ROOT}/scripts/batch-parallel", "-j", str(a.jobs), "-l", logdir, manifest, "--", "--force"],
                            env=dict(env, ENVMAP=envmap))
                rows["bpar"].append(dt)
                rows["bpar_jobs"].append(job_seconds(glob.glob(f"{logdir}/*.jsonl"))[0])

            dt, _ = run([envmap, "batch", manifest, "--quiet"], env=env)
            rows["skip"].append(dt)

            dt, out = run([envmap, "bake", room, f"{work}/probes/p{{i}}.exr", "--probes", f"{work}/grid.json",
                           "--size", "32", "--light", LIGHT, "--json"], env=env)
            rows["pgrid"].append(dt)
            sec = json.loads(out)["seconds"]
            for key, name in (("p_load", "scene_load"), ("p_setup", "setup"), ("p_first", "first_probe"),
                              ("p_rest", "per_probe_after_first")):
                rows[key].append(sec[name])
            dt, _ = run([envmap, "batch", f"{work}/bakes.jsonl", "--force", "--quiet"], env=env)
            rows["pbatch"].append(dt)
            t0 = time.perf_counter()
            for args in bake_jobs:
                run([envmap] + args + ["--quiet"], env=env)
            rows["pproc"].append(time.perf_counter() - t0)

        med = {k: statistics.median(v) if v else None for k, v in rows.items()}

        def spread(key):
            v = rows[key]
            return f"{med[key]:.2f} ({min(v):.2f}-{max(v):.2f})"

        cpus = os.cpu_count()
        lines = [
            "# Batch overhead: one process for many jobs against one process per job",
            "",
            f"Generated by `bench/batch/run.py` ({time.strftime('%Y-%m-%d')}, {cpus} cores, {a.reps} "
            f"repetitions: medians, the range in brackets). 1000 conversions of 64x32 lat-long maps (20 inputs) "
            f"to cube, lat-long, sphere, paraboloid and octahedral at sizes 8 to 26, bilinear, `--threads 1`, "
            f"float EXR out; the methods and the definition of the shares are in the script's header.",
            "",
            "| how | wall s | per job ms | in jobs s | outside jobs (share of wall x slots) |",
            "|---|---|---|---|---|",
        ]
        seq = med["seq"]
        lines.append(f"| one `envmap convert` process per job, sequential | {spread('seq')} | {seq:.1f} | n/a | n/a |")
        b, bj = med["batch"], med["batch_jobs"]
        lines.append(f"| `envmap batch`, one process | {spread('batch')} | {b:.1f} | {bj:.2f} | "
                     f"{b - bj:.2f} s ({(b - bj) / b:.1%}) |")
        if med["par"] is not None:
            p, bp, bpj, j = med["par"], med["bpar"], med["bpar_jobs"], a.jobs
            lines.append(f"| one process per job, GNU parallel -j {j} | {spread('par')} | {p:.1f} | n/a | n/a |")
            lines.append(f"| `scripts/batch-parallel -j {j}` ({4 * j} shards, then the report) | {spread('bpar')} | "
                         f"{bp:.1f} | {bpj:.2f} | {bp * j - bpj:.2f} slot-s ({(bp * j - bpj) / (bp * j):.1%}) |")
        s = med["skip"]
        lines.append(f"| `envmap batch`, all 1000 up to date (skip checks only) | {spread('skip')} | {s:.2f} | 0 | "
                     f"{s:.2f} s (100%) |")
        lines += [
            "",
            f"Per-job overhead of a process per job over `batch` (medians): ({seq:.2f} - {b:.2f}) s / 1000 = "
            f"{(seq - b):.1f} ms a job (process start-up: dynamic loading, static initialisation); `batch` "
            f"does the same 1000 jobs in {b / seq:.0%} of the sequential processes' time. Per job, the "
            f"columns are wall ms / 1000 jobs.",
        ]
        lines += [
            "",
            "## Probe grids",
            "",
            f"16 probes (a 4x2x2 grid) in a generated box room of 120000 triangles (six walls of 100x100 "
            f"quads, a 4 MB OBJ) with one point light, Embree on all cores, `--size 32`, float EXR out.",
            "",
            "| how | wall s | per probe ms |",
            "|---|---|---|",
            f"| `envmap bake --probes` (one scene load, one BVH) | {spread('pgrid')} | {med['pgrid'] / 16 * 1e3:.1f} |",
            f"| `envmap batch` of 16 `bake --at` jobs (a load and a BVH each) | {spread('pbatch')} | "
            f"{med['pbatch'] / 16 * 1e3:.1f} |",
            f"| 16 `envmap bake --at` processes | {spread('pproc')} | {med['pproc'] / 16 * 1e3:.1f} |",
            "",
            f"`bake --probes --json` (medians): scene load {med['p_load'] * 1e3:.2f} ms, setup (BVH) "
            f"{med['p_setup'] * 1e3:.2f} ms, first probe {med['p_first'] * 1e3:.2f} ms, then "
            f"{med['p_rest'] * 1e3:.2f} ms a probe (tracing and writing). The other two rows pay the scene "
            f"load and the BVH for every probe.",
        ]
        text = "\n".join(lines) + "\n"
        if a.out:
            with open(a.out, "w") as f:
                f.write(text)
            print(f"bench/batch: wrote {a.out}", file=sys.stderr)
        else:
            sys.stdout.write(text)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
