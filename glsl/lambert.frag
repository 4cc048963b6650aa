#version 450
// Default lit shader: Blinn-Phong with the mesh's colour, times its
// base-colour texture (a white texel for meshes without one, which changes
// nothing) and its vertex colour (white without), its normals bent by its
// normal map where it has one (glTF's normalTexture: tangent space, x and y
// scaled; a flat texel and no tangent for meshes without, which changes
// nothing).
// @param color color 0.8 0.8 0.8 "diffuse colour"
// @param shininess scalar 1 256 32 "Blinn-Phong exponent"
// @param specular scalar 0 1 0.3 "specular strength"
#include "surface.glsl"
#include "params"

void main() {
    vec3 albedo = P_color * texture(base_color, v_uv).rgb * vertex_color().rgb;
    vec3 n = shading_normal();
    float shininess = P_shininess;
    float specular = P_specular;
    emit(diffuse_at(albedo, n) + specular * highlight_at(shininess, n));
}
