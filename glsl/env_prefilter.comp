#version 450
// One level of the specular environment: the sky's radiance convolved with
// the GGX lobe of this level's roughness (level m of n: m / (n - 1)), by
// the split sum of Karis, "Real Shading in Unreal Engine 4" (SIGGRAPH 2013):
// the lobe about the direction itself (n = v = r), half vectors drawn from
// D, each sample weighted by n.l. Each sample reads the cube's chain at the
// level whose texels cover the solid angle it stands for ("filtered
// importance sampling", Krivanek and Colbert, "Real-time Shading with
// Filtered Importance Sampling", EGSR 2008), so a few dozen samples give a
// smooth lobe. Level 0 (a mirror) is the sky itself.
#include "cube.glsl"
#include "ggx.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform samplerCube radiance;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray level;

// src/render/environment: PrefilterPush.
layout(push_constant) uniform Prefilter {
    float roughness;     // perceptual; alpha = roughness^2
    uint samples;
    float source_size;   // the radiance cube's level 0, in texels
    float source_levels; // its levels
} pf;

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID);
    ivec2 size = imageSize(level).xy;
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    vec3 n = cube_dir(id.xy, id.z, float(size.x));
    if (pf.roughness <= 0.0) {
        imageStore(level, id, vec4(textureLod(radiance, n, 0.0).rgb, 1.0));
        return;
    }
    float alpha = pf.roughness * pf.roughness;
    // The solid angle of one texel of the source's level 0.
    float texel = 4.0 * PI / (6.0 * pf.source_size * pf.source_size);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (uint i = 0u; i < pf.samples; i++) {
        vec3 h = about(n, ggx_half_vector(hammersley(i, pf.samples), alpha));
        float n_dot_h = dot(n, h);
        vec3 l = 2.0 * n_dot_h * h - n;
        float n_dot_l = dot(n, l);
        if (n_dot_l > 0.0) {
            // With v = n, the density of l is D(h) (n.h) / (4 (v.h)) = D / 4.
            float pdf = ggx_distribution(n_dot_h, alpha) * 0.25;
            float sample_angle = 1.0 / (float(pf.samples) * pdf + 1e-6);
            float lod = clamp(0.5 * log2(sample_angle / texel) + 1.0, 0.0, pf.source_levels - 1.0);
            sum += textureLod(radiance, l, lod).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    imageStore(level, id, vec4(sum / max(weight, 1e-6), 1.0));
}
