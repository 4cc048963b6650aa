#!/usr/bin/env python3
"""Writes the BVH test fixtures beside this file (see README.md here):

  cmu_style.bvh        CMU mocap convention (31 joints, ZYX everywhere, root OFFSET 0, 120 frames)
  truebones_style.bvh  Truebones-like (19 joints, root OFFSET 0 90 0, channel order varying per
                       joint, tabs and spaces mixed, CRLF line endings, 60 frames)
  six_channels.bvh     6 channels on every joint, non-root position channels animating around
                       their OFFSET (6 joints, 30 frames)

Plain Python 3, no dependencies, deterministic (values printed with %.6f).
Usage: python3 tests/bvh/make_fixtures.py [OUTDIR]   (OUTDIR defaults to this file's folder)
"""
import math
import os
import sys

ZYX = ("Zrotation", "Yrotation", "Xrotation")
POS = ("Xposition", "Yposition", "Zposition")


class Joint:
    def __init__(self, name, offset, channels, children=(), end=None):
        self.name, self.offset, self.channels = name, offset, tuple(channels)
        self.children, self.end = list(children), end  # end: End Site offset or None


def walk(j):
    yield j
    for c in j.children:
        yield from walk(c)


def write_bvh(path, root, frames, frame_time, indent, eol="\n"):
    """frames: list of {joint name: {channel name: value}}; indent(depth) -> str."""
    out = ["HIERARCHY"]

    def num(v):
        s = "%.6f" % v
        return "0.000000" if s == "-0.000000" else s

    def node(j, depth, kind):
        pad = indent(depth)
        out.append(f"{pad}{kind} {j.name}")
        out.append(f"{pad}{{")
        out.append(f"{indent(depth + 1)}OFFSET {' '.join(num(v) for v in j.offset)}")
        out.append(f"{indent(depth + 1)}CHANNELS {len(j.channels)} {' '.join(j.channels)}")
        for c in j.children:
            node(c, depth + 1, "JOINT")
        if j.end is not None:
            out.append(f"{indent(depth + 1)}End Site")
            out.append(f"{indent(depth + 1)}{{")
            out.append(f"{indent(depth + 2)}OFFSET {' '.join(num(v) for v in j.end)}")
            out.append(f"{indent(depth + 1)}}}")
        out.append(f"{pad}}}")

    node(root, 0, "ROOT")
    out.append("MOTION")
    out.append(f"Frames: {len(frames)}")
    out.append(f"Frame Time: {frame_time:.6f}")
    order = list(walk(root))
    for f in frames:
        out.append(" ".join(num(f[j.name][c]) for j in order for c in j.channels))
    with open(path, "w", newline="") as fh:
        fh.write(eol.join(out) + eol)


def sine(amp, hz, phase, t, centre=0.0):
    return centre + amp * math.sin(2 * math.pi * hz * t + phase)


def wrap180(a):
    """Into [-180, 180), as mocap exporters write angles."""
    return (a + 180.0) % 360.0 - 180.0


def generic(i, c):
    """Deterministic (amplitude deg, frequency Hz, phase rad) for joint i, rotation channel c."""
    amp = 8.0 + (37 * i + 23 * c) % 53      # 8 .. 60 degrees
    hz = 0.5 + ((7 * i + 3 * c) % 5) * 0.5  # 0.5 .. 2.5 Hz
    phase = 0.9 * i + 1.7 * c
    return amp, hz, phase


