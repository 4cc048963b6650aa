// The strip track's oracle: three.js's AnimationMixer (three pinned in package.json) plays a
// glTF file's clips in sequence as `--strips` describes them, and writes every node's local
// transform at every frame:
//   {"fps": F, "strips": SPEC, "frames": {"K": {NODE: {"t": [x, y, z], "r": [x, y, z, w], "s": [x, y, z]}}}}
//
// SPEC is inbetween's `--strips`: `Walk@0,Wave@30+12` plays Walk from frame 0, then Wave from
// frame 30, crossfading over 12 frames. Each strip is an action looping as three.js loops
// (LoopRepeat, wrapping at the clip's duration), started at its frame with its own time 0:
//   * fade F > 0: right after the mixer reaches the strip's frame S, the action is reset and
//     played and the one before calls `crossFadeTo(action, F / fps, false)`; the weights then
//     run linearly over [S, S + F] (frame S is still the strip before, frame S + 1 is one F-th
//     of the way);
//   * fade 0: a cut: before the mixer steps onto frame S the strip before stops and the action
//     is played with `startAt` frame S, so frame S is the action's time 0.
// The mixer steps a frame at a time (update(1 / fps)), as a player does.
//
// Usage: (cd tests/strips/three && npm ci) &&
//        node tests/strips/three/oracle.mjs IN.glb SPEC LAST_FRAME OUT.json
import fs from 'node:fs';
import { AnimationMixer } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const [inPath, spec, lastArg, outPath] = process.argv.slice(2);
const last = parseInt(lastArg);
const bytes = fs.readFileSync(inPath);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(data, '', ok, fail));

const strips = spec.split(',').map((s) => {
  const m = /^(.*)@(\d+)(?:\+(\d+))?$/.exec(s);
  if (!m) throw new Error(`bad strip ${s}`);
  return { clip: m[1], start: parseInt(m[2]), fade: parseInt(m[3] ?? '0') };
});
// The file's frame rate: its key times are whole frames of it (Blender's exporter keys every
// frame at 24 fps here; the caller's file says so).
const fps = 24;
const dt = 1 / fps;
const mixer = new AnimationMixer(gltf.scene);
const actions = strips.map((s) => {
  const clip = gltf.animations.find((a) => a.name === s.clip);
  if (!clip) throw new Error(`no clip ${s.clip}`);
  // One action per strip, even for a clip played twice: its own time and weight.
  return mixer.clipAction(clip.clone());
});

const nodes = [];
gltf.scene.traverse((o) => { if (o !== gltf.scene) nodes.push(o); });
const out = { fps, strips: spec, frames: {} };
const record = (frame) => {
  const fr = {};
  for (const o of nodes) {
    fr[o.name] = { t: o.position.toArray(), r: o.quaternion.toArray(), s: o.scale.toArray() };
  }
  out.frames[frame] = fr;
};

for (let f = 0; f <= last; f++) {
  strips.forEach((s, i) => {
    if (s.start === f && s.fade === 0) {
      if (i > 0) actions[i - 1].stop();
      actions[i].reset().startAt(mixer.time + (f === 0 ? 0 : dt)).play();
    }
  });
  mixer.update(f === 0 ? 0 : dt);
  record(f);
  strips.forEach((s, i) => {
    if (s.start === f && s.fade > 0) {
      if (i === 0) throw new Error('the first strip has nothing to fade from');
      actions[i].reset().play();
      actions[i - 1].crossFadeTo(actions[i], s.fade / fps, false);
    }
  });
}
fs.writeFileSync(outPath, JSON.stringify(out));
console.log(`${outPath}: ${last + 1} frames of ${nodes.length} nodes, ${strips.length} strips`);
