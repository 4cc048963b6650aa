#!/usr/bin/env python3
"""Oracle 1: Blender's own BVH importer. Imports IN.bvh exactly as
shared/fixtures/blender/make_materials_bvh.py does for rig_walk.bvh (same options), and writes
every frame's joint (pose bone head) world positions, converted back to the file's own axes
(Y up), as {"fps": F, "frames": {"K": {JOINT: [x, y, z]}}}. End Sites have no bone in Blender,
so they are not listed.

Usage (a Python 3.11 with `pip install bpy==5.0.1`):
  /tmp/bpyenv/bin/python tests/bvh/blender_truth.py IN.bvh OUT.json [--digits N]
--digits: significant digits kept in the json (default 7; 0 keeps Python's full repr).
"""
import json
import sys

import bpy


def main():
    args = sys.argv[1:]
    digits = 7
    if "--digits" in args:
        i = args.index("--digits")
        digits = int(args[i + 1])
        del args[i:i + 2]
    path, out = args

    def r(v):
        return float("%.*g" % (digits, v)) if digits else v

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    bpy.ops.import_anim.bvh(filepath=path, use_fps_scale=False, update_scene_fps=True,
                            update_scene_duration=True, axis_forward="-Z", axis_up="Y")
    ob = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    n = None
    with open(path) as fh:  # universal newlines: CRLF files read the same
        for line in fh:
            w = line.split()
            if w and w[0].lower() == "frames:":
                n = int(w[1])
                break
    truth = {"fps": sc.render.fps / sc.render.fps_base, "frames": {}}
    for k in range(n):
        sc.frame_set(sc.frame_start + k)
        bpy.context.view_layer.update()
        fr = {}
        for bn in ob.pose.bones:
            p = ob.matrix_world @ bn.head  # Blender's Z up -> the file's Y up: (x, z, -y)
            fr[bn.name] = [r(p[0]), r(p[2]), r(-p[1])]
        truth["frames"][str(k)] = fr
    with open(out, "w") as fh:
        json.dump(truth, fh, separators=(",", ":"))
    print("wrote", out, n, "frames,", len(ob.pose.bones), "joints")


if __name__ == "__main__":
    main()