# ---------------------------------------------------------------------------------------------
# a. CMU style
# ---------------------------------------------------------------------------------------------
def cmu_skeleton():
    J = lambda name, off, kids=(), end=None: Joint(name, off, ZYX, kids, end)

    def leg(s, h, x):  # s: side sign (+1 left), h: "L"/"R", x: "Left"/"Right"
        return J(f"{h}HipJoint", (0.0, 0.0, 0.0), [
            J(f"{x}UpLeg", (s * 1.36, -1.79, 0.84), [
                J(f"{x}Leg", (s * 2.45, -6.73, 0.0), [
                    J(f"{x}Foot", (s * 2.56, -7.04, 0.0), [
                        J(f"{x}ToeBase", (s * 0.16, -0.43, 2.32), end=(0.0, -0.02, 1.19)),
                    ]),
                ]),
            ]),
        ])

    def arm(s, h, x):
        return J(f"{x}Shoulder", (0.0, 0.0, 0.0), [
            J(f"{x}Arm", (s * 3.36, 1.20, -0.31), [
                J(f"{x}ForeArm", (s * 4.98, 0.0, 0.0), [
                    J(f"{x}Hand", (s * 3.48, 0.0, 0.0), [
                        J(f"{x}FingerBase", (s * 0.66, 0.0, 0.0), [
                            J(f"{x}HandIndex1", (s * 0.72, 0.0, 0.0), end=(s * 0.58, 0.0, 0.0)),
                        ]),
                        J(f"{h}Thumb", (s * 0.35, -0.1, 0.45), end=(s * 0.5, 0.0, 0.5)),
                    ]),
                ]),
            ]),
        ])

    spine = J("LowerBack", (0.0, 0.0, 0.0), [
        J("Spine", (0.03, 2.04, -0.19), [
            J("Spine1", (0.06, 2.05, -0.04), [
                J("Neck", (0.0, 0.0, 0.0), [
                    J("Neck1", (-0.05, 1.75, 0.17), [
                        J("Head", (0.10, 1.76, -0.12), end=(0.04, 1.77, -0.05)),
                    ]),
                ]),
                arm(+1, "L", "Left"),
                arm(-1, "R", "Right"),
            ]),
        ]),
    ])
    return Joint("Hips", (0.0, 0.0, 0.0), POS + ZYX,
                 [leg(+1, "L", "Left"), leg(-1, "R", "Right"), spine])


def cmu_frames(root, n=120, dt=0.008333):
    joints = list(walk(root))
    frames = []
    for k in range(n):
        t = k * dt
        f = {}
        for i, j in enumerate(joints):
            v = {}
            for c, ch in enumerate(("Xrotation", "Yrotation", "Zrotation")):
                amp, hz, ph = generic(i, c)
                v[ch] = sine(amp, hz, ph, t)
            f[j.name] = v
        h = f["Hips"]
        h["Xposition"] = sine(2.0, 0.5, 0.3, t)                 # sway
        h["Yposition"] = sine(0.6, 2.0, 0.0, t, centre=17.2)    # bob
        h["Zposition"] = -3.0 + 30.0 * t                        # walks forward (+Z)
        h["Yrotation"] = wrap180(sine(60.0, 0.5, 0.0, t, centre=150.0))  # crosses +-180, wrapped
        f["LeftArm"]["Yrotation"] = sine(45.0, 1.0, 0.0, t, centre=55.0)  # crosses +90 (ZYX middle)
        f["LeftArm"]["Zrotation"] = sine(80.0, 1.5, 0.4, t)
        f["RightArm"]["Zrotation"] = sine(75.0, 1.0, 1.0, t, centre=-120.0)  # crosses -180 unwrapped
        f["RightArm"]["Xrotation"] = sine(80.0, 2.0, 0.2, t)  # crosses +-90
        f["LeftLeg"]["Xrotation"] = sine(40.0, 2.0, 0.0, t, centre=40.0)    # knee bend 0..80
        f["RightLeg"]["Xrotation"] = sine(40.0, 2.0, math.pi, t, centre=40.0)
        frames.append(f)
    return frames


# ---------------------------------------------------------------------------------------------
# b. Truebones style
# ---------------------------------------------------------------------------------------------
ORDERS = [  # rotation channel orders, cycled over the joints
    ("Zrotation", "Xrotation", "Yrotation"),
    ("Xrotation", "Yrotation", "Zrotation"),
    ("Yrotation", "Zrotation", "Xrotation"),
    ("Zrotation", "Yrotation", "Xrotation"),
    ("Xrotation", "Zrotation", "Yrotation"),
    ("Yrotation", "Xrotation", "Zrotation"),
]


def truebones_skeleton():
    n = [0]

    def J(name, off, kids=(), end=None):
        order = ORDERS[n[0] % len(ORDERS)]
        n[0] += 1
        return Joint(name, off, order, kids, end)

    def leg(s, x):
        return J(f"{x}UpLeg", (s * 9.1, -6.2, 0.4), [
            J(f"{x}Leg", (0.0, -41.8, 0.9), [
                J(f"{x}Foot", (0.0, -40.5, -2.6), end=(0.0, -7.0, 14.1)),
            ]),
        ])

    def arm(s, x):
        return J(f"{x}Shoulder", (s * 3.4, 10.9, -1.6), [
            J(f"{x}Arm", (s * 12.6, 0.0, 0.0), [
                J(f"{x}ForeArm", (s * 27.3, 0.0, 0.0), [
                    J(f"{x}Hand", (s * 26.1, 0.0, 0.0), end=(s * 18.4, 0.0, 0.0)),
                ]),
            ]),
        ])

    spine = J("Spine", (0.0, 9.8, -1.1), [
        J("Spine1", (0.0, 12.4, 0.3), [
            J("Neck", (0.0, 14.6, 0.6), [
                J("Head", (0.0, 9.2, 2.1), end=(0.0, 17.5, 0.9)),
            ]),
            arm(+1, "Left"),
            arm(-1, "Right"),
        ]),
    ])
    kids = [spine, leg(+1, "Left"), leg(-1, "Right")]
    return Joint("Hips", (0.0, 90.0, 0.0),
                 POS + ("Zrotation", "Xrotation", "Yrotation"), kids)


