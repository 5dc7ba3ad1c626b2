#!/usr/bin/env python3
"""Generates the catalogue of bad inputs in tests/data/bad/ (issue 8, "Hardening").

Standard library only. Two modes:

  make_bad.py [DIR]                 writes every hand-made file (JSON, OBJ, .gltf,
                                    .glb, .bin) into DIR (default: this folder);
                                    the outputs are committed, rerun after edits.
  make_bad.py --derive ASSET DIR    corrupts a good baked asset (a .glb written by
                                    `rtmesh bake`, e.g. of samples/data/spot.obj)
                                    into DIR/baked_*.glb / .gltf; run by
                                    tests/tools/bad_inputs.sh at test time, since a
                                    baked spot is ~250 kB per copy.

CASES.tsv lists what each file is and which error it must give.
"""
import base64
import json
import math
import os
import struct
import sys

FLOAT, UINT, USHORT, UBYTE = 5126, 5125, 5123, 5121


# ---------------------------------------------------------------------------
# glTF building blocks

def grid(n=3):
    """An n x n vertex grid in z = 0 (a disk), counter-clockwise triangles."""
    pos = [(x / (n - 1), y / (n - 1), 0.0) for y in range(n) for x in range(n)]
    tris = []
    for y in range(n - 1):
        for x in range(n - 1):
            a, b, c, d = y * n + x, y * n + x + 1, (y + 1) * n + x + 1, (y + 1) * n + x
            tris += [(a, b, c), (a, c, d)]
    return pos, tris


def pad4(b, fill=b"\0"):
    return b + fill * (-len(b) % 4)


def mesh_doc(pos, tris, pos_bytes=None, idx_bytes=None, idx_component=UINT, pos_component=FLOAT,
             mode=None):
    """A one-primitive document and its binary buffer (positions, then indices)."""
    if pos_bytes is None:
        pos_bytes = b"".join(struct.pack("<3f", *p) for p in pos)
    if idx_bytes is None:
        fmt = {UINT: "<I", USHORT: "<H", UBYTE: "<B"}.get(idx_component, "<I")
        idx_bytes = b"".join(struct.pack(fmt, v) for t in tris for v in t)
    pos_bytes = pad4(pos_bytes)
    data = pos_bytes + pad4(idx_bytes)
    prim = {"attributes": {"POSITION": 0}, "indices": 1}
    if mode is not None:
        prim["mode"] = mode
    doc = {
        "asset": {"version": "2.0", "generator": "tests/data/bad/make_bad.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [prim]}],
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos_bytes), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos_bytes), "byteLength": len(idx_bytes), "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": pos_component, "count": len(pos), "type": "VEC3"},
            {"bufferView": 1, "componentType": idx_component, "count": 3 * len(tris), "type": "SCALAR"},
        ],
    }
    if pos_component == FLOAT and pos and all(math.isfinite(c) for p in pos for c in p):
        doc["accessors"][0]["min"] = [min(p[i] for p in pos) for i in range(3)]
        doc["accessors"][0]["max"] = [max(p[i] for p in pos) for i in range(3)]
    return doc, data


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


def gltf_text(doc, data, uri=None):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = uri if uri is not None else data_uri(data)
    return json.dumps(doc, indent=1).encode()


def glb_bytes(doc, data, json_len=None, bin_len=None, total=None, version=2):
    j = pad4(json.dumps(doc, separators=(",", ":")).encode(), b" ")
    b = pad4(data)
    body = struct.pack("<II", len(j) if json_len is None else json_len, 0x4E4F534A) + j
    body += struct.pack("<II", len(b) if bin_len is None else bin_len, 0x004E4942) + b
    return struct.pack("<4sII", b"glTF", version, 12 + len(body) if total is None else total) + body


# ---------------------------------------------------------------------------
# The hand-made catalogue

