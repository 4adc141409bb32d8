#!/usr/bin/env python3
"""Writes the small test scenes in data/scenes/ (see data/scenes/README.md).

Pure Python (no numpy/PIL), deterministic: running it again gives byte-identical files.

  room/room.obj + room.mtl   a closed 4 x 3 x 4 room with coloured walls, an emissive
                             ceiling panel and two boxes (quads, no normals: computed flat)
  sphere/sphere.gltf + .bin  a UV sphere with a checker base-colour texture (checker.png),
                             a directional light (KHR_lights_punctual), a "probe" node and a
                             lat-long background (sky.hdr) named in the scene's extras
"""
import base64
import json
import math
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "scenes")


# ---------------------------------------------------------------------------- room (OBJ)
def box_quads(lo, hi, inward):
    """Six quads of an axis-aligned box, counter-clockwise seen from outside (or inside)."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    # outward CCW faces: name, corner indices
    faces = {
        "floor":   [0, 1, 5, 4],   # -Y
        "ceiling": [3, 7, 6, 2],   # +Y
        "back":    [0, 3, 2, 1],   # -Z
        "front":   [4, 5, 6, 7],   # +Z
        "left":    [0, 4, 7, 3],   # -X
        "right":   [1, 2, 6, 5],   # +X
    }
    out = {}
    for name, f in faces.items():
        out[name] = [v[i] for i in (reversed(f) if inward else f)]
    return out


def write_room(d):
    os.makedirs(d, exist_ok=True)
    mtl = """# Materials of room.obj: Kd = base colour (linear), Ke = emission (linear radiance)
