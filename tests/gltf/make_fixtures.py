#!/usr/bin/env python3
"""Writes the glTF fixtures of tests/gltf_import.rs (committed; run again
only to change them): python3 tests/gltf/make_fixtures.py

Hand-made, not exported by inbetween: nested nodes with a matrix and TRS,
STEP / LINEAR / CUBICSPLINE samplers on uneven key times, two animations,
an embedded base64 buffer, an external .bin, a .glb, a skin, and one bad
file per error case. Uses only the standard library.
"""
import base64
import copy
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


class Buffer:
    """One binary buffer with a view and an accessor per array."""

    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def add(self, fmt, values, kind, component, target=None, minmax=False, count=None):
        while len(self.data) % 4:
            self.data.append(0)
        offset = len(self.data)
        flat = [x for v in values for x in (v if isinstance(v, (list, tuple)) else [v])]
        self.data += struct.pack("<%d%s" % (len(flat), fmt), *flat)
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(self.data) - offset}
        if target:
            view["target"] = target
        self.views.append(view)
        acc = {
            "bufferView": len(self.views) - 1,
            "componentType": component,
            "count": count if count is not None else len(values),
            "type": kind,
        }
        if minmax:
            width = len(values[0]) if isinstance(values[0], (list, tuple)) else 1
            cols = [[v[k] if width > 1 else v for v in values] for k in range(width)]
            acc["min"] = [min(c) for c in cols]
            acc["max"] = [max(c) for c in cols]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def floats(self, values, kind, **kw):
        return self.add("f", values, kind, 5126, **kw)


def box(buf, lo, hi):
    """A box from lo to hi: 24 vertices with face normals, 36 u16 indices.
    Returns (POSITION, NORMAL, indices) accessors."""
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0.0, 0.0, 0.0]
            n[axis] = float(sign)
            u, v = (axis + 1) % 3, (axis + 2) % 3
            if sign < 0:
                u, v = v, u
            base = len(pos)
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = hi[axis] if sign > 0 else lo[axis]
                p[u] = hi[u] if a else lo[u]
                p[v] = hi[v] if b else lo[v]
                pos.append(p)
                nrm.append(n)
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return (
        buf.floats(pos, "VEC3", target=34962, minmax=True),
        buf.floats(nrm, "VEC3", target=34962),
        buf.add("H", idx, "SCALAR", 5123, target=34963),
    )


def quat(axis, angle):
    s = math.sin(angle / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]


def finish(doc, buf, uri=None):
    while len(buf.data) % 4:
        buf.data.append(0)
    b = {"byteLength": len(buf.data)}
    if uri == "base64":
        b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bytes(buf.data)).decode()
    elif uri:
        b["uri"] = uri
    doc["buffers"] = [b]
    doc["bufferViews"] = buf.views
    doc["accessors"] = buf.accessors
    return doc


def write_json(name, doc):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


def write_glb(name, doc, bin_data):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_data = bytes(bin_data) + b"\0" * (-len(bin_data) % 4)
    total = 12 + 8 + len(js) + 8 + len(bin_data)
    out = struct.pack("<4sII", b"glTF", 2, total)
    out += struct.pack("<I4s", len(js), b"JSON") + js
    out += struct.pack("<I4s", len(bin_data), b"BIN\0") + bin_data
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(out)


ASSET = {"version": "2.0", "generator": "tests/gltf/make_fixtures.py"}
MATERIAL = {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}}


def mesh_doc(buf, lo=(0.0, -0.5, -0.5), hi=(2.0, 0.5, 0.5)):
    p, n, i = box(buf, lo, hi)
    return [{"name": "bar", "primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": 0}]}]


