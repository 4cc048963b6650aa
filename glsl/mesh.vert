#version 450
// Shared vertex shader: world position and normal for lighting, model-space
// position and normal for the noise shaders (meshes fill [-1, 1]^3).
#include "instance.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_model;
layout(location = 3) out vec3 v_model_normal;
// The draw's parameters, flat, for the fragment shader (shading.glsl).
layout(location = 10) flat out vec4 v_params[4];
// Where the vertex is in the mesh's textures, its tangent (world; w the
// bitangent's sign) and how much its normal map bends (lambert.frag).
layout(location = 14) out vec2 v_uv;
layout(location = 4) out vec4 v_tangent;
layout(location = 5) out float v_normal_scale;
// The vertex colour (surface.glsl's vertex_color).
layout(location = 6) out vec4 v_color;

void main() {
    mat4 model = draw_model();
    vec3 position = morphed(in_position, false);
    vec3 normal = morphed(in_normal, true);
    vec4 world = model * vec4(position, 1.0);
    v_world = world.xyz;
    v_normal = transpose(inverse(mat3(model))) * normal;
    for (int i = 0; i < 4; i++) {
        v_params[i] = batched() ? instances[gl_InstanceIndex].params[i] : pc.params[i];
    }
    v_model = position;
    v_model_normal = normal;
    Surface s = surfaces[gl_VertexIndex];
    v_uv = s.uv;
    v_tangent = vec4(mat3(model) * s.tangent.xyz, s.tangent.w);
    v_normal_scale = s.normal_scale;
    v_color = s.color;
    gl_Position = frame.proj * frame.view * world;
}
