#!/usr/bin/env python3
"""Writes the example animations in this folder (assets/*.json).

The examples are keyframe files like any other: open, edit and save them in
the window. This script is how they were made, where the motion comes from
numbers (a walk cycle's gait, a pendulum's swing, an orbit's timing): edit it
and run `python3 assets/examples.py` to write them all again.

Conventions of the file format: y is up, the endless floor lies under the
lowest mesh, every shape fills [-1, 1]^3 in its own space (so a scale is a
half-size), rotations are Euler degrees applied x, then y, then z.
"""

import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


# ---- building documents ----------------------------------------------------


def lambert(color, shininess=32.0, specular=0.3):
    return {"shader": "lambert", "params": {"color": color, "shininess": shininess, "specular": specular}}


def shader(name, **params):
    return {"shader": name, "params": params}


class Doc:
    """A hierarchy with rest transforms, and keyframes that name only what
    they change: every other node keeps its value from the keyframe before
    (or its rest transform), so each written keyframe holds every node."""

    def __init__(self, fps=30.0, length=None, camera=None, light=None, sky=None, **options):
        self.fps = fps
        self.length = length
        self.camera = camera
        self.light = light
        self.sky = sky
        self.options = options
        self.roots = []
        self.nodes = {}
        self.order = []
        self.keys = {}
        self.cameras = {}

    def add(self, name, parent=None, shape=None, look=None, t=(0, 0, 0), r=(0, 0, 0), s=(1, 1, 1)):
        assert name not in self.nodes, name
        node = {"name": name, "children": []}
        if shape is not None:
            node["mesh"] = {"shape": shape, **(look or lambert([0.8, 0.8, 0.8]))}
        self.nodes[name] = {"node": node, "rest": {"translation": list(t), "rotation_deg": list(r), "scale": list(s)}}
        self.order.append(name)
        if parent is None:
            self.roots.append(node)
        else:
            self.nodes[parent]["node"]["children"].append(node)
        return name

    def key(self, frame, camera=None, **changes):
        """Keys `changes` at `frame`: node=dict(t=..., r=..., s=...)."""
        key = self.keys.setdefault(frame, {})
        for name, c in changes.items():
            assert name in self.nodes, name
            entry = key.setdefault(name, {})
            for short, long in (("t", "translation"), ("r", "rotation_deg"), ("s", "scale")):
                if short in c:
                    entry[long] = [round(float(x), 4) for x in c[short]]
        if camera is not None:
            self.cameras[frame] = camera

    def write(self, name):
        current = {n: dict(v["rest"]) for n, v in self.nodes.items()}
        keyframes = []
        for frame in sorted(self.keys):
            for n, entry in self.keys[frame].items():
                current[n].update(entry)
            nodes = {}
            for n in self.order:
                t = {}
                rest = current[n]
                if rest["translation"] != [0, 0, 0]:
                    t["translation"] = rest["translation"]
                if rest["rotation_deg"] != [0, 0, 0]:
                    t["rotation_deg"] = rest["rotation_deg"]
                if rest["scale"] != [1, 1, 1]:
                    t["scale"] = rest["scale"]
                nodes[n] = t
            k = {"frame": frame}
            if self.cameras:
                k["camera"] = self.cameras[frame]
            k["nodes"] = nodes
            keyframes.append(k)
        if self.cameras:
            assert set(self.cameras) == set(self.keys), f"{name}: the camera is keyed in every keyframe"

        def strip(node):
            if not node["children"]:
                del node["children"]
            else:
                for c in node["children"]:
                    strip(c)
            return node

        doc = {"format": "inbetween-keyframes", "version": 1, "fps": self.fps}
        if self.length is not None:
            doc["length"] = self.length
        doc.update(self.options)
        for field in ("camera", "light", "sky"):
            v = getattr(self, field)
            if v is not None and not (field == "camera" and self.cameras):
                doc[field] = v
        doc["nodes"] = [strip(json.loads(json.dumps(r))) for r in self.roots]
        doc["keyframes"] = keyframes
        path = os.path.join(HERE, name)
        with open(path + ".tmp", "w") as f:
            f.write(compact(doc))
            f.write("\n")
        os.replace(path + ".tmp", path)
        print("wrote", path, f"({len(keyframes)} keyframes, {len(self.order)} nodes)")


