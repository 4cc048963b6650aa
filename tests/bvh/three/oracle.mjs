// Oracle 2: three.js's BVHLoader (three pinned in package.json). Loads IN.bvh, plays its clip
// with an AnimationMixer on the skeleton's root bone, and for every frame k sets the mixer's
// time to frame k's keyframe time, then writes each joint's world position as
//   {"fps": 1/frameTime, "frames": {"K": {JOINT: [x, y, z]}}}
// End sites (three.js names every one of them "ENDSITE") are left out.
//
// Usage: (cd tests/bvh/three && npm ci) && node tests/bvh/three/oracle.mjs IN.bvh OUT.json [--digits N]
//   --digits: significant digits kept in the json (default 7; 0 keeps full precision)
//
// Checks made on every run (it exits non-zero if one fails):
//  * exact frame times: after setTime, every bone's position and quaternion equal the clip's
//    keyframe k (the loader stores times and values as float32, so the time used is
//    Math.fround(k * frameTime), which is the stored keyframe time bit for bit);
//  * a hand computation: forward kinematics written here in plain JS from the file's text
//    (three.js's reading: a joint's local position = OFFSET + its position channels, rotation =
//    product of the axis rotations in channel order), for frame 0 and the last frame, every joint.
import fs from 'node:fs';
import { AnimationMixer, LoopOnce } from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';

const args = process.argv.slice(2);
let digits = 7;
const di = args.indexOf('--digits');
if (di >= 0) { digits = parseInt(args[di + 1]); args.splice(di, 2); }
const [inPath, outPath] = args;
const round = (v) => (digits ? Number(v.toPrecision(digits)) : v);

const text = fs.readFileSync(inPath, 'utf8');
const { skeleton, clip } = new BVHLoader().parse(text);
const ftLine = text.split(/[\r\n]+/).find((l) => /^\s*Frame\s+Time:/i.test(l));
const frameTime = parseFloat(ftLine.trim().split(/\s+/)[2]); // as the loader reads it
const numFrames = clip.tracks[0].times.length;

const root = skeleton.bones[0];
const joints = skeleton.bones.filter((b) => b.name !== 'ENDSITE');
const mixer = new AnimationMixer(root);
const action = mixer.clipAction(clip);
action.setLoop(LoopOnce, 1); // no wrap to time 0 at the clip's end
action.clampWhenFinished = true;
action.play();

const tracks = new Map(clip.tracks.map((t) => [t.name, t]));
let worstKey = 0; // largest |bone value - keyframe value| over all frames
const out = { fps: 1 / frameTime, frames: {} };
const world = [];
for (let k = 0; k < numFrames; k++) {
  action.reset();
  mixer.setTime(Math.fround(k * frameTime));
  root.updateMatrixWorld(true);
  const fr = {};
  const w = {};
  for (const b of joints) {
    const p = b.getWorldPosition(b.position.clone());
    fr[b.name] = [round(p.x), round(p.y), round(p.z)];
    w[b.name] = [p.x, p.y, p.z];
    const tp = tracks.get(b.name + '.position'), tq = tracks.get(b.name + '.quaternion');
    if (tp.times[k] !== Math.fround(k * frameTime)) throw new Error(`keyframe time ${k}`);
    const pos = b.position.toArray(), q = b.quaternion.toArray();
    for (let i = 0; i < 3; i++) worstKey = Math.max(worstKey, Math.abs(pos[i] - tp.values[3 * k + i]));
    // q and -q are one rotation; the slerp's renormalisation may move the last float32 bit
    const s = Math.sign(q[3] * tq.values[4 * k + 3] + q[0] * tq.values[4 * k]) || 1;
    for (let i = 0; i < 4; i++) worstKey = Math.max(worstKey, Math.abs(q[i] - s * tq.values[4 * k + i]));
  }
  out.frames[String(k)] = fr;
  world.push(w);
}
fs.writeFileSync(outPath, JSON.stringify(out));