newmtl white
Kd 0.75 0.75 0.75
Ke 0 0 0
newmtl red
Kd 0.75 0.1 0.1
Ke 0 0 0
newmtl green
Kd 0.1 0.75 0.1
Ke 0 0 0
newmtl blue
Kd 0.2 0.3 0.8
Ke 0 0 0
newmtl lamp
Kd 0 0 0
Ke 8 8 7
newmtl box
Kd 0.6 0.55 0.4
Ke 0 0 0
"""
    lines = ["# A closed room, 4 x 3 x 4, walls facing inwards; made by scripts/make_scenes.py",
             "mtllib room.mtl"]
    verts = []

    def quad(q):
        base = len(verts) + 1
        verts.extend(q)
        return "f %d %d %d %d" % (base, base + 1, base + 2, base + 3)

    body = []
    walls = box_quads((-2, 0, -2), (2, 3, 2), inward=True)
    colours = {"floor": "white", "ceiling": "white", "back": "blue", "front": "white", "left": "red", "right": "green"}
    for name in ["floor", "ceiling", "back", "front", "left", "right"]:
        body += ["o " + name, "usemtl " + colours[name], quad(walls[name])]
    # Emissive panel just below the ceiling, facing down.
    y = 2.99
    body += ["o lamp", "usemtl lamp", quad([(-0.5, y, -0.5), (0.5, y, -0.5), (0.5, y, 0.5), (-0.5, y, 0.5)])]
    for name, lo, hi in [("box1", (-1.4, 0, -1.2), (-0.4, 1.2, -0.2)), ("box2", (0.5, 0, 0.3), (1.3, 0.6, 1.1))]:
        body += ["o " + name, "usemtl box"]
        for q in box_quads(lo, hi, inward=False).values():
            body.append(quad(q))
    for p in verts:
        lines.append("v %g %g %g" % p)
    lines += body
    with open(os.path.join(d, "room.obj"), "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(d, "room.mtl"), "w", newline="\n") as f:
        f.write(mtl)


# ------------------------------------------------------------------- sphere (glTF + PNG + HDR)
def png_rgb8(width, height, pixel):
    raw = bytearray()
    for y in range(height):
        raw.append(0)
        for x in range(width):
            raw.extend(pixel(x, y))

    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b""))


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    e = math.frexp(m)[1]
    s = 256.0 / (2.0 ** e)
    return bytes((int(r * s), int(g * s), int(b * s), e + 128))


def hdr_latlong(width, height, radiance):
    """Radiance RGBE, flat (uncompressed) scanlines; lat-long: u -> phi, v -> theta from +Y."""
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (height, width))
    for y in range(height):
        for x in range(width):
            out += rgbe(*radiance(x, y))
    return bytes(out)


def sky(x, y, w, h):
    """A smooth sky over a darker ground, with a soft bright patch; only smooth terms, so
    that bilinear resampling stays close to it."""
    theta = math.pi * (y + 0.5) / h           # 0 at +Y (zenith)
    phi = 2 * math.pi * (x + 0.5) / w
    up = math.cos(theta)
    if up > 0:
        base = (0.35 + 0.5 * up, 0.5 + 0.5 * up, 0.9 + 0.4 * up)
    else:
        base = (0.25, 0.2, 0.15)
    glow = 1.5 * max(0.0, math.cos(phi - 1.0) * math.sin(theta)) ** 4
    return (base[0] + glow, base[1] + 0.8 * glow, base[2] + 0.5 * glow)


def write_sphere(d):
    os.makedirs(d, exist_ok=True)
    stacks, slices, radius = 16, 32, 1.0
    pos, nrm, uv, idx = [], [], [], []
    for i in range(stacks + 1):
        v = i / stacks
        th = math.pi * v
        for j in range(slices + 1):
            u = j / slices
            ph = 2 * math.pi * u
            n = (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))
            pos.append(tuple(radius * c for c in n))
            nrm.append(n)
            uv.append((u, v))
    for i in range(stacks):
        for j in range(slices):
            a = i * (slices + 1) + j
            b = a + slices + 1
            # counter-clockwise seen from outside
            if i != 0:
                idx += [a, b, a + 1]
            if i != stacks - 1:
                idx += [a + 1, b, b + 1]
    binary = bytearray()
    for p in pos:
        binary += struct.pack("<3f", *p)
    for n in nrm:
        binary += struct.pack("<3f", *n)
    for t in uv:
        binary += struct.pack("<2f", *t)
    ioff = len(binary)
    for k in idx:
        binary += struct.pack("<H", k)
    while len(binary) % 4:
        binary += b"\0"
    nv = len(pos)
    mins = [min(p[k] for p in pos) for k in range(3)]
    maxs = [max(p[k] for p in pos) for k in range(3)]
    gltf = {
        "asset": {"version": "2.0", "generator": "libenvmap scripts/make_scenes.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.9], "intensity": 3.0}]}},
        "scene": 0,
        "scenes": [{"name": "sphere", "nodes": [0, 1, 2], "extras": {"background": "sky.hdr"}}],
        "nodes": [
            {"name": "ball", "mesh": 0, "translation": [0.0, 1.0, 0.0]},
            # The light shines along its local -Z; rotated to point down and towards -Z.
            {"name": "sun", "rotation": [-0.3826834, 0.0, 0.0, 0.9238795],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "probe", "translation": [0.0, 1.0, 3.0]},
        ],
        "meshes": [{"name": "ball", "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{"name": "checker", "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "baseColorTexture": {"index": 0},
            "metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 33071}],
        "images": [{"uri": "checker.png"}],
        "buffers": [{"uri": "sphere.bin", "byteLength": len(binary)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * nv, "target": 34962},
            {"buffer": 0, "byteOffset": 12 * nv, "byteLength": 12 * nv, "target": 34962},
            {"buffer": 0, "byteOffset": 24 * nv, "byteLength": 8 * nv, "target": 34962},
            {"buffer": 0, "byteOffset": ioff, "byteLength": 2 * len(idx), "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": mins, "max": maxs},
            {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
        ],
    }
    with open(os.path.join(d, "sphere.gltf"), "w", newline="\n") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    with open(os.path.join(d, "sphere.bin"), "wb") as f:
        f.write(bytes(binary))

    def checker(x, y):
        on = ((x // 8) + (y // 8)) % 2 == 0
        return bytes((230, 200, 60)) if on else bytes((40, 90, 200))

    with open(os.path.join(d, "checker.png"), "wb") as f:
        f.write(png_rgb8(64, 32, checker))
    with open(os.path.join(d, "sky.hdr"), "wb") as f:
        f.write(hdr_latlong(64, 32, lambda x, y: sky(x, y, 64, 32)))


if __name__ == "__main__":
    write_room(os.path.join(ROOT, "room"))
    write_sphere(os.path.join(ROOT, "sphere"))
    print("wrote", ROOT)
