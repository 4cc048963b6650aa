#!/usr/bin/env python3
"""Compares the two oracles (NAME.blender.json, NAME.three.json) for each BVH here, and explains
their disagreement with a forward kinematics written here from the BVH text, under two readings
of a joint's position channels:
  replace: local position = the channels (OFFSET ignored when the joint has position channels)
  add:     local position = OFFSET + the channels
Rotation in both: the product of the axis rotations in channel order (R = R1 R2 R3, column
vectors), so "Zrotation Xrotation Yrotation" is Rz Rx Ry.
Prints a markdown table (README.md quotes it). Plain Python 3, no dependencies.
Usage: python3 tests/bvh/compare.py
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
FILES = [  # name, bvh, Blender's json (None: NAME.bvh, NAME.blender.json beside this file)
    ("rig_walk", None, None), ("cmu_style", None, None), ("truebones_style", None, None),
    ("six_channels", None, None),
]


def parse(path):
    tok = open(path).read().split()
    i = 0
    nodes = []

    def node(parent):
        nonlocal i
        kind = tok[i]; i += 1
        if kind.lower() == "end":
            i += 1; name = None
        else:
            name = tok[i]; i += 1
        assert tok[i] == "{"; i += 1
        n = {"name": name, "parent": parent, "offset": None, "channels": []}
        nodes.append(n)
        while True:
            t = tok[i]
            if t == "}":
                i += 1; return n
            if t == "OFFSET":
                n["offset"] = [float(v) for v in tok[i + 1:i + 4]]; i += 4
            elif t == "CHANNELS":
                c = int(tok[i + 1]); n["channels"] = tok[i + 2:i + 2 + c]; i += 2 + c
            else:
                node(n)

    assert tok[i] == "HIERARCHY"; i += 1
    node(None)
    assert tok[i] == "MOTION"; i += 1
    nf = int(tok[i + 1]); i += 5
    width = sum(len(n["channels"]) for n in nodes)
    frames = [[float(v) for v in tok[i + f * width:i + (f + 1) * width]] for f in range(nf)]
    return nodes, frames


def mul(A, B):
    return [[sum(A[r][k] * B[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def axis(ax, deg):
    a = math.radians(deg); c, s = math.cos(a), math.sin(a)
    return {"X": [[1, 0, 0], [0, c, -s], [0, s, c]], "Y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            "Z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[ax]


def fk(nodes, vals, mode):
    at, out, st = 0, {}, {}
    for n in nodes:
        R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        pos = list(n["offset"]) if mode == "add" or not any(c.endswith("position") for c in n["channels"]) \
            else [0.0, 0.0, 0.0]
        for c in n["channels"]:
            v = vals[at]; at += 1
            if c.endswith("position"):
                pos["XYZ".index(c[0])] += v
            else:
                R = mul(R, axis(c[0], v))
        if n["parent"] is not None:
            PR, Pp = st[id(n["parent"])]
            p = [Pp[d] + sum(PR[d][k] * pos[k] for k in range(3)) for d in range(3)]
            st[id(n)] = (mul(PR, R), p)
        else:
            st[id(n)] = (R, pos)
        if n["name"]:
            out[n["name"]] = st[id(n)][1]
    return out


def maxdist(A, B):
    """max over frames and joints of |A - B|, with where it happens."""
    best = (0.0, None, None)
    for k in A:
        for j in A[k]:
            d = math.dist(A[k][j], B[k][j])
            if d > best[0]:
                best = (d, k, j)
    return best


def main():
    rows = []
    for name, bvh, bl in FILES:
        bvh = bvh or os.path.join(HERE, name + ".bvh")
        bl = bl or os.path.join(HERE, name + ".blender.json")
        B = json.load(open(bl))["frames"]
        T = json.load(open(os.path.join(HERE, name + ".three.json")))["frames"]
        nodes, frames = parse(bvh)
        assert set(B) == set(T) == {str(k) for k in range(len(frames))}
        assert all(set(B[k]) == set(T[k]) for k in B), "joint names differ"
        rest = fk(nodes, [0.0] * len(frames[0]), "add")  # OFFSETs only
        size = max(math.dist(a, b) for a in rest.values() for b in rest.values())
        rep = {str(k): fk(nodes, f, "replace") for k, f in enumerate(frames)}
        add = {str(k): fk(nodes, f, "add") for k, f in enumerate(frames)}
        d, k, j = maxdist(B, T)
        rows.append((name, len(nodes) and len(B["0"]), len(frames), size, d, k, j,
                     maxdist(B, rep)[0], maxdist(T, add)[0], maxdist(B, add)[0], maxdist(T, rep)[0]))
    print("| file | joints | frames | size (rest) | max |Blender - three| | / size | where (frame, joint) "
          "| Blender vs replace-FK | three vs add-FK | Blender vs add-FK | three vs replace-FK |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, nj, nf, size, d, k, j, br, ta, ba, tr in rows:
        print(f"| {name} | {nj} | {nf} | {size:.4g} | {d:.4g} | {d / size:.3g} | {k}, {j} "
              f"| {br:.2g} | {ta:.2g} | {ba:.3g} | {tr:.3g} |")


if __name__ == "__main__":
    main()