def compact(doc):
    """JSON with one line per keyframe node and per mesh: readable, diffable."""
    text = json.dumps(doc, indent=2)
    out, buf, depth = [], [], 0
    # Collapse innermost objects and arrays onto one line.
    for line in text.split("\n"):
        out.append(line)
    joined = "\n".join(out)
    import re

    pattern = re.compile(r"[\[{]\n\s*([^\[\]{}]*?)\n\s*[\]}]", re.S)
    while True:
        new = pattern.sub(lambda m: m.group(0)[0] + " " + ", ".join(x.strip().rstrip(",") for x in m.group(1).split("\n")) + " " + m.group(0)[-1], joined)
        if new == joined:
            break
        joined = new
    return joined.replace("[ ", "[").replace(" ]", "]")


# ---- the robot arm (the demo) ----------------------------------------------

ORANGE = lambert([0.85, 0.36, 0.06], 24.0, 0.35)
STEEL = lambert([0.5, 0.53, 0.58], 64.0, 0.6)
DARK = lambert([0.09, 0.09, 0.1], 16.0, 0.25)


def robot_arm():
    d = Doc(
        fps=30.0,
        length=150,
        camera={"eye": [4.8, 2.75, 6.3], "target": [0.7, 1.5, 0.45], "fov_deg": 38.0},
        light={"position": [5.0, 9.0, 4.0], "intensity": 1.15},
        sky={"zenith": [0.1, 0.2, 0.42], "horizon": [0.5, 0.55, 0.62], "ground": [0.3, 0.28, 0.26]},
    )
    d.add("floor", None, "cylinder", shader("marble", base=[0.72, 0.7, 0.66], speed=0.05, vein=[0.22, 0.2, 0.19], scale=0.7, turbulence=3.0, sharpness=4.0), t=(0, 0.12, 0), s=(1.25, 0.12, 1.25))
    d.add("forge", None)
    d.add("crucible", "forge", "cylinder", DARK, t=(0, 0.35, 0), s=(0.55, 0.35, 0.55))
    d.add("melt", "forge", "cylinder", shader("lava", hot=[1.0, 0.42, 0.05], speed=0.25, crust=[0.07, 0.05, 0.05], scale=1.6, crust_amount=0.5, glow=2.2), t=(0, 0.71, 0), s=(0.47, 0.02, 0.47))
    d.add("robot", None, t=(0, 0.24, 0))
    d.add("base", "robot", "cylinder", STEEL, t=(0, 0.14, 0), s=(0.7, 0.14, 0.7))
    d.add("turntable", "robot", t=(0, 0.28, 0))
    d.add("turret", "turntable", "cylinder", ORANGE, t=(0, 0.2, 0), s=(0.45, 0.2, 0.45))
    d.add("shoulder", "turntable", t=(0, 0.52, 0))
    d.add("shoulder_ball", "shoulder", "sphere", STEEL, s=(0.27, 0.27, 0.27))
    d.add("upper_arm", "shoulder", "cube", ORANGE, t=(0, 0.8, 0), s=(0.15, 0.8, 0.15))
    d.add("elbow", "shoulder", t=(0, 1.6, 0))
    d.add("elbow_ball", "elbow", "sphere", STEEL, s=(0.19, 0.19, 0.19))
    d.add("forearm", "elbow", "cube", ORANGE, t=(0, 0.62, 0), s=(0.11, 0.62, 0.11))
    d.add("wrist", "elbow", t=(0, 1.24, 0))
    d.add("wrist_ball", "wrist", "sphere", STEEL, s=(0.13, 0.13, 0.13))
    d.add("handle", "wrist", "cylinder", DARK, t=(0, 0.2, 0), s=(0.07, 0.2, 0.07))
    d.add("cup", "wrist", "cone", STEEL, t=(0, 0.47, 0), r=(180, 0, 0), s=(0.17, 0.1, 0.17))
    # The flame's box is centred on the cup's mouth: rising toward the world's
    # up, the flame stays on the torch however the wrist turns it.
    d.add("torch", "wrist", "cube", shader("flame", color1=[1.0, 0.75, 0.3], speed=1.2, color2=[0.9, 0.2, 0.02], scale=1.1, turbulence=0.5, intensity=2.6, steps=24.0, world_up=1.0), t=(0, 0.58, 0), s=(0.7, 0.7, 0.7))
    forge_at = (1.75, 0, 1.15)
    aim = math.degrees(math.atan2(forge_at[0], forge_at[2]))
    d.key(0, forge={"t": forge_at})
    # (turn, shoulder, elbow, wrist) in degrees; uneven spacing, the last key
    # at frame 150 = length closes the loop onto frame 0.
    poses = [
        (0, (-25, -30, 95, 40)),
        (22, (aim - 8, 30, 62, 20)),
        (40, (aim, 52, 72, 38)),  # the torch down over the melt
        (52, (aim + 2, 54, 72, 36)),
        (78, (aim + 70, 22, 50, 30)),
        (104, (165, -12, 74, 40)),
        (128, (80, -32, 104, 44)),
        (150, (-25, -30, 95, 40)),
    ]
    for frame, (turn, shoulder, elbow, wrist) in poses:
        d.key(frame, turntable={"r": (0, turn, 0)}, shoulder={"r": (shoulder, 0, 0)}, elbow={"r": (elbow, 0, 0)}, wrist={"r": (wrist, 0, 0)})
    d.write("robot-arm.json")


