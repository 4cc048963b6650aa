// Set 1: what passes after the scene pass read, for one target size.
layout(set = 1, binding = 0) uniform sampler2D scene_depth;  // single-sample depth
layout(set = 1, binding = 1) uniform sampler2D hdr_color;    // the resolved HDR picture
layout(set = 1, binding = 2) uniform sampler2D bloom_color;  // the bloom chain's top level
