#!/usr/bin/env python3
"""Filament's cmgen against libenvmap's exact GGX chain, on cmgen's own levels.

    PYTHONPATH=build/python python3 bench/ibl/cmgen_compare.py IN.exr [--size 64] [--envmap build/bin/envmap]

cmgen (--no-mirror --ibl-ld) writes levels from --size down to 16 x 16 faces, level m of M at
perceptual roughness r = 1 - sqrt(1 - m / (M - 1)) (Filament's lodToPerceptualRoughness, the
inverse of lod = r (2 - r)), alpha = r^2, with the split-sum weighting libenvmap uses. Its faces
px nx py ny pz nz are our -X +X +Y -Y +Z -Z, each flipped left-right (docs/peers.md), on the
cell grid. libenvmap's chain is computed at the same roughness values (--roughness), exactly and
by filtered importance sampling, from the same input, and each level's relative RMSE against
the exact one (solid-angle weighted) is printed with the run times. cmgen reads neither DWAB
nor our tags, so the input is first rewritten as a ZIP-compressed OpenEXR lat-long.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import envmap


def ktx2_levels(path):
    """The float RGBA levels of a KTX2 cube written with --pixel-type float: [level][face] (n, n, 4)."""
    b = open(path, "rb").read()
    count = int.from_bytes(b[40:44], "little")
    n0 = int.from_bytes(b[20:24], "little")
    levels = []
    for l in range(count):
        off = int.from_bytes(b[80 + 24 * l:88 + 24 * l], "little")
        n = n0 >> l
        a = np.frombuffer(b, dtype="<f4", count=6 * n * n * 4, offset=off).reshape(6, n, n, 4)
        levels.append(a)
    return levels


def solid_angles(n):
    s = (np.arange(n) + 0.5) / n * 2 - 1
    a, b = np.meshgrid(s, s)
    w = 4.0 / (n * n) / (1 + a * a + b * b) ** 1.5  # the density at the centre: fine for a metric
    return np.broadcast_to(w, (6, n, n))


def rel_rmse(a, ref):
    w = solid_angles(a.shape[1])[..., None]
    return float(np.sqrt((w * (a - ref) ** 2).sum() / (w * ref ** 2).sum()))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("input")
    p.add_argument("--size", type=int, default=64)
    p.add_argument("--envmap", default="build/bin/envmap")
    o = p.parse_args()
    tmp = tempfile.mkdtemp()
    try:
        src = os.path.join(tmp, "in.exr")
        subprocess.run([o.envmap, "convert", o.input, src, "--from", "latlong", "--to", "latlong", "--compression", "zip",
                        "-q"], check=True)
        os.makedirs(os.path.join(tmp, "ld"))
        t = time.time()
        subprocess.run(["cmgen", "--no-mirror", "-q", "--format=exr", "--size=%d" % o.size,
                        "--ibl-ld=" + os.path.join(tmp, "ld"), src], check=True)
        cmgen_seconds = time.time() - t
        folder = os.path.join(tmp, "ld", "in")
        count = len([f for f in os.listdir(folder) if f.endswith("_px.exr")])
        rough = [0.0 if m == 0 else 1 - np.sqrt(1 - m / (count - 1)) for m in range(count)]
        ours = {}
        for method in ("exact", "importance"):
            out = os.path.join(tmp, method + ".ktx2")
            args = [o.envmap, "ibl", src, "--specular", out, "--size", str(o.size), "--levels", str(count),
                    "--roughness", ",".join("%.9f" % r for r in rough), "--pixel-type", "float", "--json", "-q"]
            if method == "exact":
                args.append("--exact")
            t = time.time()
            report = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
            ours[method] = (ktx2_levels(out), time.time() - t, report)
        order = ["nx", "px", "py", "ny", "pz", "nz"]  # our +X -X +Y -Y +Z -Z
        print("input %s, faces %d, cmgen %.2f s, libenvmap exact %.2f s, fast %.2f s" %
              (os.path.basename(o.input), o.size, cmgen_seconds, ours["exact"][1], ours["importance"][1]))
        print("level\tsize\troughness\tcmgen_vs_exact\tfast_vs_exact")
        for m in range(count):
            faces = [envmap.read_image(os.path.join(folder, "m%d_%s.exr" % (m, f)))[..., :3][:, ::-1] for f in order]
            theirs = np.stack(faces)
            exact = ours["exact"][0][m][..., :3]
            fast = ours["importance"][0][m][..., :3]
            print("%d\t%d\t%.3f\t%.4f\t%.4f" % (m, theirs.shape[1], rough[m], rel_rmse(theirs, exact), rel_rmse(fast, exact)))
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    sys.exit(main())
