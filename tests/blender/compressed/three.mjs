// three.js as the oracle for compressed glTF files: loads NAME.glb with
// GLTFLoader and meshoptimizer's decoder (EXT_meshopt_compression) or
// Google's Draco decoder (KHR_draco_mesh_compression, draco3dgltf), plays
// every animation together with an AnimationMixer, and writes what it
// decoded and posed as NAME.three.json (see README.md):
//
//   node three.mjs NAME.glb FPS FRAME... > NAME.three.json
import { readFileSync } from "node:fs";
import { dirname } from "node:path";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { MeshoptDecoder } from "three/examples/jsm/libs/meshopt_decoder.module.js";
import draco3d from "draco3dgltf";

// What a browser has and Node lacks: a ProgressEvent, and fetch for the
// external buffers (a fallback .bin), read from disk.
globalThis.ProgressEvent ??= class extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};
globalThis.fetch = async (url) => new Response(readFileSync(decodeURIComponent(url)));

// The stock DRACOLoader wants a Worker: this object does its one job with
// the decoder module itself, as DRACOLoader's worker does.
const dracoModule = await draco3d.createDecoderModule({});
const dracoLoader = {
  preload() {},
  decodeDracoFile(buffer, callback, attributeIDs, attributeTypes) {
    const draco = dracoModule;
    const decoder = new draco.Decoder();
    const array = new Int8Array(buffer);
    const type = decoder.GetEncodedGeometryType(array);
    if (type !== draco.TRIANGULAR_MESH) throw new Error("not a Draco mesh");
    const mesh = new draco.Mesh();
    const status = decoder.DecodeArrayToMesh(array, array.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error("Draco: " + status.error_msg());
    const geometry = new THREE.BufferGeometry();
    const faces = mesh.num_faces();
    const indexCount = faces * 3;
    const ptr = draco._malloc(indexCount * 4);
    decoder.GetTrianglesUInt32Array(mesh, indexCount * 4, ptr);
    const index = new Uint32Array(draco.HEAPF32.buffer, ptr, indexCount).slice();
    draco._free(ptr);
    geometry.setIndex(new THREE.BufferAttribute(index, 1));
    for (const name in attributeIDs) {
      const attribute = decoder.GetAttributeByUniqueId(mesh, attributeIDs[name]);
      const n = attribute.num_components();
      const count = mesh.num_points() * n;
      // GLTFLoader names the accessor's array type (by its name).
      const Type = globalThis[attributeTypes[name] || "Float32Array"];
      const bytes = count * Type.BYTES_PER_ELEMENT;
      const at = draco._malloc(bytes);
      const dataType = {
        Float32Array: draco.DT_FLOAT32, Int8Array: draco.DT_INT8, Int16Array: draco.DT_INT16,
        Int32Array: draco.DT_INT32, Uint8Array: draco.DT_UINT8, Uint16Array: draco.DT_UINT16,
        Uint32Array: draco.DT_UINT32,
      }[Type.name];
      decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, dataType, bytes, at);
      // Every HEAP view shares one ArrayBuffer (the module exports HEAPF32).
      const array = new Type(draco.HEAPF32.buffer, at, count).slice();
      draco._free(at);
      geometry.setAttribute(name, new THREE.BufferAttribute(array, n));
    }
    draco.destroy(mesh);
    draco.destroy(decoder);
    callback(geometry);
  },
};

const [file, fps, ...frameArgs] = process.argv.slice(2);
const frames = frameArgs.map(Number);
const bytes = readFileSync(file);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const loader = new GLTFLoader().setMeshoptDecoder(MeshoptDecoder).setDRACOLoader(dracoLoader);
// No images in Node: every texture is an empty one (the loader still sets
// its KHR_texture_transform, which is what the coordinates need).
loader.register(() => ({ name: "no-images", loadTexture: async () => new THREE.Texture() }));
await MeshoptDecoder.ready;
const gltf = await new Promise((ok, fail) => loader.parse(data, dirname(file) + "/", ok, fail));

