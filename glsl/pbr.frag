#version 450
// glTF 2.0's metallic-roughness material, with the BRDF of the glTF 2.0
// specification, Appendix B ("BRDF Implementation"): a Lambertian diffuse
// lobe and a specular lobe with the Trowbridge-Reitz (GGX) distribution,
// the height-correlated Smith joint masking-shadowing term, and Schlick's
// Fresnel; F0 is 0.04 for a dielectric and the base colour for a metal,
// mixed by metalness. Every input is the glTF material's: the base colour
// factor times its texture times the vertex colour; metalness and roughness
// times the metal/rough map (blue, green); the normal map; occlusion (red,
// by its strength) on the indirect light only; the emissive factor times
// its map times KHR_materials_emissive_strength, in HDR, so it blooms;
// KHR_materials_unlit (base colour only). alphaMode is the pipeline's
// (ALPHA_MODE below): MASK cuts at the cutoff (by coverage under MSAA),
// BLEND is drawn over the opaque scene.
//
// The point light's colour is the radiance a white Lambertian surface
// facing it reflects, as the lambert shader has always drawn it, so the
// BRDF here is multiplied by π (three.js's legacy lighting does the same):
// a white rough dielectric looks as lambert's white does.
// @param color color 1 1 1 "base colour (glTF baseColorFactor)"
// @param alpha scalar 0 1 1 "base alpha (baseColorFactor's alpha): MASK cuts below the cutoff, BLEND shows what is behind"
// @param metallic scalar 0 1 0 "metalness (metallicFactor): 0 a dielectric, 1 a metal"
// @param roughness scalar 0 1 0.5 "perceptual roughness (roughnessFactor): 0 a mirror, 1 matte"
// @param emissive color 0 0 0 "emitted colour (emissiveFactor)"
// @param emissive_strength scalar 0 100 1 "emission's multiplier (KHR_materials_emissive_strength)"
// @param occlusion scalar 0 1 1 "how far the occlusion map darkens indirect light (its strength)"
// @param alpha_cutoff scalar 0 1 0.5 "MASK: alpha below this is cut (alphaCutoff)"
// @param unlit toggle off "base colour only, no light (KHR_materials_unlit)"
#include "surface.glsl"
#include "ibl.glsl"
#include "params"

// 0: OPAQUE; 1: MASK, cut; 2: BLEND; 3: MASK by coverage, under MSAA
// (the pipeline's, src/render/renderer/pipelines.rs).
layout(constant_id = 0) const uint ALPHA_MODE = 0u;

layout(set = TEXTURE_SET, binding = TEXTURE_METAL_ROUGH) uniform sampler2D metal_rough_map;
layout(set = TEXTURE_SET, binding = TEXTURE_OCCLUSION) uniform sampler2D occlusion_map;
layout(set = TEXTURE_SET, binding = TEXTURE_EMISSIVE) uniform sampler2D emissive_map;

const float PI = 3.14159265358979;

// Trowbridge-Reitz (GGX) distribution, D(h) = α² / (π ((n·h)² (α² − 1) + 1)²).
float distribution(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// The height-correlated Smith joint masking-shadowing term divided by
// 4 |n·l| |n·v| (the spec's V):
// 0.5 / (n·l sqrt((n·v)² (1 − α²) + α²) + n·v sqrt((n·l)² (1 − α²) + α²)).
float visibility(float n_dot_l, float n_dot_v, float alpha) {
    float a2 = alpha * alpha;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    float sum = gv + gl;
    return sum > 0.0 ? 0.5 / sum : 0.0;
}

// Schlick's Fresnel: F0 + (1 − F0) (1 − |v·h|)^5.
vec3 fresnel(vec3 f0, float v_dot_h) {
    return f0 + (1.0 - f0) * pow(clamp(1.0 - v_dot_h, 0.0, 1.0), 5.0);
}

// The Appendix B BRDF for light from l seen from v: (1 − F) c_diff / π plus
// F D V.
vec3 brdf(vec3 n, vec3 v, vec3 l, vec3 c_diff, vec3 f0, float alpha) {
    vec3 h = normalize(l + v);
    float n_dot_l = clamp(dot(n, l), 0.0, 1.0);
    float n_dot_v = clamp(abs(dot(n, v)), 1e-4, 1.0);
    float n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    float v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    vec3 f = fresnel(f0, v_dot_h);
    vec3 diffuse = (1.0 - f) * c_diff / PI;
    vec3 specular = f * distribution(n_dot_h, alpha) * visibility(n_dot_l, n_dot_v, alpha);
    return diffuse + specular;
}

// Light from everything but the point light: the sky's, through its
// environment (ibl.glsl): the GGX-prefiltered cube with the split sum for
// the specular lobe, and the SH irradiance for the diffuse lobe, which
// gets what the specular lobe does not reflect (the Khronos Sample
// Viewer's weighting, without its multiple-scattering term); both
// darkened by occlusion. The sky lights at its own radiance, as glTF
// viewers' image-based light does (lambert's ambient is 0.45 of it).
vec3 indirect(vec3 n, vec3 v, vec3 c_diff, vec3 f0, float roughness, float occlusion) {
    vec3 reflected = ibl_reflectance(n, v, f0, roughness);
    vec3 specular = ibl_radiance(reflect(-v, n), roughness) * reflected;
    vec3 diffuse = c_diff * (1.0 - reflected) * ibl_diffuse(n);
    return (diffuse + specular) * occlusion;
}

// The fragment's alpha: cut at the cutoff (MASK), the coverage of a crisp
// edge a pixel wide around the cutoff (MASK under MSAA: alpha to
// coverage), passed on (BLEND), or 1 (OPAQUE).
float cut_alpha(float alpha) {
    if (ALPHA_MODE == 1u) {
        if (alpha < P_alpha_cutoff) {
            discard;
        }
        return 1.0;
    }
    if (ALPHA_MODE == 3u) {
        float w = max(fwidth(alpha), 1e-4);
        return clamp((alpha - P_alpha_cutoff) / w + 0.5, 0.0, 1.0);
    }
    return ALPHA_MODE == 2u ? alpha : 1.0;
}

void main() {
    vec4 base = vec4(P_color, P_alpha) * texture(base_color, v_uv) * vertex_color();
    float alpha = cut_alpha(base.a);
    if (P_unlit) {
        emit_with_alpha(base.rgb, alpha);
        return;
    }
    vec4 mr = texture(metal_rough_map, v_uv);
    float metallic = clamp(P_metallic * mr.b, 0.0, 1.0);
    float roughness = clamp(P_roughness * mr.g, 0.0, 1.0);
    // Below this the highlight of a point light is thinner than a pixel.
    float alpha_r = max(roughness * roughness, 2e-3);
    vec3 c_diff = mix(base.rgb, vec3(0.0), metallic);
    vec3 f0 = mix(vec3(0.04), base.rgb, metallic);
    vec3 n = shading_normal();
    vec3 v = to_eye();
    vec3 l = to_light();
    float n_dot_l = max(dot(n, l), 0.0);
    vec3 direct = PI * brdf(n, v, l, c_diff, f0, alpha_r) * frame.light_color.rgb * n_dot_l
        * light_visibility();
    float ao = 1.0 + P_occlusion * (texture(occlusion_map, v_uv).r - 1.0);
    vec3 emitted = P_emissive * texture(emissive_map, v_uv).rgb * P_emissive_strength;
    emit_with_alpha(direct + indirect(n, v, c_diff, f0, roughness, ao) + emitted, alpha);
}
