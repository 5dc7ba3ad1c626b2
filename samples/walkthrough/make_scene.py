#!/usr/bin/env python3
"""The game-scale scene of issue 27: bakes 13 assets of tests/data/meshes (the
933k-vertex armadillo among them, made by tests/benchmarks/make_large_asset.sh;
the Fox, the milk truck and the barn lamp textured) and a ground, and writes a
scene file in the walkthrough's format (samples/walkthrough/scene.h) with
--instances placements over a ground of --ground metres (the mountain mesh,
scaled and flattened) and a camera path that passes near and far. Not
committed (the assets are about 250 MB); Python standard library only.

  usage: samples/walkthrough/make_scene.py BUILD_DIR OUT_DIR [--instances 500] [--ground 1000] [--seed 27]
  then:  BUILD_DIR/bin/scene_bench --scene OUT_DIR/scene.json --json

Assets already in OUT_DIR/assets are kept (delete them to bake again).
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MESHES = os.path.join(ROOT, "tests", "data", "meshes")

# (asset file, source, placements weight, radius range in metres)
ASSETS = [
    ("armadillo.glb", "armadillo.obj", 1.0, (1.0, 2.5)),
    ("bunny.glb", "bunny.obj", 1.0, (0.5, 1.5)),
    ("spot.glb", "spot.obj", 1.0, (0.8, 1.6)),
    ("blub.glb", "blub_lowres.obj", 1.0, (0.5, 1.2)),
    ("skull.glb", "skull_lowres.obj", 0.6, (0.5, 1.0)),
    ("hammer.glb", "hammer.obj", 0.6, (0.6, 1.2)),
    ("hand.glb", "hand_lowres.obj", 0.6, (0.6, 1.2)),
    ("plane.glb", "plane_holes.obj", 0.4, (3.0, 6.0)),
    ("torusknot.glb", "torusknot.gltf", 0.6, (1.0, 2.0)),
    ("fox.glb", "Fox.glb", 1.2, (0.6, 1.2)),
    ("truck.glb", "CesiumMilkTruck.glb", 1.0, (2.5, 3.5)),
    ("lamp.glb", "AnisotropyBarnLamp/AnisotropyBarnLamp.gltf", 1.0, (0.8, 1.5)),
]
LARGE = ("armadillo_933k.glb", 6, (6.0, 9.0))  # the hero statues: few placements, large
GROUND = ("ground.glb", "mountain.obj")


def bake(rtmesh, src, out):
    if os.path.exists(out):
        return
    print("make_scene: baking %s -> %s" % (src, out), file=sys.stderr, flush=True)
    subprocess.run([rtmesh, "bake", src, "-o", out], check=True, stdout=subprocess.DEVNULL)


def obj_positions(path):
    out = []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                a = line.split()
                out.append((float(a[1]), float(a[2]), float(a[3])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build")
    ap.add_argument("out")
    ap.add_argument("--instances", type=int, default=500)
    ap.add_argument("--ground", type=float, default=1000.0, help="ground side, metres")
    ap.add_argument("--seed", type=int, default=27)
    a = ap.parse_args()
    rtmesh = os.path.join(a.build, "bin", "rtmesh")
    if not os.access(rtmesh, os.X_OK):
        sys.exit("make_scene: %s: not built (./run.sh build)" % rtmesh)
    assets = os.path.join(a.out, "assets")
    os.makedirs(assets, exist_ok=True)
    for name, src, _, _ in ASSETS:
        bake(rtmesh, os.path.join(MESHES, src), os.path.join(assets, name))
    bake(rtmesh, os.path.join(MESHES, GROUND[1]), os.path.join(assets, GROUND[0]))
    large = os.path.join(assets, LARGE[0])
    if not os.path.exists(large):
        print("make_scene: the 933k-vertex asset (about a minute)", file=sys.stderr, flush=True)
        subprocess.run([os.path.join(ROOT, "tests", "benchmarks", "make_large_asset.sh"), rtmesh, large], check=True,
                       stdout=subprocess.DEVNULL)

    # The ground: the mountain's bounding sphere (box centre, as the
    # walkthrough places objects) scaled so that its box spans the ground,
    # flattened to gentle hills; a height grid to stand objects on.
    pos = obj_positions(os.path.join(MESHES, GROUND[1]))
    lo = [min(p[k] for p in pos) for k in range(3)]
    hi = [max(p[k] for p in pos) for k in range(3)]
    c = [(lo[k] + hi[k]) / 2 for k in range(3)]
    r = max(math.dist(p, c) for p in pos)
    side = max(hi[0] - lo[0], hi[2] - lo[2])
    scale = a.ground / side
    squash = 0.02
    half = a.ground / 2
    ground = {"asset": GROUND[0], "position": [0, 0, 0], "radius": r * scale, "squash_y": squash, "yaw_degrees": 0}
    cell = 10.0
    n = int(a.ground / cell) + 3
    height = [[-1e9] * n for _ in range(n)]
    for p in pos:
        x, y, z = ((p[0] - c[0]) * scale, (p[1] - c[1]) * scale * squash, (p[2] - c[2]) * scale)
        i, j = int((x + half) / cell) + 1, int((z + half) / cell) + 1
        if 0 <= i < n and 0 <= j < n:
            height[i][j] = max(height[i][j], y)

    def ground_at(x, z):
        i, j = int((x + half) / cell) + 1, int((z + half) / cell) + 1
        best = -1e9
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if 0 <= i + di < n and 0 <= j + dj < n:
                    best = max(best, height[i + di][j + dj])
        return best if best > -1e8 else 0.0

    # The camera path: keyframes across the ground, low (3 m) past the hero
    # statues and through clusters, high at the start and the end (far views).
    keys = [(-0.42, 40.0, -0.42), (-0.30, 3.0, -0.25), (-0.12, 3.0, -0.18), (0.02, 3.0, -0.02), (0.15, 3.0, 0.10),
            (0.28, 3.0, 0.05), (0.35, 3.0, 0.22), (0.25, 3.0, 0.36), (0.05, 8.0, 0.40), (-0.30, 60.0, 0.30)]
    eye = [(kx * a.ground, ground_at(kx * a.ground, kz * a.ground) + ky, kz * a.ground) for kx, ky, kz in keys]
    look = []
    for k in range(len(eye)):
        nxt = eye[min(k + 1, len(eye) - 1)] if k + 1 < len(eye) else (0.0, ground_at(0, 0), 0.0)
        d = [nxt[0] - eye[k][0], 0.0, nxt[2] - eye[k][2]]
        ln = math.hypot(d[0], d[2]) or 1.0
        look.append([eye[k][0] + 20 * d[0] / ln, ground_at(eye[k][0], eye[k][2]) + 1.0 + (eye[k][1] - ground_at(eye[k][0], eye[k][2])) * 0.5,
                     eye[k][2] + 20 * d[2] / ln])

    rng = random.Random(a.seed)
    objects = [ground]

    def put(asset, x, z, radius):
        y = ground_at(x, z) + 0.8 * radius
        objects.append({"asset": asset, "position": [round(x, 3), round(y, 3), round(z, 3)], "radius": round(radius, 3),
                        "yaw_degrees": round(rng.uniform(0, 360), 1), "lod": "screen"})

    # Hero statues beside the low part of the path (10-25 m off it).
    for k in range(LARGE[1]):
        e = eye[1 + k % (len(eye) - 3)]
        ang = rng.uniform(0, 2 * math.pi)
        d = rng.uniform(10, 25)
        put(LARGE[0], e[0] + d * math.cos(ang), e[2] + d * math.sin(ang), rng.uniform(*LARGE[2]))
    # The rest: half in clusters around the path keys, half anywhere.
    weights = [w for _, _, w, _ in ASSETS]
    count = a.instances - len(objects) + 1
    for k in range(max(0, count)):
        name, _, _, radii = rng.choices(ASSETS, weights)[0]
        if k % 2 == 0:
            e = eye[rng.randrange(1, len(eye) - 1)]
            ang, d = rng.uniform(0, 2 * math.pi), rng.uniform(4, 60)
            x, z = e[0] + d * math.cos(ang), e[2] + d * math.sin(ang)
        else:
            x, z = rng.uniform(-0.45, 0.45) * a.ground, rng.uniform(-0.45, 0.45) * a.ground
        put(name, x, z, rng.uniform(*radii))

    scene = {
        "comment": "Issue 27's scene, written by samples/walkthrough/make_scene.py (seed %d): %d placements of %d assets "
                   "and a %g m ground. Asset paths are relative to the scene's folder." % (
                       a.seed, len(objects) - 1, len(ASSETS) + 1, a.ground),
        "objects": [dict(o, asset="assets/" + o["asset"]) for o in objects],
        "camera": {"fov_degrees": 50, "pixel_error": 1.0,
                   "path": [{"eye": [round(v, 3) for v in e], "look": [round(v, 3) for v in l]} for e, l in zip(eye, look)]},
    }
    with open(os.path.join(a.out, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
    print("make_scene: wrote %s (%d placements, %d assets + ground)" % (
        os.path.join(a.out, "scene.json"), len(objects) - 1, len(ASSETS) + 1), file=sys.stderr)


if __name__ == "__main__":
    main()