# ---- pendulum chain, and its smooth twin -----------------------------------


def pendulum(smooth):
    d = Doc(
        fps=30.0,
        length=120,
        camera={"eye": [2.4, 2.7, 8.2], "target": [0.0, 1.9, 0.0], "fov_deg": 42.0},
        light={"position": [3.0, 8.0, 6.0]},
        sky={"zenith": [0.14, 0.18, 0.3], "horizon": [0.46, 0.48, 0.54], "ground": [0.26, 0.26, 0.27]},
        **({"tangents": "time-aware", "rotation": "squad"} if smooth else {"tangents": "time-aware"}),
    )
    d.add("stand", None)
    d.add("post_left", "stand", "cylinder", STEEL, t=(-2.7, 2.1, 0), s=(0.08, 2.1, 0.08))
    d.add("post_right", "stand", "cylinder", STEEL, t=(2.7, 2.1, 0), s=(0.08, 2.1, 0.08))
    d.add("beam", "stand", "cube", shader("marble", base=[0.3, 0.32, 0.35], speed=0.1, vein=[0.85, 0.85, 0.9], scale=0.8, turbulence=3.0, sharpness=4.0), t=(0, 4.25, 0), s=(2.9, 0.12, 0.16))
    parent = None
    top = d.add("pivot", None, t=(0, 4.1, 0))
    parent = top
    colors = [[0.85, 0.36, 0.06], [0.2, 0.45, 0.8], [0.85, 0.72, 0.15]]
    lengths = [1.2, 1.0, 0.8]
    for i, (color, length) in enumerate(zip(colors, lengths)):
        link = d.add(f"link{i}", parent, t=(0, 0, 0) if i == 0 else (0, -lengths[i - 1], 0))
        d.add(f"rod{i}", link, "cylinder", lambert([0.75, 0.72, 0.65], 80.0, 0.7), t=(0, -length / 2, 0), s=(0.035, length / 2, 0.035))
        d.add(f"knuckle{i}", link, "sphere", lambert(color, 48.0, 0.5), s=(0.11, 0.11, 0.11))
        parent = link
    d.add("bob", parent, "sphere", shader("lava", hot=[1.0, 0.5, 0.1], speed=0.3, crust=[0.1, 0.07, 0.06], scale=1.4, crust_amount=0.6, glow=1.8), t=(0, -lengths[-1], 0), s=(0.26, 0.26, 0.26))
    # A swing from one side to the other and back, each link lagging the one
    # above: keys at the turning points and in between, unevenly spaced.
    frames = [0, 14, 30, 46, 60, 74, 90, 106, 120]
    phase = [0.0, 0.55, 1.15]
    amp = [38, 30, 26]
    for f in frames:
        a = 2 * math.pi * f / 120
        ch = {}
        for i in range(3):
            ch[f"link{i}"] = {"r": (0, 0, amp[i] * math.cos(a - phase[i]) * (1 if i == 0 else 0.9))}
        d.key(f, **ch)
    d.write("pendulum-chain-smooth.json" if smooth else "pendulum-chain.json")


# ---- orbits -----------------------------------------------------------------