def truebones_frames(root, n=60, dt=0.033333):
    joints = list(walk(root))
    frames = []
    for k in range(n):
        t = k * dt
        f = {}
        for i, j in enumerate(joints):
            v = {}
            for c, ch in enumerate(("Xrotation", "Yrotation", "Zrotation")):
                amp, hz, ph = generic(i + 5, c)
                v[ch] = sine(min(amp, 45.0) if j.name != "Hips" else 12.0, hz * 0.6, ph, t)
            f[j.name] = v
        h = f["Hips"]
        # absolute positions: at rest the hips are at the OFFSET (0 90 0), as exporters write it
        h["Xposition"] = sine(4.0, 0.5, 0.0, t)
        h["Yposition"] = sine(2.5, 1.0, 0.5, t, centre=90.0)
        h["Zposition"] = 60.0 * t
        f["LeftArm"]["Zrotation"] = sine(50.0, 0.5, 0.0, t, centre=-45.0)   # arms down from T-pose
        f["RightArm"]["Zrotation"] = sine(50.0, 0.5, 0.0, t, centre=45.0)
        f["LeftForeArm"]["Yrotation"] = sine(70.0, 0.75, 0.0, t, centre=60.0)  # crosses 90
        frames.append(f)
    return frames


def truebones_indent(depth):
    # tabs and spaces mixed: tab, 4 spaces, tab, 2 spaces + tab, ...
    parts = ["\t", "    ", "\t", "  \t"]
    return "".join(parts[d % len(parts)] for d in range(depth))


# ---------------------------------------------------------------------------------------------
# c. six channels on every joint
# ---------------------------------------------------------------------------------------------
SIX = POS + ("Xrotation", "Yrotation", "Zrotation")


def six_skeleton():
    J = lambda name, off, kids=(), end=None: Joint(name, off, SIX, kids, end)
    return J("Root", (0.0, 0.0, 0.0), [
        J("Spine", (0.0, 2.0, 0.0), [
            J("Neck", (0.0, 1.8, 0.3), [
                J("Head", (0.0, 0.6, 0.2), end=(0.0, 0.9, 0.0)),
            ]),
            J("LeftArm", (1.3, 1.5, 0.0), end=(2.2, 0.0, 0.0)),
            J("RightArm", (-1.3, 1.5, 0.0), end=(-2.2, 0.0, 0.0)),
        ]),
    ])


def six_frames(root, n=30, dt=0.041667):
    joints = list(walk(root))
    frames = []
    for k in range(n):
        t = k * dt
        f = {}
        for i, j in enumerate(joints):
            v = {}
            for c, ch in enumerate(("Xrotation", "Yrotation", "Zrotation")):
                amp, hz, ph = generic(i + 2, c)
                v[ch] = sine(min(amp, 40.0), hz, ph, t)
            for c, ch in enumerate(POS):
                if j is root:
                    continue
                # the joint's own position channel: its OFFSET plus a little motion
                wobble = 0.25 * math.sin(2 * math.pi * (0.8 + 0.4 * c) * t + 0.5 * i)
                v[ch] = j.offset[c] + wobble * (1.0 if (i + c) % 2 == 0 else -0.6)
            f[j.name] = v
        r = f["Root"]
        r["Xposition"] = sine(0.5, 1.0, 0.0, t)
        r["Yposition"] = sine(0.3, 2.0, 0.0, t, centre=3.0)
        r["Zposition"] = 2.0 * t
        frames.append(f)
    return frames


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(out, exist_ok=True)
    tab = lambda d: "\t" * d

    r = cmu_skeleton()
    write_bvh(os.path.join(out, "cmu_style.bvh"), r, cmu_frames(r), 0.008333, tab)
    r = truebones_skeleton()
    write_bvh(os.path.join(out, "truebones_style.bvh"), r, truebones_frames(r), 0.033333,
              truebones_indent, eol="\r\n")
    r = six_skeleton()
    write_bvh(os.path.join(out, "six_channels.bvh"), r, six_frames(r), 0.041667, tab)
    print("wrote cmu_style.bvh, truebones_style.bvh, six_channels.bvh to", out)


if __name__ == "__main__":
    main()
