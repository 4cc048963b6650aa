#version 450
// Default lit shader: Blinn-Phong with the mesh's colour.
// @param color color 0.8 0.8 0.8 "diffuse colour"
// @param shininess scalar 1 256 32 "Blinn-Phong exponent"
// @param specular scalar 0 1 0.3 "specular strength"
#include "shading.glsl"
#include "params"

void main() {
    vec3 albedo = P_color;
    float shininess = P_shininess;
    float specular = P_specular;
    emit(diffuse(albedo) + specular * highlight(shininess));
}