def orbits():
    d = Doc(
        fps=24.0,
        length=192,
        camera={"eye": [0.0, 9.0, 11.5], "target": [0.0, -0.3, 0.9], "fov_deg": 50.0},
        light={"position": [0.0, 0.0, 0.0], "color": [1.0, 0.9, 0.75], "intensity": 1.6},
        sky={"zenith": [0.005, 0.006, 0.015], "horizon": [0.02, 0.025, 0.05], "ground": [0.01, 0.01, 0.02], "floor": False},
        tangents="time-aware",
    )
    d.add("sun", None, "sphere", shader("plasma", color=[1.0, 0.55, 0.15], speed=0.6, core=[0.35, 0.08, 0.0], scale=1.2, thickness=0.12, rim=2.5), s=(1.1, 1.1, 1.1))
    d.add("planet_orbit", None)
    d.add("planet", "planet_orbit", "sphere", shader("clouds", sky=[0.12, 0.32, 0.75], speed=0.1, cloud=[1, 1, 1], scale=1.0, coverage=0.45, softness=0.25), t=(3.4, 0, 0), s=(0.45, 0.45, 0.45))
    d.add("moon_orbit", "planet_orbit", t=(3.4, 0, 0))
    d.add("moon", "moon_orbit", "sphere", shader("lava", hot=[1.0, 0.45, 0.05], speed=0.2, crust=[0.08, 0.06, 0.06], scale=1.2, crust_amount=0.75, glow=1.6), t=(0.95, 0, 0), s=(0.14, 0.14, 0.14))
    d.add("giant_orbit", None)
    d.add("giant", "giant_orbit", "sphere", shader("marble", base=[0.85, 0.7, 0.5], speed=0.15, vein=[0.5, 0.25, 0.1], scale=1.0, turbulence=1.5, sharpness=4.0), t=(5.6, 0, 0), s=(0.8, 0.8, 0.8))
    d.add("ring", "giant_orbit", "torus", lambert([0.8, 0.75, 0.6], 8.0, 0.1), t=(5.6, 0, 0), r=(24, 0, 10), s=(2.0, 0.12, 2.0))
    d.add("comet", None, "sphere", shader("fire", color1=[0.8, 0.95, 1.0], speed=1.2, color2=[0.1, 0.35, 0.9], scale=1.4, turbulence=0.7, crease=0.5, intensity=2.0, world_up=0.0), s=(0.24, 0.24, 0.24))
    # The planet goes round twice, the giant once, the moon twice more round
    # the planet: every body is back where it started at frame 192, which
    # closes the loop. (Slerp takes the short way, so no body turns half a
    # turn or more between two keys.)
    frames = [0, 6, 12, 20, 32, 52, 96, 140, 160, 172, 180, 186, 192]
    for f in frames:
        u = f / 192
        d.key(f, planet_orbit={"r": (0, -720 * u, 0)}, moon_orbit={"r": (0, -720 * u, 0)}, giant_orbit={"r": (0, -360 * u, 0)})
    # The comet: an ellipse with the sun at a focus, keyed where Kepler puts
    # it at these frames, so the keys crowd near the sun where it is fast.
    a, e = 4.4, 0.6
    for f in frames:
        mean = 2 * math.pi * f / 192
        E = mean
        for _ in range(30):
            E = E - (E - e * math.sin(E) - mean) / (1 - e * math.cos(E))
        x = a * (math.cos(E) - e)
        z = a * math.sqrt(1 - e * e) * math.sin(E)
        d.key(f, comet={"t": (x, 0.9 * z / 4.6, z), "r": (0, math.degrees(E), 0)})
    d.write("orbits.json")


# ---- shader gallery ----------------------------------------------------------


