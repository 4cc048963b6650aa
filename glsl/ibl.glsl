// Image-based light from the sky: what a shader calls for the light that
// reaches a surface from everything but the point light. The environment is
// the sky the sky pass draws (gradient, ground and the endless floor to
// its horizon; not the light's glow: the point light lights directly)
// rendered into a cube seen from the middle of the scene whenever the sky
// changes (src/render/environment), prefiltered for GGX
// by the split sum of Karis, "Real Shading in Unreal Engine 4" (SIGGRAPH
// 2013), and projected on spherical harmonics for diffuse light
// (Ramamoorthi and Hanrahan, SIGGRAPH 2001). Radiance is linear, in the
// sky's units (what the sky pass writes before exposure), and the
// environment is at infinity: its light does not depend on where the
// surface is. Include after common.glsl (or shading.glsl).
//
// Conventions: directions are unit world-space vectors (y up), n the
// shading normal, v toward the eye; roughness is glTF's perceptual
// roughness (alpha = roughness^2); f0 the reflectance at normal incidence.
#ifndef IBL_GLSL
#define IBL_GLSL
#include "sh.glsl"

// The prefiltered levels of `environment`: level m holds roughness
// m / (IBL_SPECULAR_LEVELS - 1) (src/render/environment: SPECULAR_LEVELS).
#define IBL_SPECULAR_LEVELS 6

// The split sum's scale and bias of F0 at n.v and roughness: for a white
// environment the specular lobe reflects f0 * x + y (x + y is the lobe's
// single-scattering albedo for f0 = 1, at most 1: GGX without multiple
// scattering loses the rest).
vec2 brdf_lut(float n_dot_v, float roughness) {
    return textureLod(brdf_lut_map, vec2(n_dot_v, roughness), 0.0).rg;
}

// The environment's radiance about direction r, prefiltered for roughness:
// the mean of the sky over the GGX lobe of that roughness centred on r
// (the sky itself at roughness 0).
vec3 ibl_radiance(vec3 r, float roughness) {
    float lod = clamp(roughness, 0.0, 1.0) * float(IBL_SPECULAR_LEVELS - 1);
    return textureLod(environment, r, lod).rgb;
}

// The share of the environment's light the specular lobe reflects toward
// v off a surface with normal n, reflectance f0 and roughness: the split
// sum's f0 * A + B (Karis 2013). What it does not reflect is left to the
// diffuse lobe: a white dielectric in a white environment returns it.
vec3 ibl_reflectance(vec3 n, vec3 v, vec3 f0, float roughness) {
    vec2 ab = brdf_lut(clamp(dot(n, v), 1e-4, 1.0), roughness);
    return f0 * ab.x + ab.y;
}

// The specular light the environment sends toward v off a surface with
// normal n, reflectance f0 and roughness: the prefiltered radiance in the
// mirror direction times ibl_reflectance. The glTF BRDF's specular lobe
// (glTF 2.0, Appendix B) lit by the sky.
vec3 ibl_specular(vec3 n, vec3 v, vec3 f0, float roughness) {
    return ibl_radiance(reflect(-v, n), roughness) * ibl_reflectance(n, v, f0, roughness);
}

// The environment's irradiance at normal n divided by pi: the radiance a
// white Lambertian surface facing n reflects, so that c_diff * ibl_diffuse(n)
// is a diffuse surface's light from the sky (times 1 - ibl_reflectance
// where the specular lobe takes its share). From nine spherical-harmonic coefficients:
// smooth, and within a few percent of the exact integral for a sky.
vec3 ibl_diffuse(vec3 n) {
    float y[9];
    sh9(n, y);
    vec3 e = vec3(0.0);
    for (int k = 0; k < 9; k++) {
        e += irradiance_sh[k].rgb * y[k];
    }
    return max(e, vec3(0.0));
}
#endif
