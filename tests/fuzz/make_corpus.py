#!/usr/bin/env python3
"""Regenerates the fuzz seed corpus in tests/fuzz/corpus/ (small files, committed).

    tests/fuzz/make_corpus.py BUILD/bin/envmap

Image seeds come from oiiotool (files without our tags) and the built `envmap` (files with
envmap:* tags and OpenEXR's envmap attribute); each gets the one selector byte that
harness.h's readEnvMapInput reads first. Layout and scene seeds are written directly.
"""
import base64
import json
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")
SRC = os.path.abspath(os.path.join(HERE, "..", ".."))


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def image_seeds(envmap):
    ext_sel = {".exr": 0, ".hdr": 1, ".png": 2, ".tif": 3, ".ktx2": 3, ".dds": 3}
    tmp = tempfile.mkdtemp()
    try:
        def add(name, path, option=0):
            ext = os.path.splitext(path)[1]
            with open(path, "rb") as f:
                put("read_envmap", name, bytes([ext_sel[ext] | (option << 2)]) + f.read())

        def oiio(name, geom, chans, ext, extra=(), option=0, fmt="half"):
            p = os.path.join(tmp, name + ext)
            subprocess.run(["oiiotool", "--pattern", "noise", geom, str(chans), *extra, "-d", fmt, "-o", p], check=True)
            add(name, p, option)

        # Without our tags: the layout comes from the aspect ratio (or the forced format).
        oiio("plain_latlong_exr", "8x4", 3, ".exr")
        oiio("plain_hcross_exr", "8x6", 4, ".exr", fmt="float")
        oiio("plain_vstrip_hdr", "2x12", 3, ".hdr", fmt="float")
        oiio("plain_sphere_png", "5x5", 2, ".png", fmt="uint8")
        oiio("plain_sidebyside_png16", "8x4", 3, ".png", option=3, fmt="uint16")
        oiio("plain_latlong_tif", "8x4", 1, ".tif", fmt="float")
        oiio("plain_exrcube_forced", "2x12", 3, ".exr", option=4)
        # With tags, written by envmap itself from a small source.
        src = os.path.join(tmp, "src.exr")
        subprocess.run(["oiiotool", "--pattern", "noise", "16x8", "3", "-d", "float", "-o", src], check=True)
        cases = [
            ("tagged_exrcube", ["--to", "cube", "--size", "2"], ".exr"),
            ("tagged_latlong_node", ["--to", "latlong", "--size", "8"], ".exr"),
            ("tagged_hcross_half", ["--to", "cube", "--size", "2", "--layout", "hcross", "--half"], ".exr"),
            ("tagged_paraboloid", ["--to", "paraboloid", "--size", "4"], ".png"),
            ("tagged_sphere", ["--to", "sphere", "--size", "6"], ".png"),
            ("tagged_vcross", ["--to", "cube", "--size", "2", "--layout", "vcross"], ".tif"),
            ("tagged_latlong_hdr", ["--to", "latlong", "--size", "8"], ".hdr"),
            # The texture containers, read by their magic numbers under the .tif selector.
            ("ktx2_cube_mips_half", ["--to", "cube", "--size", "4", "--mips"], ".ktx2"),
            ("ktx2_cube_e5b9g9r9", ["--to", "cube", "--size", "2", "--pixel-type", "e5b9g9r9"], ".ktx2"),
            ("dds_cube_mips_float", ["--to", "cube", "--size", "2", "--mips", "--pixel-type", "float"], ".dds"),
            ("dds_cube_b10g11r11", ["--to", "cube", "--size", "2", "--pixel-type", "b10g11r11"], ".dds"),
        ]
        for name, args, ext in cases:
            p = os.path.join(tmp, name + ext)
            subprocess.run([envmap, "convert", src, p, *args, "--quiet"], check=True)
            add(name, p)
    finally:
        shutil.rmtree(tmp)


def layout_seeds():
    # harness.h layoutInput: sel, raw width, raw height, w-1, h-1, channels-1, pixel floats.
    layouts = ["auto", "single", "sidebyside", "separate", "hcross", "vcross", "hstrip", "vstrip", "exr"]
    rng = random.Random(7)
    shapes = [
        ("cube", "hcross", 8, 6), ("cube", "vcross", 6, 8), ("cube", "hstrip", 12, 2), ("cube", "vstrip", 1, 6),
        ("cube", "exr", 2, 12), ("latlong", "single", 8, 4), ("latlong", "single", 2, 1), ("sphere", "single", 5, 5),
        ("paraboloid", "sidebyside", 8, 4), ("sphere", "single", 1, 1),
    ]
    formats = ["cube", "latlong", "sphere", "paraboloid"]
    for i, (f, l, w, h) in enumerate(shapes):
        c = 1 + i % 4
        sel = formats.index(f) | (layouts.index(l) << 2) | (64 if i % 3 == 0 else 0) | 128
        raw = struct.pack("<BiiBBB", sel, w * (i + 1), h * (i + 1), w - 1, h - 1, c - 1)
        px = [rng.uniform(-2, 2) for _ in range(w * h * c)]
        if i % 2:
            px[0] = float("nan")
        if i % 3 == 1:
            px[-1] = 1e30
        raw += struct.pack("<%df" % len(px), *px)
        raw += struct.pack("<9f", 0.0, 0.0, -1.0, 1e-30, 1.0, 1.0, -0.0, 0.3, -1.0)
        put("layout", "%s_%s_%dx%d" % (f, l, w, h), raw)
    put("layout", "huge_shape", struct.pack("<Bii", 0x80, 0x7FFFFFFF, 0x7FFFFFFF) + bytes(3))


