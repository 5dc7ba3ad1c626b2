#!/usr/bin/env python3
"""Writes tests/data/repair/bowtie.gltf: what exporters leave behind — two
textured pyramids (closed, 5 vertices each) touching at one apex vertex (a
non-manifold fan), plus a face with a repeated vertex and a duplicate face;
TEXCOORD_0, NORMAL, COLOR_0, JOINTS_0, WEIGHTS_0 and one morph target, so a
--repair that splits the apex must copy every attribute. Made here (no
license needed: generated)."""
import base64, json, struct, sys

def pyramid(base_y, apex, flip):
    # Square base around (0, base_y, 0), apex shared.
    b = [(-1, base_y, -1), (1, base_y, -1), (1, base_y, 1), (-1, base_y, 1)]
    return b

pos = []
# apex (shared by both pyramids), then the two bases.
pos.append((0.0, 0.0, 0.0))
for y in (1.0, -1.0):
    pos += [(-1.0, y, -1.0), (1.0, y, -1.0), (1.0, y, 1.0), (-1.0, y, 1.0)]
tris = []
# Upper pyramid (base at y=1, apex below): outward orientation.
a, b0 = 0, 1
tris += [(b0, b0 + 1, b0 + 2), (b0, b0 + 2, b0 + 3)]  # base (facing +y)
for i in range(4):
    tris.append((a, b0 + (i + 1) % 4, b0 + i))
b1 = 5
tris += [(b1, b1 + 2, b1 + 1), (b1, b1 + 3, b1 + 2)]  # base (facing -y)
for i in range(4):
    tris.append((a, b1 + i, b1 + (i + 1) % 4))
tris.append((1, 1, 2))  # repeated vertex
tris.append(tris[0])    # duplicate face
n = len(pos)
uv = [((p[0] + 1) / 2, (p[2] + 1) / 2) for p in pos]
nor = [(0.0, 1.0 if p[1] > 0 else (-1.0 if p[1] < 0 else 0.0), 0.0) if p[1] != 0 else (1.0, 0.0, 0.0) for p in pos]
col = [(0.2 + 0.8 * (i % 2), 0.5, 1.0 - 0.1 * i, 1.0) for i in range(n)]
joints = [(i % 2, 0, 0, 0) for i in range(n)]
weights = [(1.0, 0.0, 0.0, 0.0) for _ in range(n)]
delta = [(0.0, 0.1 * p[1], 0.0) for p in pos]

buf = b""
views, accessors = [], []
def add(data, fmt, count, ctype, type_, target, minmax=None, normalized=False):
    global buf
    while len(buf) % 4:
        buf += b"\0"
    off = len(buf)
    for e in data:
        buf += struct.pack(fmt, *e)
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(buf) - off, "target": target})
    a = {"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": type_}
    if normalized:
        a["normalized"] = True
    if minmax:
        a["min"], a["max"] = minmax
    accessors.append(a)
    return len(accessors) - 1
mn = [min(p[i] for p in pos) for i in range(3)]
mx = [max(p[i] for p in pos) for i in range(3)]
P = add(pos, "<3f", n, 5126, "VEC3", 34962, (mn, mx))
N = add(nor, "<3f", n, 5126, "VEC3", 34962)
T = add(uv, "<2f", n, 5126, "VEC2", 34962)
C = add(col, "<4f", n, 5126, "VEC4", 34962)
J = add(joints, "<4B", n, 5121, "VEC4", 34962)
W = add(weights, "<4f", n, 5126, "VEC4", 34962)
dmn = [min(d[i] for d in delta) for i in range(3)]
dmx = [max(d[i] for d in delta) for i in range(3)]
D = add(delta, "<3f", n, 5126, "VEC3", 34962, (dmn, dmx))
I = add([t for t in tris], "<3H", len(tris) * 3, 5123, "SCALAR", 34963)
accessors[I]["count"] = len(tris) * 3
doc = {
    "asset": {"version": "2.0", "generator": "rtmesh tests/tools/make_repair_gltf.py"},
    "buffers": [{"byteLength": len(buf), "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
    "bufferViews": views,
    "accessors": accessors,
    "materials": [{"name": "tinted", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.6, 0.3, 1.0]}}],
    "meshes": [{"name": "bowtie", "weights": [0.0], "primitives": [{
        "attributes": {"POSITION": P, "NORMAL": N, "TEXCOORD_0": T, "COLOR_0": C, "JOINTS_0": J, "WEIGHTS_0": W},
        "targets": [{"POSITION": D}], "indices": I, "material": 0}]}],
    "skins": [{"joints": [1, 2]}],
    "nodes": [{"name": "bowtie", "mesh": 0, "skin": 0, "children": [1, 2]}, {"name": "j0"}, {"name": "j1", "translation": [0, 1, 0]}],
    "scenes": [{"nodes": [0]}],
    "scene": 0,
}
json.dump(doc, open(sys.argv[1], "w"), indent=1)
