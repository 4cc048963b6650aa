#version 450
// Default lit shader: Blinn-Phong with the mesh's colour.
// params: color, shininess, specular
#include "shading.glsl"

void main() {
    vec3 albedo = COLOR_A;
    float shininess = SCALAR_0;
    float specular = SCALAR_1;
    emit(diffuse(albedo) + specular * highlight(shininess));
}