def gallery():
    d = Doc(
        fps=30.0,
        length=240,
        camera={"eye": [0.0, 3.5, 9.6], "target": [0.0, 2.05, 0.0], "fov_deg": 40.0},
        light={"position": [-4.0, 7.0, 7.0]},
        sky={"zenith": [0.08, 0.1, 0.16], "horizon": [0.3, 0.32, 0.36], "ground": [0.16, 0.16, 0.17]},
    )
    looks = [
        ("lambert", lambert([0.75, 0.75, 0.78], 32.0, 0.3)),
        ("fire", shader("fire", color1=[1.0, 0.85, 0.25], speed=0.6, color2=[0.75, 0.08, 0.0], scale=1.0, turbulence=0.6, crease=0.5, intensity=1.4, world_up=1.0)),
        ("clouds", shader("clouds", sky=[0.25, 0.5, 0.9], speed=0.08, cloud=[1, 1, 1], scale=1.0, coverage=0.5, softness=0.25)),
        ("marble", shader("marble", base=[0.93, 0.91, 0.86], speed=0.15, vein=[0.12, 0.16, 0.25], scale=1.0, turbulence=3.0, sharpness=4.0)),
        ("lava", shader("lava", hot=[1.0, 0.45, 0.05], speed=0.2, crust=[0.08, 0.06, 0.06], scale=1.2, crust_amount=0.55, glow=2.0)),
        ("plasma", shader("plasma", color=[0.35, 0.6, 1.0], speed=1.0, core=[0.05, 0.0, 0.15], scale=1.5, thickness=0.06, rim=1.5)),
    ]
    shapes = [("sphere", (0.62, 0.62, 0.62)), ("cube", (0.48, 0.48, 0.48)), ("torus", (0.7, 0.7, 0.7))]
    for i, (name, look) in enumerate(looks):
        x = (i - 2.5) * 1.75
        d.add(f"{name}_stand", None, t=(x, 0, 0))
        for j, (shape, s) in enumerate(shapes):
            d.add(f"{name}_{shape}", f"{name}_stand", shape, look, t=(0, 0.72 + j * 1.45, 0), s=s)
        d.add(f"{name}_plinth", f"{name}_stand", "cylinder", lambert([0.35, 0.35, 0.37], 16.0, 0.2), t=(0, 0.05, 0), s=(0.6, 0.05, 0.6))
    # The volumetric flame over a brazier, beside the solid fire.
    d.add("brazier", None, t=(0, 0, 2.4))
    d.add("bowl", "brazier", "cylinder", DARK, t=(0, 0.18, 0), s=(0.38, 0.18, 0.38))
    d.add("flame", "brazier", "cube", shader("flame", color1=[1.0, 0.75, 0.3], speed=1.0, color2=[0.9, 0.18, 0.02], scale=1.0, turbulence=0.5, intensity=3.0, steps=24.0, world_up=1.0), t=(0, 0.9, 0), s=(0.4, 0.6, 0.4))
    # Each shape turns once about its own axis over the loop.
    for f in [0, 50, 120, 170, 240]:
        ch = {}
        for name, _ in looks:
            for k, (shape, _) in enumerate(shapes):
                tilt = 25 if shape == "torus" else 0
                ch[f"{name}_{shape}"] = {"r": (tilt, 360 * f / 240 * (1 if k % 2 == 0 else -1), 0)}
        d.key(f, **ch)
    d.write("shader-gallery.json")


# ---- a walk cycle --------------------------------------------------------------