# ---- nested.gltf: hierarchy, matrix + TRS, two animations, base64 ---------
buf = Buffer()
meshes = mesh_doc(buf)
# "bob": LINEAR translation on uneven times (frames 0, 12, 48 at 24 fps),
# LINEAR rotation half a turn about y over 1 s.
t_bob = buf.floats([0.0, 0.5, 2.0], "SCALAR", minmax=True)
v_bob = buf.floats([[0, 0, 0], [0, 1, 0], [1, 1, -1]], "VEC3")
t_rot = buf.floats([0.0, 1.0], "SCALAR", minmax=True)
v_rot = buf.floats([quat((0, 1, 0), 0.0), quat((0, 1, 0), 3.0)], "VEC4")
# "spin": STEP scale, CUBICSPLINE translation with non-zero tangents, on
# times that are not all on frames (0.3 s at 24 fps is frame 7.2).
t_step = buf.floats([0.0, 0.3, 1.5], "SCALAR", minmax=True)
v_step = buf.floats([[1, 1, 1], [2, 2, 2], [0.5, 0.5, 0.5]], "VEC3")
t_cubic = buf.floats([0.0, 1.0, 3.0], "SCALAR", minmax=True)
v_cubic = buf.floats(
    [[0, 0, 0], [0, 0, 0], [1, 0, 0],
     [0.5, 0, 0], [2, 1, 0], [0, -1, 0],
     [-1, 0, 0], [0, 0, 3], [0, 0, 0]],
    "VEC3",
)
c = math.cos(0.5)
s = math.sin(0.5)
# rotation 0.5 rad about z, scale 2, translation (1, 2, 3); column-major
matrix = [2 * c, 2 * s, 0, 0, -2 * s, 2 * c, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1]
nested = {
    "asset": ASSET,
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [
        {"name": "root", "matrix": matrix, "children": [1, 3]},
        {"name": "arm", "translation": [0, 1, 0], "rotation": quat((1, 0, 0), 0.4), "scale": [1, 2, 1], "mesh": 0, "children": [2]},
        {"name": "arm", "translation": [2, 0, 0], "mesh": 0},
        {"camera": 0, "translation": [0, 0, 8]},
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "meshes": meshes,
    "materials": [MATERIAL],
    "animations": [
        {
            "name": "bob",
            "samplers": [
                {"input": t_bob, "output": v_bob, "interpolation": "LINEAR"},
                {"input": t_rot, "output": v_rot, "interpolation": "LINEAR"},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "translation"}},
                {"sampler": 1, "target": {"node": 2, "path": "rotation"}},
            ],
        },
        {
            "name": "spin",
            "samplers": [
                {"input": t_step, "output": v_step, "interpolation": "STEP"},
                {"input": t_cubic, "output": v_cubic, "interpolation": "CUBICSPLINE"},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 2, "path": "scale"}},
                {"sampler": 1, "target": {"node": 1, "path": "translation"}},
            ],
        },
    ],
}
write_json("nested.gltf", finish(nested, buf, "base64"))

# ---- external.gltf + external.bin -----------------------------------------
buf = Buffer()
ext = {
    "asset": ASSET,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "bar", "mesh": 0, "translation": [0, 0, -1]}],
    "meshes": mesh_doc(buf),
    "materials": [MATERIAL],
}
finish(ext, buf, "external.bin")
write_json("external.gltf", ext)
with open(os.path.join(HERE, "external.bin"), "wb") as f:
    f.write(bytes(buf.data))

# ---- box.glb: a binary file with an animation -----------------------------
buf = Buffer()
t = buf.floats([0.0, 1.0, 2.0], "SCALAR", minmax=True)
v = buf.floats([[0, 0, 0], [0, 2, 0], [0, 0, 0]], "VEC3")
glb = {
    "asset": ASSET,
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "hopper", "mesh": 0}],
    "meshes": mesh_doc(buf, (-1, -1, -1), (1, 1, 1)),
    "materials": [MATERIAL],
    "animations": [{"name": "hop", "samplers": [{"input": t, "output": v}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
}
finish(glb, buf)
write_glb("box.glb", glb, buf.data)

# ---- skin.gltf: a cube skinned to one bone --------------------------------
def skinned(joint_rows=None, weight_rows=None, weights=True, tip=False):
    """The skinned cube, with its JOINTS_0 and WEIGHTS_0 rows replaced; with
    `tip`, a second joint (a child of the bone) without an inverse bind
    matrix of its own."""
    buf = Buffer()
    p, n, i = box(buf, (-1, -1, -1), (1, 1, 1))
    joints = buf.add("B", joint_rows or [[0, 0, 0, 0]] * 24, "VEC4", 5121, target=34962)
    w = buf.floats(weight_rows or [[1, 0, 0, 0]] * 24, "VEC4", target=34962)
    ibm = buf.floats([[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]], "MAT4")
    attributes = {"POSITION": p, "NORMAL": n, "JOINTS_0": joints}
    if weights:
        attributes["WEIGHTS_0"] = w
    doc = {
        "asset": ASSET,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "skinned", "mesh": 0, "skin": 0}, {"name": "bone", "translation": [0, 1, 0]}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": i}]}],
        "skins": [{"joints": [1], "inverseBindMatrices": ibm}],
    }
    if tip:
        doc["nodes"][1]["children"] = [2]
        doc["nodes"].append({"name": "tip", "translation": [0, 1, 0]})
        doc["skins"][0]["joints"].append(2)
    return finish(doc, buf, "base64")


write_json("skin.gltf", skinned())

# ---- bad files: one per error ---------------------------------------------
BAD = os.path.join(HERE, "bad")
os.makedirs(BAD, exist_ok=True)


def bad(name, doc):
    with open(os.path.join(BAD, name), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


def simple(**changes):
    """external.gltf's scene with its buffer embedded, then `changes` applied."""
    buf = Buffer()
    doc = {
        "asset": ASSET,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "bar", "mesh": 0}],
        "meshes": mesh_doc(buf),
        "materials": [MATERIAL],
    }
    finish(doc, buf, "base64")
    for path, value in changes.items():
        target = doc
        keys = path.split("/")
        for k in keys[:-1]:
            target = target[int(k) if k.isdigit() else k]
        last = keys[-1]
        target[int(last) if last.isdigit() else last] = value
    return doc


