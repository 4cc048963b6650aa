#version 450
// The environment's irradiance as nine spherical-harmonic coefficients
// (Ramamoorthi and Hanrahan, "An Efficient Representation for Irradiance
// Environment Maps", SIGGRAPH 2001): the radiance of one level of the cube
// projected on bands 0 to 2, each texel weighted by its solid angle, then
// convolved with the clamped cosine (A0 = pi, A1 = 2 pi / 3, A2 = pi / 4)
// and divided by pi, so that ibl_diffuse(n) (ibl.glsl) is irradiance / pi:
// what a white Lambertian surface reflects. One workgroup: each invocation
// sums a share of the texels, then the shares are added.
#include "cube.glsl"
#include "sh.glsl"

#define THREADS 64
const float PI = 3.14159265358979;
layout(local_size_x = THREADS, local_size_y = 1, local_size_z = 1) in;

// The level read (its six faces).
layout(set = 0, binding = 0) uniform sampler2DArray level;
// What ibl.glsl reads as irradiance_sh.
layout(std430, set = 0, binding = 2) writeonly buffer Irradiance {
    vec4 irradiance_sh[9];
};

shared vec3 partial[THREADS][9];
shared float partial_weight[THREADS];

void main() {
    uint me = gl_LocalInvocationID.x;
    int size = textureSize(level, 0).x;
    int per_face = size * size;
    vec3 sum[9];
    for (int k = 0; k < 9; k++) {
        sum[k] = vec3(0.0);
    }
    float weight = 0.0;
    for (int i = int(me); i < 6 * per_face; i += THREADS) {
        int face = i / per_face;
        ivec2 texel = ivec2(i % size, (i % per_face) / size);
        vec2 st = cube_st(vec2(texel) + 0.5, float(size));
        vec3 d = normalize(cube_point(face, st));
        float w = cube_texel_solid_angle(st, float(size));
        vec3 radiance = texelFetch(level, ivec3(texel, face), 0).rgb * w;
        float y[9];
        sh9(d, y);
        for (int k = 0; k < 9; k++) {
            sum[k] += radiance * y[k];
        }
        weight += w;
    }
    for (int k = 0; k < 9; k++) {
        partial[me][k] = sum[k];
    }
    partial_weight[me] = weight;
    barrier();
    if (me < 9u) {
        vec3 total = vec3(0.0);
        float total_weight = 0.0;
        for (int t = 0; t < THREADS; t++) {
            total += partial[t][me];
            total_weight += partial_weight[t];
        }
        // The texels' solid angles sum to a little off 4 pi: scale to it.
        total *= 4.0 * PI / total_weight;
        float band = me == 0u ? 1.0 : (me < 4u ? 2.0 / 3.0 : 0.25);
        irradiance_sh[me] = vec4(total * band, 0.0);
    }
}