// glTF rotations are unit quaternions; a quantized one (gltfpack writes
// normalized shorts) is only nearly so, and three.js composes the matrix
// of the quaternion as read, a rotation scaled and skewed by up to 1e-5.
// The Khronos Sample Viewer normalizes it, as the spec means: so here.
for (const clip of gltf.animations) {
  for (const track of clip.tracks) {
    if (!track.name.endsWith(".quaternion")) continue;
    const v = track.values;
    for (let i = 0; i + 3 < v.length; i += 4) {
      const n = Math.hypot(v[i], v[i + 1], v[i + 2], v[i + 3]) || 1;
      for (let k = 0; k < 4; k++) v[i + k] /= n;
    }
  }
}
const mixer = new THREE.AnimationMixer(gltf.scene);
// Each clip once, holding its last pose after its end (as a keyframe file
// and Blender do); the mixer's default, LoopRepeat, is at the start again
// at the clip's last instant.
const actions = gltf.animations.map((clip) => {
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  return action.play();
});
const duration = Math.max(0, ...gltf.animations.map((c) => c.duration));
const poseAt = (frame) => {
  mixer.setTime(Math.min(frame / Number(fps), duration));
  gltf.scene.updateMatrixWorld(true);
};

const round = (v) => Number(v.toPrecision(9));
const meshes = [];
gltf.scene.traverse((o) => {
  if (o.isMesh) meshes.push(o);
});
const out = { fps: Number(fps), frames, meshes: [], nodes: {} };
poseAt(0);
const box = new THREE.Box3().setFromObject(gltf.scene);
out.size = round(box.min.distanceTo(box.max));
for (const m of meshes) {
  const g = m.geometry;
  const pos = g.attributes.position;
  // Every `step`-th vertex (and every `step`-th index), at most 500 of
  // each, to keep the file small; the counts are whole.
  const step = Math.max(1, Math.ceil(pos.count / 500));
  const picked = [];
  for (let i = 0; i < pos.count; i += step) picked.push(i);
  const entry = { node: m.name, skinned: !!m.isSkinnedMesh, vertices: pos.count, step };
  entry.index_count = g.index ? g.index.count : 0;
  const istep = Math.max(1, Math.ceil(entry.index_count / 1500));
  entry.index_step = istep;
  entry.indices = g.index ? Array.from(g.index.array).filter((_, k) => k % istep === 0) : null;
  const v = new THREE.Vector3();
  entry.positions = picked.map((i) => v.fromBufferAttribute(pos, i).toArray().map(round));
  if (g.attributes.normal) {
    const n = g.attributes.normal;
    entry.normals = picked.map((i) => v.fromBufferAttribute(n, i).normalize().toArray().map(round));
  }
  const map = m.material.map || m.material.normalMap;
  if (g.attributes.uv && map) {
    map.updateMatrix();
    const uv = new THREE.Vector2();
    const a = g.attributes.uv;
    entry.uvs = picked.map((i) => uv.fromBufferAttribute(a, i).applyMatrix3(map.matrix).toArray().map(round));
  }
  entry.picked = picked;
  entry.world = {};
  out.meshes.push(entry);
}
for (const frame of frames) {
  poseAt(frame);
  const nodes = {};
  gltf.scene.traverse((o) => {
    if (o.name) nodes[o.name] = new THREE.Vector3().setFromMatrixPosition(o.matrixWorld).toArray().map(round);
  });
  out.nodes[frame] = nodes;
  meshes.forEach((m, k) => {
    const v = new THREE.Vector3();
    out.meshes[k].world[frame] = out.meshes[k].picked.map((i) => {
      m.getVertexPosition(i, v);
      return v.applyMatrix4(m.matrixWorld).toArray().map(round);
    });
  });
}
for (const m of out.meshes) delete m.picked;
process.stdout.write(JSON.stringify(out) + "\n");
