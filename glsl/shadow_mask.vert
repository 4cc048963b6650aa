#version 450
// Depth from the point light for a masked (alphaMode MASK) caster: as
// shadow.vert, with what shadow_mask.frag cuts its holes by: the texture
// coordinates, the vertex colour and the draw's parameters.
#include "instance.glsl"

layout(location = 0) in vec3 in_position;

layout(location = 6) out vec4 v_color;
layout(location = 10) flat out vec4 v_params[4];
layout(location = 14) out vec2 v_uv;

void main() {
    for (int i = 0; i < 4; i++) {
        v_params[i] = batched() ? instances[gl_InstanceIndex].params[i] : pc.params[i];
    }
    Surface s = surfaces[gl_VertexIndex];
    v_uv = s.uv;
    v_color = s.color;
    gl_Position = frame.shadow * draw_model() * vec4(morphed(in_position, false), 1.0);
}
