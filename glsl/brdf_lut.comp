#version 450
// The split sum's lookup table (Karis, "Real Shading in Unreal Engine 4",
// SIGGRAPH 2013): for n.v (across) and perceptual roughness (down), at
// texel centres, the scale A and bias B of F0 such that the specular
// lobe's reflectance of a white environment, the integral of
// f_spec(l, v) (n.l) over the hemisphere, is F0 A + B; with glTF's BRDF
// (Appendix B: GGX D, the height-correlated Smith V, Schlick's Fresnel
// F = F0 + (1 - F0) (1 - v.h)^5, alpha = roughness^2). Estimated with half
// vectors drawn from D: each l weighs f (n.l) / pdf(l) = 4 V (n.l) (v.h) / (n.h)
// times 1 - Fc for A and Fc for B, Fc = (1 - v.h)^5. Made once at start-up.
#include "ggx.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

// A in red, B in green.
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D lut;

layout(push_constant) uniform Lut {
    uint samples;
} params;

void main() {
    ivec2 id = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(lut);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    vec2 at = (vec2(id) + 0.5) / vec2(size);
    float n_dot_v = at.x;
    float alpha = at.y * at.y;
    vec3 v = vec3(sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
    float a = 0.0;
    float b = 0.0;
    for (uint i = 0u; i < params.samples; i++) {
        vec3 h = ggx_half_vector(hammersley(i, params.samples), alpha);
        float v_dot_h = dot(v, h);
        vec3 l = 2.0 * v_dot_h * h - v;
        float n_dot_l = l.z;
        if (n_dot_l > 0.0 && v_dot_h > 0.0) {
            float weight = 4.0 * smith_visibility(n_dot_l, n_dot_v, alpha) * n_dot_l * v_dot_h / h.z;
            float fc = pow(1.0 - v_dot_h, 5.0);
            a += (1.0 - fc) * weight;
            b += fc * weight;
        }
    }
    float n = float(params.samples);
    imageStore(lut, id, vec4(a / n, b / n, 0.0, 1.0));
}
