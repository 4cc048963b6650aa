#version 450
// The volumetric flame's box: mesh.vert's outputs, plus the eye and the
// world's up in model space, and the matrix into model space (the same for
// every vertex of a draw), so the fragment shader can march the view ray
// through the box in model space.
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_model;
layout(location = 3) out vec3 v_model_normal;
layout(location = 4) flat out vec3 v_eye_model;
layout(location = 5) flat out vec3 v_up_model;
layout(location = 6) flat out mat4 v_to_model;
// The draw's parameters, flat, for the fragment shader (shading.glsl).
layout(location = 10) flat out vec4 v_params[4];

void main() {
    for (int i = 0; i < 4; i++) {
        v_params[i] = pc.params[i]; // a flame is never batched
    }
    vec4 world = pc.model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = transpose(inverse(mat3(pc.model))) * in_normal;
    v_model = in_position;
    v_model_normal = in_normal;
    mat4 to_model = inverse(pc.model);
    v_eye_model = (to_model * vec4(frame.camera_pos.xyz, 1.0)).xyz;
    v_up_model = normalize(mat3(to_model) * vec3(0.0, 1.0, 0.0));
    v_to_model = to_model;
    gl_Position = frame.proj * frame.view * world;
}