def walk_cycle():
    """A jointed figure walking round a circle: eight strides per loop, keys
    at each contact and passing position (7 and 8 frames apart)."""
    steps, per_step = 16, 15  # 16 steps of 15 frames: 240 frames, 8 s
    length = steps * per_step
    radius = 1.6
    d = Doc(
        fps=30.0,
        length=length,
        camera={"eye": [3.3, 1.9, 4.6], "target": [0.0, 0.75, 0.0], "fov_deg": 44.0},
        light={"position": [4.0, 8.0, 5.0], "intensity": 1.1},
        sky={"zenith": [0.18, 0.32, 0.6], "horizon": [0.62, 0.68, 0.74], "ground": [0.36, 0.38, 0.34]},
        tangents="time-aware",
    )
    skin = lambert([0.86, 0.62, 0.45], 24.0, 0.25)
    shirt = lambert([0.16, 0.42, 0.62], 16.0, 0.2)
    trousers = lambert([0.2, 0.2, 0.24], 16.0, 0.2)
    shoes = lambert([0.45, 0.2, 0.1], 40.0, 0.4)
    d.add("path", None)  # turns about the centre: the walker goes round
    d.add("walker", "path", t=(radius, 0, 0))
    hip_h = 0.98
    d.add("pelvis", "walker", t=(0, hip_h, 0))
    d.add("hips", "pelvis", "cube", trousers, s=(0.17, 0.09, 0.1))
    d.add("spine", "pelvis", t=(0, 0.08, 0))
    d.add("torso", "spine", "cube", shirt, t=(0, 0.3, 0), s=(0.19, 0.27, 0.11))
    d.add("neck", "spine", t=(0, 0.6, 0))
    d.add("head", "neck", "sphere", skin, t=(0, 0.15, 0), s=(0.12, 0.14, 0.12))
    for side, x in (("left", 0.1), ("right", -0.1)):
        d.add(f"{side}_hip", "pelvis", t=(x, -0.05, 0))
        d.add(f"{side}_thigh", f"{side}_hip", "cylinder", trousers, t=(0, -0.22, 0), s=(0.065, 0.22, 0.065))
        d.add(f"{side}_knee", f"{side}_hip", t=(0, -0.44, 0))
        d.add(f"{side}_shin", f"{side}_knee", "cylinder", trousers, t=(0, -0.21, 0), s=(0.052, 0.21, 0.052))
        d.add(f"{side}_ankle", f"{side}_knee", t=(0, -0.43, 0))
        d.add(f"{side}_foot", f"{side}_ankle", "cube", shoes, t=(0, -0.035, 0.05), s=(0.05, 0.035, 0.11))
        sx = x * 2.3
        d.add(f"{side}_shoulder", "spine", t=(sx, 0.53, 0))
        d.add(f"{side}_upper_arm", f"{side}_shoulder", "cylinder", shirt, t=(0, -0.14, 0), s=(0.045, 0.14, 0.045))
        d.add(f"{side}_elbow", f"{side}_shoulder", t=(0, -0.28, 0))
        d.add(f"{side}_forearm", f"{side}_elbow", "cylinder", skin, t=(0, -0.13, 0), s=(0.036, 0.13, 0.036))
        d.add(f"{side}_hand", f"{side}_elbow", "sphere", skin, t=(0, -0.28, 0), s=(0.045, 0.05, 0.045))

    # A step in two poses, the leading leg first. x-rotations: negative swings
    # a limb forward (+z, the way the walker faces).
    #            hip_lead knee_lead ankle_lead hip_trail knee_trail ankle_trail bob  arm swing
    contact = (-24, 4, 18, 18, 12, -16, -0.035, 20)
    passing = (2, 16, -4, -12, 58, 14, 0.025, 0)
    for s in range(steps):
        lead, trail = ("left", "right") if s % 2 == 0 else ("right", "left")
        for offset, pose in ((0, contact), (7, passing)):
            f = s * per_step + offset
            hl, kl, al, ht, kt, at, bob, arm = pose
            turn = -360.0 * f / length
            ch = {
                "path": {"r": (0, turn, 0)},
                "pelvis": {"t": (0, hip_h + bob, 0), "r": (0, 6 if lead == "left" else -6, 0)},
                "spine": {"r": (4, -9 if lead == "left" else 9, 0)},
                f"{lead}_hip": {"r": (hl, 0, 0)},
                f"{lead}_knee": {"r": (kl, 0, 0)},
                f"{lead}_ankle": {"r": (al, 0, 0)},
                f"{trail}_hip": {"r": (ht, 0, 0)},
                f"{trail}_knee": {"r": (kt, 0, 0)},
                f"{trail}_ankle": {"r": (at, 0, 0)},
                # the arms swing against the legs
                f"{lead}_shoulder": {"r": (arm, 0, 0)},
                f"{trail}_shoulder": {"r": (-arm, 0, 0)},
                f"{lead}_elbow": {"r": (-12 - arm * 0.4, 0, 0)},
                f"{trail}_elbow": {"r": (-12 - arm * 0.9, 0, 0)},
            }
            d.key(f, **ch)
    # The closing key: frame 240 is frame 0 a full turn on.
    first = {k: dict(v) for k, v in d.keys[0].items()}
    d.keys[length] = first
    d.keys[length]["path"] = {"rotation_deg": [0, -360.0, 0]}
    d.write("walk-cycle.json")


# ---- Newton's cradle ---------------------------------------------------------------