def hand_made(out):
    files = {}

    def put(name, content):
        files[name] = content if isinstance(content, bytes) else content.encode()

    # --- rtmesh regularize input (DESIGN.md: {"points": [[x,y],...], "triangles": [[i,j,k],...]})
    fan_pts = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.45]]
    fan_tris = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]

    def reg(pts, tris, **extra):
        d = {"points": pts, "triangles": tris}
        d.update(extra)
        return json.dumps(d)

    put("reg_good.json", reg(fan_pts, fan_tris))
    put("reg_truncated.json", reg(fan_pts, fan_tris)[:40])
    put("reg_empty.json", b"")
    put("reg_not_object.json", "[[0,0],[1,0],[0,1]]")
    put("reg_no_points.json", json.dumps({"triangles": fan_tris}))
    put("reg_point_arity.json", reg(fan_pts[:2] + [[1]] + fan_pts[3:], fan_tris))
    put("reg_point_string.json", reg(fan_pts[:1] + [["1", 0]] + fan_pts[2:], fan_tris))
    # JSON has no NaN: a NaN literal is malformed JSON; 1e999 parses as +inf.
    put("reg_nan.json", reg(fan_pts, fan_tris).replace("[0.5, 0.45]", "[NaN, 0.45]"))
    put("reg_inf.json", reg(fan_pts, fan_tris).replace("[0.5, 0.45]", "[1e999, 0.45]"))
    put("reg_index_range.json", reg(fan_pts, fan_tris[:3] + [[3, 0, 9]]))
    put("reg_index_negative.json", reg(fan_pts, fan_tris[:1] + [[1, -2, 4]] + fan_tris[2:]))
    put("reg_index_float.json", reg(fan_pts, fan_tris[:2] + [[2, 3.5, 4]] + fan_tris[3:]))
    put("reg_index_huge.json", reg(fan_pts, fan_tris[:3] + [[3, 0, 2 ** 40]]))
    put("reg_triangle_arity.json", reg(fan_pts, fan_tris[:3] + [[3, 0]]))
    # Zero area: points 0, 1, 4 collinear (4 moved onto the bottom side).
    put("reg_zero_area.json", reg(fan_pts[:4] + [[0.5, 0.0]], fan_tris))
    put("reg_duplicate.json", reg(fan_pts, fan_tris + [fan_tris[1]]))
    # Non-manifold edge (0,1): three triangles on it.
    put("reg_nonmanifold.json",
        reg([[0, 0], [1, 0], [0.5, 1], [0.5, -1], [0.5, 0.5]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    put("reg_unused_point.json", reg(fan_pts + [[0.2, 0.2]], fan_tris))
    # Points outside the hull the triangles cover: reflex boundary (an L shape).
    put("reg_not_convex.json",
        reg([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]))
    # The "mother of all examples": a triangulation that is not regular.
    put("reg_twisted.json", reg([[0, 0], [4, 0], [2, 4], [1, 1], [3, 1], [2, 3]],
                                [[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5], [3, 4, 5]]))
    # Finite but huge coordinates (overflow in any squared quantity).
    put("reg_huge_coords.json", reg([[x * 1e300, y * 1e300] for x, y in fan_pts], fan_tris))
    # 100000 nested arrays (recursive readers overflow their stack).
    put("reg_deep.json", '{"points": ' + "[" * 100000 + "]" * 100000 + ', "triangles": []}')

    # --- OBJ (rtmesh bake)
    pos, tris = grid(3)
    vlines = "".join("v %g %g %g\n" % p for p in pos)
    flines = "".join("f %d %d %d\n" % tuple(v + 1 for v in t) for t in tris)
    put("obj_good.obj", vlines + flines)
    put("obj_index_range.obj", vlines + flines + "f 1 2 10\n")
    put("obj_index_zero.obj", vlines + "f 0 1 2\n" + flines)
    put("obj_index_negative.obj", vlines + flines + "f -1 -2 -12\n")
    put("obj_malformed_face.obj", vlines + "f 1 x 3\n" + flines)
    put("obj_inf.obj", vlines.replace("v 1 1 0\n", "v 1 1e999 0\n") + flines)
    put("obj_nan.obj", vlines.replace("v 1 1 0\n", "v 1 nan 0\n") + flines)
    put("obj_empty.obj", "# nothing here\n")
    put("obj_duplicate.obj", vlines + flines + "f 1 2 5\n")
    put("obj_nonmanifold.obj", vlines + flines + "v 0.5 0.5 1\nf 1 5 10\n")
    # Three vertex ids at one position: welded, the face repeats a vertex.
    put("obj_zero_area.obj", vlines + "v 0 0 0\nv 0 0 0\n" + flines + "f 1 10 11\n")

    # --- glTF / GLB (rtmesh bake, info, verify)
    doc, data = mesh_doc(pos, tris)
    put("gltf_good.gltf", gltf_text(doc, data))
    put("glb_good.glb", glb_bytes(doc, data))
    put("gltf_malformed.gltf", gltf_text(doc, data)[:200])
    put("gltf_root_array.gltf", b"[" + gltf_text(doc, data) + b"]")
    glb = glb_bytes(doc, data)
    put("glb_truncated.glb", glb[: len(glb) - 40])
    put("glb_short.glb", glb[:16])
    put("glb_version1.glb", glb_bytes(doc, data, version=1))
    put("glb_json_chunk_long.glb", glb_bytes(doc, data, json_len=1 << 20))
    put("glb_bin_chunk_long.glb", glb_bytes(doc, data, bin_len=1 << 20))
    # Wrong component types.
    d2, b2 = mesh_doc(pos, tris, pos_bytes=bytes(3 * len(pos)), pos_component=UBYTE)
    put("gltf_position_ubyte.gltf", gltf_text(d2, b2))
    d2, b2 = mesh_doc(pos, tris, idx_bytes=b"".join(struct.pack("<f", v) for t in tris for v in t),
                      idx_component=FLOAT)
    put("gltf_indices_float.gltf", gltf_text(d2, b2))
    d2 = json.loads(json.dumps(doc))
    d2["accessors"][0]["type"] = "VEC2"
    put("gltf_position_vec2.gltf", gltf_text(d2, data))
    # Out-of-range index values and accessor references.
    bad_tris = tris[:-1] + [(2, 5, 99)]
    d2, b2 = mesh_doc(pos, bad_tris)
    put("gltf_index_range.gltf", gltf_text(d2, b2))
    put("glb_index_range.glb", glb_bytes(d2, b2))
    d2 = json.loads(json.dumps(doc))
    d2["meshes"][0]["primitives"][0]["indices"] = 7
    put("gltf_indices_ref.gltf", gltf_text(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 3
    put("gltf_position_ref.gltf", gltf_text(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["accessors"][1]["bufferView"] = 5
    put("gltf_view_ref.gltf", gltf_text(d2, data))
    # NaN / inf in binary buffers.
    nan_pos = list(pos)
    nan_pos[4] = (0.5, float("nan"), 0.0)
    d2, b2 = mesh_doc(nan_pos, tris)
    put("gltf_position_nan.gltf", gltf_text(d2, b2))
    inf_pos = list(pos)
    inf_pos[7] = (float("inf"), 1.0, 0.0)
    d2, b2 = mesh_doc(inf_pos, tris)
    put("glb_position_inf.glb", glb_bytes(d2, b2))
    # Zero-area (welded) and duplicate triangles, non-manifold edge.
    zpos = pos + [pos[0], pos[0]]
    d2, b2 = mesh_doc(zpos, tris + [(0, 9, 10)])
    put("gltf_zero_area.gltf", gltf_text(d2, b2))
    d2, b2 = mesh_doc(pos, tris + [tris[3]])
    put("glb_duplicate.glb", glb_bytes(d2, b2))
    d2, b2 = mesh_doc(pos + [(0.5, 0.5, 1.0)], tris + [(0, 4, 9)])
    put("gltf_nonmanifold.gltf", gltf_text(d2, b2))
    # Buffer URIs: outside the folder, absolute, other schemes.
    put("tri.bin", data)
    put("gltf_external_good.gltf", gltf_text(doc, data, uri="tri.bin"))
    put("gltf_uri_parent.gltf", gltf_text(doc, data, uri="../bad/tri.bin"))
    put("gltf_uri_parent_deep.gltf", gltf_text(doc, data, uri="../../../../../../../../etc/passwd"))
    put("gltf_uri_parent_encoded.gltf", gltf_text(doc, data, uri="sub/%2E%2E/%2e%2e/bad/tri.bin"))
    put("gltf_uri_absolute.gltf", gltf_text(doc, data, uri="/etc/passwd"))
    put("gltf_uri_http.gltf", gltf_text(doc, data, uri="http://example.com/tri.bin"))
    put("gltf_uri_file.gltf", gltf_text(doc, data, uri="file:///etc/passwd"))
    put("gltf_uri_missing.gltf", gltf_text(doc, data, uri="no_such.bin"))
    # Declared sizes beyond the data.
    d2 = json.loads(json.dumps(doc))
    d2["buffers"][0]["byteLength"] = len(data) + 1000
    put("gltf_buffer_beyond_file.gltf", gltf_text(d2, data, uri="tri.bin"))
    put("gltf_buffer_beyond_datauri.gltf", gltf_text(d2, data))
    put("glb_buffer_beyond_bin.glb", glb_bytes(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["buffers"][0]["byteLength"] = 1 << 40
    put("gltf_buffer_huge.gltf", gltf_text(d2, data, uri="tri.bin"))
    d2 = json.loads(json.dumps(doc))
    d2["accessors"][1]["count"] = 3 * len(tris) + 3
    put("gltf_count_beyond_view.gltf", gltf_text(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["accessors"][0]["byteOffset"] = 8
    put("glb_offset_beyond_view.glb", glb_bytes(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["bufferViews"][1]["byteLength"] += 400
    put("gltf_view_beyond_buffer.gltf", gltf_text(d2, data))
    # Nothing to bake, and extras nested deeper than any reader should recurse.
    d2, b2 = mesh_doc(pos, tris, mode=0)
    put("gltf_points_only.gltf", gltf_text(d2, b2))
    deep = gltf_text(doc, data).decode()
    deep = deep.replace('"scene": 0', '"extras": ' + "[" * 1000 + "]" * 1000 + ', "scene": 0', 1)
    put("gltf_deep_extras.gltf", deep)
    # A good glTF mesh that is not a baked asset (verify / lod / render need extras.rtmesh).
    put("gltf_not_baked.gltf", gltf_text(doc, data))
    # Node hierarchies glTF 2.0 forbids (3.5.2: disjoint strict trees), each
    # with the good mesh on a node: a cycle (nodes[0] <-> nodes[1]) and a node
    # with two parents (nodes[2] under nodes[0] and nodes[1]).
    d2 = json.loads(json.dumps(doc))
    d2["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    put("gltf_node_cycle.gltf", gltf_text(d2, data))
    d2 = json.loads(json.dumps(doc))
    d2["scenes"] = [{"nodes": [0, 1]}]
    d2["nodes"] = [{"children": [2]}, {"children": [2]}, {"mesh": 0}]
    put("gltf_node_two_parents.gltf", gltf_text(d2, data))

    os.makedirs(out, exist_ok=True)
    for name, content in sorted(files.items()):
        with open(os.path.join(out, name), "wb") as f:
            f.write(content)
    return sorted(files)


# ---------------------------------------------------------------------------
# Corruptions of a baked asset (extras.rtmesh)

def read_glb(path):
    with open(path, "rb") as f:
        b = f.read()
    magic, version, total = struct.unpack_from("<4sII", b, 0)
    assert magic == b"glTF" and version == 2 and total == len(b), path + ": not a GLB"
    jlen, jtype = struct.unpack_from("<II", b, 12)
    doc = json.loads(b[20:20 + jlen])
    blen, btype = struct.unpack_from("<II", b, 20 + jlen)
    assert jtype == 0x4E4F534A and btype == 0x004E4942
    return doc, bytearray(b[28 + jlen:28 + jlen + blen])


def derive(asset, out):
    doc, data = read_glb(asset)
    os.makedirs(out, exist_ok=True)
    prim = doc["meshes"][0]["primitives"][0]
    rt = prim["extras"]["rtmesh"]
    written = []

    def acc_bytes(index):
        """(offset into data, element size, count) of a tightly packed accessor."""
        a = doc["accessors"][index]
        v = doc["bufferViews"][a["bufferView"]]
        size = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[a["type"]] * 4
        return v.get("byteOffset", 0) + a.get("byteOffset", 0), size, a["count"]

    def emit(name, d, b, text=False):
        path = os.path.join(out, name)
        with open(path, "wb") as f:
            if text:
                d = json.loads(json.dumps(d))
                d["buffers"][0]["uri"] = data_uri(bytes(b))
                f.write(json.dumps(d).encode())
            else:
                f.write(glb_bytes(d, bytes(b)))
        written.append(name)

    def variant(fn):
        d = json.loads(json.dumps(doc))
        b = bytearray(data)
        fn(d, b, d["meshes"][0]["primitives"][0]["extras"]["rtmesh"])
        return d, b

    emit("baked_good.glb", doc, data)
    emit("baked_good.gltf", doc, data, text=True)
    emit("baked_version2.glb", *variant(lambda d, b, r: r.__setitem__("version", 2)))
    emit("baked_version2.gltf", *variant(lambda d, b, r: r.__setitem__("version", 2)), text=True)
    emit("baked_version_string.glb", *variant(lambda d, b, r: r.__setitem__("version", "1")))
    emit("baked_no_extras.glb", *variant(lambda d, b, r: d["meshes"][0]["primitives"][0].pop("extras")))
    emit("baked_uv_ref.glb", *variant(lambda d, b, r: r.__setitem__("chart_uv", len(d["accessors"]) + 5)))
    emit("baked_vertices_ref_negative.glb", *variant(lambda d, b, r: r.__setitem__("chart_vertices", -1)))

    def uv_nan(d, b, r):
        off, _, _ = acc_bytes(r["chart_uv"])
        struct.pack_into("<f", b, off + 8 * 5 + 4, float("nan"))
    emit("baked_uv_nan.glb", *variant(uv_nan))

    def weight_inf(d, b, r):
        off, _, n = acc_bytes(r["chart_weights"])
        struct.pack_into("<f", b, off + 4 * (n // 2), float("-inf"))
    emit("baked_weight_inf.glb", *variant(weight_inf))

    def uv_type(d, b, r):
        d["accessors"][r["chart_uv"]]["componentType"] = UINT
    emit("baked_uv_uint.glb", *variant(uv_type))

    def verts_float(d, b, r):
        d["accessors"][r["chart_vertices"]]["componentType"] = FLOAT
    emit("baked_vertices_float.glb", *variant(verts_float))

    def vert_range(d, b, r):
        off, _, n = acc_bytes(r["chart_vertices"])
        struct.pack_into("<I", b, off + 4 * (n - 1), 10 ** 9)
    emit("baked_vertex_range.glb", *variant(vert_range))

    def boundary_range(d, b, r):
        off, _, n = acc_bytes(r["boundary"])
        struct.pack_into("<I", b, off, 10 ** 6)
    emit("baked_boundary_range.glb", *variant(boundary_range))

    def face_chart_range(d, b, r):
        off, _, n = acc_bytes(r["face_chart"])
        struct.pack_into("<I", b, off + 4 * 10, r["chart_count"] + 3)
    emit("baked_face_chart_range.glb", *variant(face_chart_range))

    def count_beyond(d, b, r):
        d["accessors"][r["chart_weights"]]["count"] += 1000
    emit("baked_count_beyond_view.glb", *variant(count_beyond))

    def offsets_decreasing(d, b, r):
        off, _, n = acc_bytes(r["chart_vertex_offsets"])
        struct.pack_into("<I", b, off + 4, 0xFFFFFFF0)
    emit("baked_offsets_decreasing.glb", *variant(offsets_decreasing))

    def chart_count(d, b, r):
        r["chart_count"] = r["chart_count"] + 1
    emit("baked_chart_count.glb", *variant(chart_count))

    def lod_range(d, b, r):
        off, _, n = acc_bytes(r["lod_curvature"])
        struct.pack_into("<f", b, off + 4 * 3, 7.5)
    emit("baked_lod_key_range.glb", *variant(lod_range))

    def lod_error_negative(d, b, r):
        off, _, n = acc_bytes(r["lod_error"])
        struct.pack_into("<f", b, off + 4 * 5, -0.5)
    emit("baked_lod_error_negative.glb", *variant(lod_error_negative))

    def not_disk(d, b, r):
        # One face inside chart 0 (no vertex on its boundary) moves to chart 1:
        # chart 0 becomes an annulus (Euler characteristic 0).
        foff, _, nf = acc_bytes(r["face_chart"])
        ioff, _, ni = acc_bytes(prim["indices"])
        fc = struct.unpack_from("<%dI" % nf, b, foff)
        comp = doc["accessors"][prim["indices"]]["componentType"]
        fmt = {UINT: "I", USHORT: "H", UBYTE: "B"}[comp]
        idx = struct.unpack_from("<%d%s" % (ni, fmt), b, ioff)
        boff, _, _ = acc_bytes(r["boundary"])
        voff, _, _ = acc_bytes(r["chart_vertices"])
        ooff, _, _ = acc_bytes(r["chart_vertex_offsets"])
        bo_off, _, _ = acc_bytes(r["boundary_offsets"])
        v_end = struct.unpack_from("<I", b, ooff + 4)[0]
        b_end = struct.unpack_from("<I", b, bo_off + 4)[0]
        verts0 = struct.unpack_from("<%dI" % v_end, b, voff)
        bnd0 = {verts0[k] for k in struct.unpack_from("<%dI" % b_end, b, boff)}
        # Vertices near the boundary: any vertex sharing a face with a boundary vertex.
        near = set(bnd0)
        for f in range(nf):
            if fc[f] == 0 and set(idx[3 * f:3 * f + 3]) & bnd0:
                near |= set(idx[3 * f:3 * f + 3])
        for f in range(nf):
            if fc[f] == 0 and not set(idx[3 * f:3 * f + 3]) & near:
                struct.pack_into("<I", b, foff + 4 * f, 1)
                return
        raise SystemExit("derive: no interior face in chart 0")
    emit("baked_chart_not_disk.glb", *variant(not_disk))

    with open(os.path.join(out, "baked_good.glb"), "rb") as f:
        g = f.read()
    with open(os.path.join(out, "baked_truncated.glb"), "wb") as f:
        f.write(g[: len(g) // 2])
    written.append("baked_truncated.glb")
    return written


def main(argv):
    if len(argv) >= 2 and argv[1] == "--derive":
        if len(argv) != 4:
            raise SystemExit("usage: make_bad.py --derive ASSET.glb OUTDIR")
        for n in derive(argv[2], argv[3]):
            print(n)
        return 0
    out = argv[1] if len(argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    for n in hand_made(out):
        print(n)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