def obj_seeds():
    with open(os.path.join(SRC, "data/scenes/room/room.obj"), "rb") as f:
        room = f.read().replace(b"mtllib room.mtl", b"mtllib m.mtl")
    with open(os.path.join(SRC, "data/scenes/room/room.mtl"), "rb") as f:
        mtl = f.read()
    sep = b"\n#--mtl--\n"
    put("scene_obj", "room", room + sep + mtl)
    quad = b"""mtllib m.mtl
o quad
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1e-30
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
vn 0 0 0
usemtl tex
s 1
f 1/1/1 2/2/1 3/3/2 4/1/1
s off
f -1 -2 -3
g second
f 1//1 3//2 5//1
"""
    put("scene_obj", "quad_smooth_negative", quad + sep + b"newmtl tex\nKd 1 0.5 0.25\nKe 0 0 0\nmap_Kd missing.png\n")
    put("scene_obj", "degenerate_nan", b"v 0 0 0\nv nan 0 0\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 1 3 4\nf 1 2 3 4 3\n")


def gltf_seeds():
    # One triangle strip with positions, normals, uvs and u16 indices in a data-URI buffer.
    pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0)
    nrm = struct.pack("<12f", *([0, 0, 1] * 4))
    uv = struct.pack("<8f", 0, 0, 1, 0, 0, 1, 1, 1)
    idx = struct.pack("<4H", 0, 1, 2, 3)
    buf = pos + nrm + uv + idx
    png = base64.b64decode(
        "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg==")

    def model(uri):
        return {
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0, 2], "extras": {"background": "sky.hdr"}}],
            "nodes": [
                {"name": "strip", "mesh": 0, "children": [1], "rotation": [0, 0, 0.7071068, 0.7071068]},
                {"name": "mirror", "mesh": 1, "scale": [-1, 1, 1], "translation": [0, 2, 0]},
                {"name": "sun", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1],
                 "extensions": {"KHR_lights_punctual": {"light": 0}}},
            ],
            "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "directional", "intensity": 2.0}, {"type": "point", "color": [1, 0, 0], "range": 3}]}},
            "meshes": [
                {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                 "material": 0, "mode": 5}]},
                {"primitives": [{"attributes": {"POSITION": 0}, "mode": 6, "material": 1}]},
            ],
            "materials": [
                {"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "baseColorTexture": {"index": 0}}},
                {"emissiveFactor": [1, 1, 1],
                 "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}},
            ],
            "textures": [{"source": 0, "sampler": 0}],
            "samplers": [{"wrapS": 33071, "wrapT": 33648}],
            "images": [{"uri": "data:image/png;base64," + base64.b64encode(png).decode()}],
            "buffers": [{"byteLength": len(buf), **({"uri": uri} if uri else {})}],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 48},
                {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                {"buffer": 0, "byteOffset": 96, "byteLength": 32},
                {"buffer": 0, "byteOffset": 128, "byteLength": 8},
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
                {"bufferView": 3, "componentType": 5123, "count": 4, "type": "SCALAR"},
            ],
        }

    uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    put("scene_gltf", "strip_fan_lights.gltf", json.dumps(model(uri), indent=1).encode())
    # The same as GLB: JSON chunk + BIN chunk, each padded to 4 bytes (glTF 2.0, section 4.4).
    js = json.dumps(model(None)).encode()
    js += b" " * (-len(js) % 4)
    binc = buf + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(binc), 0x004E4942) + binc
    put("scene_gltf", "strip_fan_lights.glb", b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)
    put("scene_gltf", "minimal.gltf", b'{"asset":{"version":"2.0"},"nodes":[{"children":[0]}]}')


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    shutil.rmtree(CORPUS, ignore_errors=True)
    image_seeds(os.path.abspath(sys.argv[1]))
    layout_seeds()
    obj_seeds()
    gltf_seeds()
    total = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(CORPUS) for f in fs)
    print("corpus: %d bytes in %s" % (total, CORPUS))


if __name__ == "__main__":
    main()