// ---- hand computation (independent of three.js's math) ------------------------------------
function parseBvh(src) {
  const tok = src.split(/\s+/).filter((s) => s.length);
  let i = 0;
  const nodes = [];
  function node(parent) {
    const kind = tok[i++];
    const name = kind.toUpperCase() === 'END' ? (i++, null) : tok[i++];
    if (tok[i++] !== '{') throw new Error('{ expected');
    const n = { name, parent, offset: null, channels: [] };
    nodes.push(n);
    for (;;) {
      const t = tok[i];
      if (t === '}') { i++; return n; }
      if (t === 'OFFSET') { n.offset = [1, 2, 3].map((d) => parseFloat(tok[i + d])); i += 4; }
      else if (t === 'CHANNELS') { const c = parseInt(tok[i + 1]); n.channels = tok.slice(i + 2, i + 2 + c); i += 2 + c; }
      else node(n);
    }
  }
  if (tok[i++] !== 'HIERARCHY') throw new Error('HIERARCHY expected');
  node(null);
  if (tok[i++] !== 'MOTION') throw new Error('MOTION expected');
  const n = parseInt(tok[i + 1]); i += 2; i += 3; // "Frames: n" "Frame Time: t"
  const width = nodes.reduce((a, b) => a + b.channels.length, 0);
  const frames = [];
  for (let f = 0; f < n; f++) frames.push(tok.slice(i + f * width, i + (f + 1) * width).map(parseFloat));
  return { nodes, frames };
}
const mul = (A, B) => A.map((r, i) => [0, 1, 2].map((j) => r[0] * B[0][j] + r[1] * B[1][j] + r[2] * B[2][j]));
const app = (A, v) => A.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
function axis(ax, deg) {
  const a = (deg * Math.PI) / 180, c = Math.cos(a), s = Math.sin(a);
  if (ax === 'X') return [[1, 0, 0], [0, c, -s], [0, s, c]];
  if (ax === 'Y') return [[c, 0, s], [0, 1, 0], [-s, 0, c]];
  return [[c, -s, 0], [s, c, 0], [0, 0, 1]];
}
function handFK(bvh, f) {
  const vals = bvh.frames[f];
  let at = 0;
  const res = {};
  for (const n of bvh.nodes) {
    let R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
    const pos = [0, 0, 0];
    for (const c of n.channels) {
      const v = vals[at++];
      if (c.endsWith('position')) pos['XYZ'.indexOf(c[0])] = v;
      else R = mul(R, axis(c[0], v));
    }
    const local = n.offset.map((o, d) => o + pos[d]);
    if (n.parent) {
      const P = n.parent.fk;
      const t = app(P.R, local);
      n.fk = { R: mul(P.R, R), p: [0, 1, 2].map((d) => P.p[d] + t[d]) };
    } else n.fk = { R, p: local };
    if (n.name) res[n.name] = n.fk.p;
  }
  return res;
}
const bvh = parseBvh(text);
let worstHand = 0;
for (const f of [0, numFrames - 1]) {
  const h = handFK(bvh, f);
  for (const name of Object.keys(h)) {
    for (let d = 0; d < 3; d++) worstHand = Math.max(worstHand, Math.abs(h[name][d] - world[f][name][d]));
  }
  const last = joints[joints.length - 1].name;
  console.log(`  frame ${f} joint ${last}: hand [${h[last].map((v) => v.toFixed(6))}] three [${world[f][last].map((v) => v.toFixed(6))}]`);
}
const size = Math.max(...Object.values(handFK({ nodes: bvh.nodes, frames: [bvh.frames[0].map(() => 0)] }, 0))
  .flatMap((a, _, all) => all.map((b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]))));
console.log(`wrote ${outPath}: ${numFrames} frames, ${joints.length} joints, fps ${out.fps}`);
console.log(`  bone values vs keyframe k, all frames: max ${worstKey.toExponential(2)}`);
console.log(`  hand FK vs three, frames 0 and ${numFrames - 1}, all joints: max ${worstHand.toExponential(2)}`);
if (worstKey > 1e-6 || worstHand > 1e-5 * Math.max(1, size)) { console.error('CHECK FAILED'); process.exit(1); }
