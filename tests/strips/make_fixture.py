#!/usr/bin/env python3
"""Makes tests/strips/walker.glb with Blender's own glTF exporter (bpy 5.0.1, Python 3.11):
a character of two clips for the strip track's oracle (three.js's AnimationMixer, oracle.mjs).

An armature of four bones (a chain of three and a branch) skins a subdivided tube. Two
actions, each a closed loop (its last key equals its first), are stashed on the armature's
NLA tracks, so the exporter's default ACTIONS mode writes one glTF animation each:
  Walk: 24 frames; the chain swings about X and Z, the armature object travels and comes back;
  Wave: 36 frames; the branch waves about Y, the upper bone scales, the chain leans.
Rotations go past 90 degrees between the clips, so a blend that takes the long way round or
lerps quaternions without normalising shows.

Usage: python3 tests/strips/make_fixture.py tests/strips"""
import math, os, sys
import bpy

OUT = sys.argv[1]
os.makedirs(OUT, exist_ok=True)
bpy.ops.wm.read_factory_settings(use_empty=True)
sc = bpy.context.scene
sc.render.fps = 24
sc.frame_start, sc.frame_end = 0, 36

bpy.ops.mesh.primitive_cylinder_add(radius=0.25, depth=3, vertices=8, end_fill_type="NOTHING", location=(0, 0, 1.5))
tube = bpy.context.active_object
tube.name = "body"
bpy.ops.object.mode_set(mode="EDIT")
bpy.ops.mesh.subdivide(number_cuts=6)
bpy.ops.object.mode_set(mode="OBJECT")
bpy.ops.object.armature_add(location=(0, 0, 0))
rig = bpy.context.active_object
rig.name = "walker"
bpy.ops.object.mode_set(mode="EDIT")
eb = rig.data.edit_bones
b0 = eb[0]; b0.name = "hips"; b0.head, b0.tail = (0, 0, 0), (0, 0, 1)
b1 = eb.new("spine"); b1.head, b1.tail = (0, 0, 1), (0, 0, 2); b1.parent = b0; b1.use_connect = True
b2 = eb.new("neck"); b2.head, b2.tail = (0, 0, 2), (0, 0, 3); b2.parent = b1; b2.use_connect = True
b3 = eb.new("arm"); b3.head, b3.tail = (0, 0, 2), (0.8, 0, 2.6); b3.parent = b1
bpy.ops.object.mode_set(mode="OBJECT")
tube.select_set(True)
rig.select_set(True)
bpy.context.view_layer.objects.active = rig
bpy.ops.object.parent_set(type="ARMATURE_AUTO")
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="POSE")
for pb in rig.pose.bones:
    pb.rotation_mode = "XYZ"


def key_bone(name, frame, rot=None, scale=None):
    pb = rig.pose.bones[name]
    if rot is not None:
        pb.rotation_euler = [math.radians(a) for a in rot]
        pb.keyframe_insert("rotation_euler", frame=frame)
    if scale is not None:
        pb.scale = scale
        pb.keyframe_insert("scale", frame=frame)


def action(name, keys):
    """keys: (frame, hips, spine, neck, arm Euler degrees, neck scale, armature location)."""
    rig.animation_data_create()
    rig.animation_data.action = None
    for f, hips, spine, neck, arm, sc_neck, loc in keys:
        key_bone("hips", f, rot=hips)
        key_bone("spine", f, rot=spine)
        key_bone("neck", f, rot=neck, scale=sc_neck)
        key_bone("arm", f, rot=arm)
        rig.location = loc
        rig.keyframe_insert("location", frame=f)
    act = rig.animation_data.action
    act.name = name
    track = rig.animation_data.nla_tracks.new()
    track.name = name
    track.strips.new(name, 0, act)
    rig.animation_data.action = None
    return act


one = (1, 1, 1)
action("Walk", [
    (0, (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), one, (0, 0, 0)),
    (6, (25, 0, 10), (-15, 0, 20), (10, 0, 0), (0, 20, 0), one, (0.6, 0.1, 0.05)),
    (12, (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), one, (1.0, 0, 0)),
    (18, (-25, 0, -10), (15, 0, -20), (-10, 0, 0), (0, -20, 0), one, (0.6, -0.1, 0.05)),
    (24, (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), one, (0, 0, 0)),
])
action("Wave", [
    (0, (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), one, (0, 0, 0)),
    (9, (0, 0, 60), (30, 0, 0), (0, 40, 0), (0, -110, 40), (1, 1.3, 1), (0, 0, 0.3)),
    (18, (0, 0, 120), (10, 0, 0), (0, -40, 0), (0, 60, 80), (1, 0.8, 1), (0, 0, 0)),
    (27, (0, 0, 60), (30, 0, 0), (0, 40, 0), (0, -110, 40), (1, 1.3, 1), (0, 0, 0.3)),
    (36, (0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), one, (0, 0, 0)),
])
bpy.ops.object.mode_set(mode="OBJECT")
bpy.ops.export_scene.gltf(filepath=os.path.join(OUT, "walker.glb"), export_format="GLB",
                          export_animations=True, export_animation_mode="ACTIONS")
print("wrote", os.path.join(OUT, "walker.glb"))
