#version 450
// Default lit shader: Blinn-Phong with the mesh's colour, times its
// base-colour texture (a white texel for meshes without one, which changes
// nothing).
// @param color color 0.8 0.8 0.8 "diffuse colour"
// @param shininess scalar 1 256 32 "Blinn-Phong exponent"
// @param specular scalar 0 1 0.3 "specular strength"
#include "shading.glsl"
#include "params"

layout(location = 14) in vec2 v_uv;
layout(set = 2, binding = 0) uniform sampler2D base_color;

void main() {
    vec3 albedo = P_color * texture(base_color, v_uv).rgb;
    float shininess = P_shininess;
    float specular = P_specular;
    emit(diffuse(albedo) + specular * highlight(shininess));
}
