// Set 1: what passes after the scene pass read, for one target size (the
// names are common.glsl's, which its includers include first).
layout(set = TARGET_SET, binding = TARGET_SCENE_DEPTH) uniform sampler2D scene_depth; // single-sample depth
layout(set = TARGET_SET, binding = TARGET_HDR) uniform sampler2D hdr_color;           // the resolved HDR picture
layout(set = TARGET_SET, binding = TARGET_BLOOM) uniform sampler2D bloom_color;       // the bloom chain's top level
