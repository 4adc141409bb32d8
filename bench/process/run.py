#!/usr/bin/env python3
"""Whole-process benchmark: `envmap convert` against exrenvmap and against OpenEXR alone.

Every job runs as a process, timed from fork to exit (wall clock), with its file I/O, in
alternation with its peers, REPS times; the table gives medians. The peers and options:
  exrenvmap (OpenEXR's tool, one thread: it sets no thread pool)
      bilinear rows:  exrenvmap -f 1 1   (one point sample per texel; its filter radius 1)
      area rows:      exrenvmap          (its default 5x5 supersampling)
      it reads through the RGBA interface and writes half, tiled 64x64, ZIP.
  envmap convert --threads T, float output unless the row says half (then --pixel-type half),
      ZIP (the default), the default (cell) grid for lat-long and OpenEXR's node grid for
      cubes in .exr, as exrenvmap.
  OpenEXR alone (bench/process/exr_io_reference.cpp): read the job's input and write the
      pixels envmap wrote, same file layout, pixel type and compression, on T threads; the
      process' start-up is measured separately (`--help` of the same binary).
Inputs are made from data/forest.exr by envmap (float ZIP lat-long 2048x1024 and 256x128,
float ZIP cube 6x1024^2).

    python3 bench/process/run.py [--build build] [--reps 5] [--threads 1,2] [--out FILE]

Without --out the Markdown table goes to stdout and nothing under bench/results/ changes.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# (label, input, envmap arguments, exrenvmap arguments, envmap filter, half output)
JOBS = [
    ("lat-long 256 -> cube 32, bilinear", "ll256", ["--to", "cube", "--size", "32"], ["-c", "-w", "32", "-f", "1", "1"], "bilinear", False),
    ("lat-long 2048 -> cube 128, bilinear", "ll2048", ["--to", "cube", "--size", "128"], ["-c", "-w", "128", "-f", "1", "1"], "bilinear", False),
    ("lat-long 2048 -> cube 1024, bilinear", "ll2048", ["--to", "cube", "--size", "1024"], ["-c", "-w", "1024", "-f", "1", "1"], "bilinear", False),
    ("lat-long 2048 -> cube 1024, bilinear, half out", "ll2048", ["--to", "cube", "--size", "1024", "--pixel-type", "half"], ["-c", "-w", "1024", "-f", "1", "1"], "bilinear", True),
    ("cube 1024 -> lat-long 2048, bilinear", "cube1024", ["--to", "latlong", "--size", "2048"], ["-l", "-w", "2048", "-f", "1", "1"], "bilinear", False),
    ("lat-long 2048 -> cube 128, area", "ll2048", ["--to", "cube", "--size", "128"], ["-c", "-w", "128"], "area", False),
    ("lat-long 2048 -> cube 1024, area", "ll2048", ["--to", "cube", "--size", "1024"], ["-c", "-w", "1024"], "area", False),
]


def timed(cmd, env=None):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return dt, r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--out", help="write the Markdown here (e.g. bench/results/process.md)")
    ap.add_argument("--jobs", help="comma-separated job numbers (1-based) to run; default all")
    a = ap.parse_args()
    envmap = os.path.join(a.build, "bin", "envmap")
    ref = os.path.join(a.build, "bin", "envmap_exr_io_reference")
    exrenvmap = shutil.which("exrenvmap")
    for p in (envmap, ref):
        if not os.path.exists(p):
            sys.exit(f"{p} is missing: build the project first (cmake --build {a.build})")
    threads = [int(t) for t in a.threads.split(",")]
    jobs = [JOBS[int(i) - 1] for i in a.jobs.split(",")] if a.jobs else JOBS
    # A rough bound from this project's 2-core CI machine: about 6 s per job and repetition.
    est = len(jobs) * a.reps * (len(threads) + 2) * 1.5
    print(f"process benchmark: {len(jobs)} jobs x {a.reps} repetitions x {len(threads)} thread counts; "
          f"expect about {est / 60:.0f} min", file=sys.stderr)

    work = tempfile.mkdtemp(prefix="envmap-process-")
    try:
        sample = os.path.join(ROOT, "data", "forest.exr")
        inputs = {"ll256": os.path.join(work, "ll256.exr"), "ll2048": os.path.join(work, "ll2048.exr"),
                  "cube1024": os.path.join(work, "cube1024.exr")}
        timed([envmap, "convert", sample, inputs["ll2048"], "--to", "latlong", "--size", "2048", "--pixel-type", "float", "--quiet"])
        timed([envmap, "convert", sample, inputs["ll256"], "--to", "latlong", "--size", "256", "--pixel-type", "float", "--quiet"])
        timed([envmap, "convert", inputs["ll2048"], inputs["cube1024"], "--to", "cube", "--size", "1024", "--quiet"])
        startup = statistics.median(_startup(ref) for _ in range(a.reps))

        rows = []
        for label, src, eargs, xargs, filt, half in jobs:
            inp = inputs[src]
            times = {f"envmap T={t}": [] for t in threads}
            times.update({f"io T={t}": [] for t in threads})
            times["exrenvmap"] = []
            for _ in range(a.reps):
                for t in threads:
                    out = os.path.join(work, f"out{t}.exr")
                    dt, _ = timed([envmap, "convert", inp, out, *eargs, "--filter", filt, "--threads", str(t), "--quiet"])
                    times[f"envmap T={t}"].append(dt)
                    _, o = timed([ref, inp, out, os.path.join(work, "ref.exr"), str(t)])
                    r, w = (float(x) for x in o.split())
                    times[f"io T={t}"].append(r + w + startup)
                if exrenvmap:
                    dt, _ = timed([exrenvmap, *xargs, inp, os.path.join(work, "x.exr")])
                    times["exrenvmap"].append(dt)
            rows.append((label, {k: statistics.median(v) for k, v in times.items() if v}))
            print(f"  {label}: " + ", ".join(f"{k} {v:.3f} s" for k, v in rows[-1][1].items()), file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    lines = [
        "# Whole-process times: envmap convert, exrenvmap, OpenEXR alone",
        "",
        f"Generated by `bench/process/run.py` ({time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores, "
        f"median of {a.reps} alternating runs). Wall-clock seconds from process start to exit, file I/O included. "
        "`envmap T` is `envmap convert --threads T`; `OpenEXR alone T` is OpenEXR reading that job's input and "
        "writing the file envmap wrote (same layout, pixel type, compression) on T threads, plus an OpenEXR "
        f"program's start-up with no work ({startup * 1000:.0f} ms); exrenvmap runs on one thread with `-f 1 1` for the bilinear "
        "rows and its default 5x5 filter for the area rows, and always writes half. See the script's header for every option.",
        "",
    ]
    head = "| job | " + " | ".join(f"envmap T={t} | OpenEXR alone T={t} | envmap / OpenEXR alone" for t in threads)
    head += " | exrenvmap | envmap T=1 / exrenvmap |" if exrenvmap else " |"
    lines.append(head)
    lines.append("|---" * (1 + 3 * len(threads) + (2 if exrenvmap else 0)) + "|")
    for label, m in rows:
        cells = [label]
        for t in threads:
            e, io = m[f"envmap T={t}"], m[f"io T={t}"]
            cells += [f"{e:.3f}", f"{io:.3f}", f"{e / io:.2f}"]
        if exrenvmap:
            cells += [f"{m['exrenvmap']:.3f}", f"{m[f'envmap T={threads[0]}'] / m['exrenvmap']:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
        print(f"wrote {a.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)


def _startup(ref):
    t0 = time.perf_counter()
    subprocess.run([ref], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
