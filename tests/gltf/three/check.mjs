// three.js as a viewer: loads an exported .glb with its GLTFLoader, plays the
// animation with an AnimationMixer (its own LINEAR, slerp and CUBICSPLINE
// interpolants), and compares every node's local transform at every frame
// with `inbetween sample` of the same file.
//
//   npm ci --prefix tests/gltf/three
//   inbetween export assets/robot-arm.json --out /tmp/arm.glb --interp cubic
//   inbetween sample assets/robot-arm.json --frames 0..160 --interp cubic > /tmp/arm.json
//   node tests/gltf/three/check.mjs /tmp/arm.glb /tmp/arm.json
import { readFileSync } from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const [glbPath, samplePath] = process.argv.slice(2);
const bytes = readFileSync(glbPath);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(data, "", ok, fail));
const fps = gltf.scene.userData.inbetween?.fps ?? gltf.scenes[0].userData.inbetween.fps;
const sampled = JSON.parse(readFileSync(samplePath, "utf8"));

const mixer = new THREE.AnimationMixer(gltf.scene);
const clip = gltf.animations[0];
const action = clip && mixer.clipAction(clip).play();
const nodes = new Map();
gltf.scene.traverse((o) => nodes.set(o.name, o));

const worst = { translation: 0, rotation: 0, scale: 0, at: null };
for (const frame of sampled.frames) {
  // glTF holds the last key: the time is clamped to the clip, as a viewer
  // playing it once does, and the action set there directly.
  if (action) {
    action.time = Math.min(frame.frame / fps, clip.duration);
    mixer.update(0);
  }
  for (const n of frame.nodes) {
    // three.js drops the characters its property paths reserve (`.` `:` `/`
    // `[` `]`) and turns spaces into underscores; it names nodes so too.
    const o = nodes.get(THREE.PropertyBinding.sanitizeNodeName(n.name));
    if (!o) throw new Error(`no node ${n.name}`);
    const d3 = (a, b) => Math.max(...[0, 1, 2].map((k) => Math.abs(a[k] - b[k])));
    worst.translation = Math.max(worst.translation, d3(o.position.toArray(), n.translation));
    worst.scale = Math.max(worst.scale, d3(o.scale.toArray(), n.scale));
    const [w, x, y, z] = n.rotation_quat;
    const q = new THREE.Quaternion(x, y, z, w);
    // 4·asin(|a − b|/2), not angleTo's 2·acos(a·b): acos near 1 turns the
    // float32 rounding of three.js's buffers into 1e-3 rad of noise.
    const a = o.quaternion.toArray();
    const b = q.toArray();
    const dist = (sign) => Math.hypot(...a.map((v, k) => v - sign * b[k]));
    const angle = 4 * Math.asin(Math.min(1, Math.min(dist(1), dist(-1)) / 2));
    if (angle > worst.rotation) {
      worst.rotation = angle;
      worst.at = `frame ${frame.frame} ${n.name}`;
    }
  }
}
console.log(JSON.stringify({ file: glbPath, frames: sampled.frames.length, nodes: nodes.size, worst }));
