#version 450
// Shared vertex shader: world position and normal for lighting, model-space
// position and normal for the noise shaders (meshes fill [-1, 1]^3).
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_model;
layout(location = 3) out vec3 v_model_normal;

void main() {
    vec4 world = pc.model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = transpose(inverse(mat3(pc.model))) * in_normal;
    v_model = in_position;
    v_model_normal = in_normal;
    gl_Position = frame.proj * frame.view * world;
}
