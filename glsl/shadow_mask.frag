#version 450
// The holes of a masked (alphaMode MASK) pbr caster in the shadow map: the
// fragments pbr.frag cuts (alpha below the cutoff) cast no shadow either.
// The slots are pbr.frag's `alpha` (3) and `alpha_cutoff` (11); a test in
// src/render/renderer/pipelines.rs holds them to its table.
#include "common.glsl"

layout(location = 6) in vec4 v_color;
layout(location = 10) flat in vec4 v_params[4];
layout(location = 14) in vec2 v_uv;
layout(set = TEXTURE_SET, binding = TEXTURE_BASE_COLOR) uniform sampler2D base_color;

void main() {
    float vertex_alpha = v_color.a < -0.5 ? 1.0 : v_color.a;
    float alpha = v_params[0].w * texture(base_color, v_uv).a * vertex_alpha;
    if (alpha < v_params[2].w) {
        discard;
    }
}
