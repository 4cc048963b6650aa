#!/bin/sh
# Makes the compressed fixtures here from the Blender files one folder up,
# and three.js's answer for each (NAME.three.json; see README.md). Needs
# Node and the tools of package.json:
#
#   npm install --prefix tests/blender/compressed
#   (cd tests/blender/compressed && PATH=$PWD/node_modules/.bin:$PATH sh make.sh)
set -eu
up=..
# EXT_meshopt_compression: -c (no filters), -cc (octahedral normals,
# quaternion rotations, exponential floats), -cf (the uncompressed data in
# a fallback buffer too, the extension used but not required).
gltfpack -i $up/rig.glb -o rig-c.glb -c -kn -km
gltfpack -i $up/rig.glb -o rig-cc.glb -cc -kn -km
gltfpack -i $up/textured.glb -o textured-cc.glb -cc -kn -km
gltfpack -i $up/actions.glb -o actions-c.glb -c -kn -km
gltfpack -i $up/morph.glb -o morph-cf.glb -cf -kn -km
# INDICES: the morph sheet's triangles as an index sequence.
gltfpack -i $up/morph.glb -o morph-c.tmp.glb -c -kn -km
node indices.mjs morph-c.tmp.glb morph-indices.glb
rm morph-c.tmp.glb
# KHR_draco_mesh_compression, by glTF Transform's defaults.
gltf-transform draco $up/rig.glb rig-draco.glb
gltf-transform draco $up/textured.glb textured-draco.glb
gltf-transform draco $up/morph.glb morph-draco.glb
# three.js's answers, at five frames over each clip. gltfpack resamples
# every animation at 30 Hz (its -af default), so its files play at 30 fps;
# glTF Transform keeps Blender's keys (the rig 30 fps, the others 24).
for f in rig-c rig-cc rig-draco; do node three.mjs $f.glb 30 0 15 30 45 60 > $f.three.json; done
node three.mjs textured-cc.glb 30 0 8 15 23 30 > textured-cc.three.json
node three.mjs textured-draco.glb 24 0 6 12 18 24 > textured-draco.three.json
for f in morph-cf morph-indices; do node three.mjs $f.glb 30 0 15 30 45 60 > $f.three.json; done
node three.mjs morph-draco.glb 24 0 12 24 36 48 > morph-draco.three.json
node three.mjs actions-c.glb 30 0 23 45 68 90 > actions-c.three.json