def newtons_cradle():
    """Five balls on strings. The end balls swing out and back in turn, with
    the timing of a pendulum: keys at the top of each swing, on the way down
    and at the strike, so the spacing follows the speed. Smooth rotations."""
    period = 48  # frames from one strike to the next
    length = 2 * period
    d = Doc(
        fps=30.0,
        length=length,
        camera={"eye": [2.2, 1.85, 3.6], "target": [0.0, 1.25, 0.0], "fov_deg": 38.0},
        light={"position": [2.5, 6.0, 4.0], "intensity": 1.2},
        sky={"zenith": [0.1, 0.1, 0.14], "horizon": [0.38, 0.36, 0.34], "ground": [0.22, 0.2, 0.19]},
        tangents="time-aware",
        rotation="squad",
    )
    wood = shader("marble", base=[0.36, 0.2, 0.1], speed=0.02, vein=[0.18, 0.09, 0.04], scale=2.2, turbulence=4.0, sharpness=2.0)
    chrome = lambert([0.78, 0.8, 0.84], 160.0, 1.0)
    d.add("frame", None)
    d.add("plinth", "frame", "cube", wood, t=(0, 0.08, 0), s=(1.1, 0.08, 0.55))
    for x in (-0.95, 0.95):
        for z in (-0.42, 0.42):
            d.add(f"post_{'l' if x < 0 else 'r'}{'b' if z < 0 else 'f'}", "frame", "cylinder", chrome, t=(x, 1.2, z), s=(0.025, 1.05, 0.025))
    for z in (-0.42, 0.42):
        d.add(f"rail_{'b' if z < 0 else 'f'}", "frame", "cylinder", chrome, t=(0, 2.25, z), r=(0, 0, 90), s=(0.025, 0.97, 0.025))
    r = 0.16
    string = 1.55
    for i in range(5):
        x = (i - 2) * 2 * r * 1.002
        d.add(f"hanger{i}", None, t=(x, 2.25, 0))
        # two strings in a V from the rails down to the ball
        for side, z in (("b", -0.42), ("f", 0.42)):
            ang = math.degrees(math.atan2(z, string))
            lenv = math.hypot(z, string)
            d.add(f"string{i}{side}", f"hanger{i}", "cylinder", lambert([0.9, 0.9, 0.9], 8.0, 0.1), t=(0, -string / 2, z / 2), r=(ang, 0, 0), s=(0.004, lenv / 2, 0.004))
        d.add(f"ball{i}", f"hanger{i}", "sphere", chrome, t=(0, -string, 0), s=(r, r, r))
    amp = 32.0
    # A pendulum's angle over its half swing: amp·sin(π t / T), keyed at the
    # strike, two points on the way and the top.
    def swing(u):  # u in [0, 1] over one out-and-back: 0 and 1 at the strike
        return amp * math.sin(math.pi * u)

    us = [0.0, 0.18, 0.36, 0.5, 0.64, 0.82]
    for half in range(2):
        ball = 4 if half == 0 else 0
        sign = 1 if half == 0 else -1  # ball 4 swings out to +x (about +z)
        # Keys one frame either side of each strike hold the resting balls
        # at exactly 0 at every frame: Catmull-Rom would carry them past it,
        # into their neighbours.
        frames = [round(half * period + u * period) for u in us]
        frames = sorted(set(frames + [half * period + 1, (half + 1) * period - 1]))
        for f in frames:
            u = (f - half * period) / period
            ch = {f"hanger{i}": {"r": (0, 0, 0)} for i in range(5)}
            ch[f"hanger{ball}"] = {"r": (0, 0, sign * swing(u))}
            d.key(f, **ch)
    first = {k: dict(v) for k, v in d.keys[0].items()}
    d.keys[length] = first
    d.write("newtons-cradle.json")


# ---- a crane, with an animated camera ------------------------------------------------