with open(os.path.join(BAD, "syntax.gltf"), "w") as f:
    f.write('{\n  "asset": { "version": "2.0" },\n  "nodes": [ { "name": "a" }, ]\n}\n')
bad("missing-buffer.gltf", simple(**{"buffers/0/uri": "nowhere.bin"}))
bad("short-buffer.gltf", simple(**{"buffers/0/byteLength": 4096}))
bad("accessor-range.gltf", simple(**{"accessors/0/count": 40}))
bad("component-type.gltf", simple(**{"accessors/0/componentType": 5123}))
bad("normal-type.gltf", simple(**{"accessors/1/type": "VEC4"}))
bad("index-type.gltf", simple(**{"accessors/2/type": "VEC2"}))
bad("huge-count.gltf", simple(**{"accessors/2/count": 4000000000}))
bad("count-at-limit.gltf", simple(**{"accessors/2/count": 1 << 28}))
bad("position-count-at-limit.gltf", simple(**{"accessors/0/count": 1 << 28}))
buf = Buffer()
p = buf.floats([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "VEC3", target=34962, minmax=True)
i = buf.add("H", [0, 1, 5], "SCALAR", 5123, target=34963)
index_doc = {
    "asset": ASSET,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "tri", "mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": p}, "indices": i}]}],
}
bad("bad-index.gltf", finish(index_doc, buf, "base64"))
shear = [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
bad("shear-matrix.gltf", simple(**{"nodes/0/matrix": shear}))
# A zero scale on z (singular), a perspective row (projective), and an
# overflowing entry (not finite once read as f32).
flat = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]
bad("singular-matrix.gltf", simple(**{"nodes/0/matrix": flat}))
seen = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -1, 0, 0, 0, 1]
bad("projective-matrix.gltf", simple(**{"nodes/0/matrix": seen}))
huge = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e39, 0, 0, 1]
bad("infinite-matrix.gltf", simple(**{"nodes/0/matrix": huge}))
two = simple()
two["nodes"] = [{"name": "a", "children": [2]}, {"name": "b", "children": [2]}, {"name": "c"}]
two["scenes"] = [{"nodes": [0, 1]}]
bad("two-parents.gltf", two)
buf = Buffer()
times_doc = {
    "asset": ASSET,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "a"}],
    "animations": [{"samplers": [{"input": 0, "output": 1}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
}
buf.floats([0.0, 2.0, 1.0], "SCALAR", minmax=True)
buf.floats([[0, 0, 0], [1, 0, 0], [2, 0, 0]], "VEC3")
bad("decreasing-times.gltf", finish(times_doc, buf, "base64"))
# gltf-json 1.4.1's validation indexes accessors by POSITION unchecked (found by fuzzing).
bad("position-index.gltf", simple(**{"meshes/0/primitives/0/attributes/POSITION": 2147483648}))
bad("skin-no-weight.gltf", skinned(weight_rows=[[0, 0, 0, 0]] + [[1, 0, 0, 0]] * 23))
bad("skin-joint-index.gltf", skinned(joint_rows=[[3, 0, 0, 0]] * 24))
bad("skin-no-weights.gltf", skinned(weights=False))
bad("skin-inverse-binds.gltf", skinned(tip=True))
float_joints = skinned()
float_joints["accessors"][float_joints["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"]]["componentType"] = 5126
bad("skin-float-joints.gltf", float_joints)
with open(os.path.join(HERE, "box.glb"), "rb") as f:
    data = f.read()
with open(os.path.join(BAD, "truncated.glb"), "wb") as f:
    f.write(data[: len(data) // 2])

# ---- indices the gltf crate (1.4.1) follows with an unwrap -----------------
# Its validation checks most indices but never an animation channel's target
# (found by fuzzing: a target node past the end panicked in Target::node), nor
# an image's source, nor a camera's object: the importer's precheck says
# which element is broken.
def changed(doc, **changes):
    """A deep copy of `doc` (whose material simple() shares) with `changes`."""
    doc = copy.deepcopy(doc)
    for path, value in changes.items():
        target = doc
        keys = path.split("/")
        for k in keys[:-1]:
            target = target[int(k) if k.isdigit() else k]
        last = keys[-1]
        target[int(last) if last.isdigit() else last] = value
    return doc


def nested_with(**changes):
    return changed(json.load(open(os.path.join(HERE, "nested.gltf"))), **changes)


bad("channel-node.gltf", nested_with(**{"animations/1/channels/1/target/node": 57}))
bad("channel-sampler.gltf", nested_with(**{"animations/0/channels/1/sampler": 2}))
bad("channel-path.gltf", nested_with(**{"animations/0/channels/0/target/path": "color"}))
bad("child-node.gltf", nested_with(**{"nodes/1/children": [2, 4]}))
bad("scene-node.gltf", nested_with(**{"scenes/0/nodes": [0, 7]}))
bad("camera-object.gltf", nested_with(**{"cameras/0/type": "orthographic"}))
joint_node = skinned()
joint_node["skins"][0]["joints"] = [9]
bad("skin-joint-node.gltf", joint_node)
tex = changed(simple(), **{"materials/0/pbrMetallicRoughness/baseColorTexture": {"index": 0}})
tex["textures"] = [{"source": 1}]
tex["images"] = [{"uri": "checker.png"}]
bad("texture-source.gltf", tex)
bad("material-texture.gltf", changed(simple(), **{"materials/0/normalTexture": {"index": 3}}))
no_mime = changed(simple(), **{"materials/0/pbrMetallicRoughness/baseColorTexture": {"index": 0}})
no_mime["textures"] = [{"source": 0}]
no_mime["images"] = [{"bufferView": 0}]
bad("image-mime.gltf", no_mime)
no_source = copy.deepcopy(no_mime)
no_source["images"] = [{"name": "nothing"}]
bad("image-source.gltf", no_source)

# ---- imperfect/: images that are missing or do not decode ------------------
# The box with texture coordinates, a base-colour texture and a normal map;
# `good.gltf` has both images, the others break one: the file opens with a
# warning, and the material is drawn without that map.
IMPERFECT = os.path.join(HERE, "imperfect")
os.makedirs(IMPERFECT, exist_ok=True)


def png(width, height, pixel):
    """An RGB PNG whose pixel (x, y) is pixel(x, y), standard library only."""
    import zlib

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    rows = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


BASE_PNG = png(8, 8, lambda x, y: (230, 51, 26) if (x // 4 + y // 4) % 2 else (26, 77, 230))
# A normal map tilted towards +u on the left half.
NORMAL_PNG = png(8, 8, lambda x, y: (200, 128, 220) if x < 4 else (128, 128, 255))


def textured_box(base_uri="base.png", normal_image=None):
    """The box of `simple()` with TEXCOORD_0 (each face the whole image), a
    base-colour texture (images[0], at `base_uri`) and a normal map
    (images[1]: normal.png, or `normal_image` as it is)."""
    buf = Buffer()
    p, n, i = box(buf, (-1, -1, -1), (1, 1, 1))
    uv = buf.floats([[a, b] for _ in range(6) for a, b in ((0, 1), (1, 1), (1, 0), (0, 0))], "VEC2", target=34962)
    doc = {
        "asset": ASSET,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "box", "mesh": 0}],
        "meshes": [{"name": "box", "primitives": [{"attributes": {"POSITION": p, "NORMAL": n, "TEXCOORD_0": uv}, "indices": i, "material": 0}]}],
        "materials": [{
            "name": "painted",
            "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "baseColorTexture": {"index": 0}, "metallicFactor": 0},
            "normalTexture": {"index": 1, "scale": 0.5},
        }],
        "textures": [{"source": 0}, {"source": 1}],
        "images": [{"name": "base", "uri": base_uri}, normal_image or {"name": "normal", "uri": "normal.png"}],
    }
    return finish(doc, buf, "base64")


def write_to(folder, name, data):
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


write_to(IMPERFECT, "base.png", BASE_PNG)
write_to(IMPERFECT, "normal.png", NORMAL_PNG)
write_to(IMPERFECT, "truncated.png", BASE_PNG[: len(BASE_PNG) // 2])
for name, doc in [
    ("good.gltf", textured_box()),
    ("truncated-base.gltf", textured_box(base_uri="truncated.png")),
    ("missing-image.gltf", textured_box(base_uri="nowhere.png")),
]:
    with open(os.path.join(IMPERFECT, name), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
# The normal map's image in the buffer: bytes that are no image at all.
garbage = textured_box()
blob = bytearray(base64.b64decode(garbage["buffers"][0]["uri"].split(",", 1)[1]))
view = {"buffer": 0, "byteOffset": len(blob), "byteLength": 64}
blob += bytes((i * 37 + 11) % 256 for i in range(64))
garbage["bufferViews"].append(view)
garbage["images"][1] = {"name": "normal", "bufferView": len(garbage["bufferViews"]) - 1, "mimeType": "image/png"}
garbage["buffers"][0] = {"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}
with open(os.path.join(IMPERFECT, "garbage-normal.gltf"), "w") as f:
    json.dump(garbage, f, indent=1)
    f.write("\n")
