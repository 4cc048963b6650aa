// Rewrites a gltfpack -c file's TRIANGLES views as INDICES (meshoptimizer's
// index sequence codec, which gltfpack writes for index data that is not a
// triangle list), so that the third mode has a fixture:
//
//   node indices.mjs IN.glb OUT.glb
import { readFileSync, writeFileSync } from "node:fs";
import { MeshoptDecoder } from "meshoptimizer/meshopt_decoder.module.js";
import { MeshoptEncoder } from "meshoptimizer/meshopt_encoder.module.js";

await MeshoptDecoder.ready;
await MeshoptEncoder.ready;
const [input, output] = process.argv.slice(2);
const glb = readFileSync(input);
const jsonLength = glb.readUInt32LE(12);
const json = JSON.parse(glb.subarray(20, 20 + jsonLength).toString());
const binStart = 20 + jsonLength + 8;
let bin = Buffer.from(glb.subarray(binStart, binStart + glb.readUInt32LE(20 + jsonLength)));
for (const view of json.bufferViews) {
  const ext = view.extensions?.EXT_meshopt_compression;
  if (!ext || ext.mode !== "TRIANGLES") continue;
  const source = bin.subarray(ext.byteOffset ?? 0, (ext.byteOffset ?? 0) + ext.byteLength);
  const decoded = new Uint8Array(ext.count * ext.byteStride);
  MeshoptDecoder.decodeGltfBuffer(decoded, ext.count, ext.byteStride, source, "TRIANGLES");
  const encoded = MeshoptEncoder.encodeIndexSequence(decoded, ext.count, ext.byteStride);
  while (bin.length % 4) bin = Buffer.concat([bin, Buffer.alloc(1)]);
  ext.byteOffset = bin.length;
  ext.byteLength = encoded.length;
  ext.mode = "INDICES";
  bin = Buffer.concat([bin, Buffer.from(encoded)]);
}
while (bin.length % 4) bin = Buffer.concat([bin, Buffer.alloc(1)]);
json.buffers[0].byteLength = bin.length;
let text = Buffer.from(JSON.stringify(json));
text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
const header = Buffer.alloc(12);
header.write("glTF", 0);
header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + 8 + text.length + 8 + bin.length, 8);
const chunk = (data, type) => {
  const h = Buffer.alloc(8);
  h.writeUInt32LE(data.length, 0);
  h.write(type, 4);
  return Buffer.concat([h, data]);
};
writeFileSync(output, Buffer.concat([header, chunk(text, "JSON"), chunk(bin, "BIN\0")]));