def crane():
    """A tower crane lifts a crate off a truck bed and sets it on a roof,
    then fetches it back; the camera circles and dollies in on the lift."""
    length = 300
    d = Doc(
        fps=30.0,
        length=length,
        light={"position": [9.0, 16.0, 8.0], "intensity": 1.2},
        sky={"zenith": [0.16, 0.32, 0.62], "horizon": [0.66, 0.7, 0.74], "ground": [0.42, 0.4, 0.36]},
        tangents="time-aware",
    )
    yellow = lambert([0.95, 0.7, 0.08], 24.0, 0.35)
    concrete = shader("marble", base=[0.62, 0.61, 0.58], speed=0.02, vein=[0.45, 0.44, 0.42], scale=1.8, turbulence=5.0, sharpness=1.5)
    d.add("pad", None, "cube", concrete, t=(0, 0.1, 0), s=(0.9, 0.1, 0.9))
    d.add("mast", None, "cube", yellow, t=(0, 3.6, 0), s=(0.28, 3.4, 0.28))
    d.add("slew", None, t=(0, 7.1, 0))
    d.add("cab", "slew", "cube", lambert([0.85, 0.85, 0.82], 32.0, 0.3), t=(0.45, -0.3, 0.0), s=(0.3, 0.25, 0.3))
    d.add("jib", "slew", "cube", yellow, t=(2.6, 0.2, 0), s=(4.2, 0.14, 0.16))
    d.add("counter_jib", "slew", "cube", yellow, t=(-2.0, 0.2, 0), s=(1.6, 0.12, 0.14))
    d.add("counterweight", "slew", "cube", lambert([0.4, 0.4, 0.42], 16.0, 0.2), t=(-3.1, -0.15, 0), s=(0.45, 0.35, 0.35))
    d.add("apex", "slew", "cone", yellow, t=(0, 1.0, 0), s=(0.2, 0.7, 0.2))
    d.add("trolley", "slew", t=(4.0, 0.0, 0))
    d.add("carriage", "trolley", "cube", lambert([0.3, 0.3, 0.32], 32.0, 0.4), s=(0.22, 0.08, 0.2))
    d.add("cable", "trolley", t=(0, -0.05, 0))
    d.add("rope", "cable", "cylinder", lambert([0.15, 0.15, 0.15], 8.0, 0.1), t=(0, -0.5, 0), s=(0.02, 0.5, 0.02))
    d.add("hook_block", "trolley", t=(0, -1.0, 0))
    d.add("hook", "hook_block", "cube", lambert([0.8, 0.2, 0.1], 32.0, 0.4), s=(0.12, 0.1, 0.12))
    d.add("crate", "hook_block", "cube", shader("marble", base=[0.6, 0.42, 0.22], speed=0.0, vein=[0.35, 0.22, 0.1], scale=3.0, turbulence=6.0, sharpness=1.5), t=(0, -0.45, 0), s=(0.35, 0.35, 0.35))
    d.add("house", None, t=(-1.5, 0, -4.8))
    d.add("walls", "house", "cube", lambert([0.75, 0.55, 0.45], 16.0, 0.15), t=(0, 1.5, 0), s=(1.6, 1.5, 1.3))
    d.add("roof", "house", "cube", lambert([0.3, 0.3, 0.34], 16.0, 0.2), t=(0, 3.05, 0), s=(1.7, 0.05, 1.4))
    d.add("truck", None, t=(4.6, 0, 1.6), r=(0, -20, 0))
    d.add("bed", "truck", "cube", lambert([0.25, 0.35, 0.6], 32.0, 0.4), t=(0, 0.75, 0), s=(0.9, 0.12, 1.6))
    d.add("truck_cab", "truck", "cube", lambert([0.25, 0.35, 0.6], 32.0, 0.4), t=(0, 1.1, 2.0), s=(0.85, 0.55, 0.45))
    for i, (x, z) in enumerate([(-0.75, -1.0), (0.75, -1.0), (-0.75, 1.6), (0.75, 1.6)]):
        d.add(f"wheel{i}", "truck", "cylinder", DARK, t=(x, 0.32, z), r=(0, 0, 90), s=(0.32, 0.12, 0.32))

    # Where the crate starts (on the truck bed) and ends (on the roof), in
    # the crane's terms: slew angle, trolley reach, hook drop below the jib.
    def target(p, top):
        ang = math.degrees(math.atan2(-p[2], p[0]))
        reach = math.hypot(p[0], p[2])
        drop = 7.1 - (top + 0.8)
        return ang, reach, drop

    on_truck = target((4.6, 0, 1.6), 0.87)
    on_roof = target((-1.5, 0, -4.8), 3.1)
    up = 2.4  # the drop when carried
    # (frame, slew, reach, drop, crate attached to the hook?)
    moves = [
        (0, on_truck[0], on_truck[1], on_truck[2]),
        (30, on_truck[0], on_truck[1], on_truck[2]),
        (70, on_truck[0], on_truck[1], up),
        (130, on_roof[0], on_roof[1], up),
        (150, on_roof[0], on_roof[1], on_roof[2]),
        (175, on_roof[0], on_roof[1], on_roof[2]),
        (210, on_roof[0], on_roof[1], up),
        (262, on_truck[0], on_truck[1], up),
        (285, on_truck[0], on_truck[1], on_truck[2]),
        (300, on_truck[0], on_truck[1], on_truck[2]),
    ]
    for f, ang, reach, drop in moves:
        d.key(
            f,
            slew={"r": (0, ang, 0)},
            trolley={"t": (reach, 0, 0)},
            cable={"s": (1, drop, 1)},
            hook_block={"t": (0, -drop, 0)},
            camera=camera_at(f, length),
        )
    d.write("crane.json")


def camera_at(f, length):
    """The crane's camera: half a turn round the site and back, closing in
    while the crate flies."""
    u = f / length
    ang = math.radians(35 + 150 * math.sin(math.pi * u))
    dist = 18.5 - 3.0 * math.sin(math.pi * u) ** 2
    eye = [round(dist * math.sin(ang), 3), round(5.5 - 1.5 * math.sin(math.pi * u), 3), round(dist * math.cos(ang), 3)]
    return {"eye": eye, "target": [0.6, 3.6, -1.0], "fov_deg": round(46.0 - 4.0 * math.sin(math.pi * u), 3)}


if __name__ == "__main__":
    robot_arm()
    pendulum(False)
    pendulum(True)
    orbits()
    gallery()
    walk_cycle()
    newtons_cradle()
    crane()
