#version 450
// Generates the tileable 3D Perlin gradient noise volume (spec §3.1): channel
// c has 2^c times the base number of lattice cells across the volume and
// amplitude 2^-c, stored around 0.5. Lattice coordinates wrap at the channel's
// period, so every channel tiles with the volume. Deterministic: the gradients
// come from an integer hash of the lattice point.
// Rows of 64 along x: CPU Vulkan (lavapipe) runs a workgroup's invocations in
// SIMD lanes, and neighbours along x share lattice cells.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(set = 0, binding = 0, rgba8) uniform writeonly image3D volume;

layout(push_constant) uniform Params {
    uint size;          // voxels along each axis
    uint base_cells;    // lattice cells across the volume for channel r
    uint seed;
} params;

// An integer hash of a lattice point (the "pcg3d" construction of Jarzynski
// and Olano, "Hash Functions for GPU Rendering", JCGT 2020).
uvec3 pcg3d(uvec3 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
    v ^= v >> 16u;
    v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
    return v;
}

// One of Perlin's twelve cube-edge gradients (Perlin 2002, "Improving Noise").
vec3 gradient(uvec3 cell, uint channel) {
    uint h = pcg3d(cell + uvec3(params.seed, channel * 7919u, channel * 104729u)).x % 12u;
    vec3 g = vec3(0.0);
    float s0 = (h & 1u) == 0u ? 1.0 : -1.0;
    float s1 = (h & 2u) == 0u ? 1.0 : -1.0;
    if (h < 4u) g = vec3(s0, s1, 0.0);
    else if (h < 8u) g = vec3(s0, 0.0, s1);
    else g = vec3(0.0, s0, s1);
    return g;
}

vec3 fade(vec3 t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Perlin gradient noise at p (in lattice units), wrapping every `period`
// cells (a power of two, so wrapping is a mask: integer division is slow on
// CPU Vulkan).
float perlin(vec3 p, uint period, uint channel) {
    uint wrap = period - 1u;
    vec3 i = floor(p);
    vec3 f = p - i;
    uvec3 c = uvec3(ivec3(i)) & wrap;
    vec3 u = fade(f);
    float v[8];
    for (int k = 0; k < 8; k++) {
        uvec3 o = uvec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        v[k] = dot(gradient((c + o) & wrap, channel), f - vec3(o));
    }
    float x00 = mix(v[0], v[1], u.x), x10 = mix(v[2], v[3], u.x);
    float x01 = mix(v[4], v[5], u.x), x11 = mix(v[6], v[7], u.x);
    return mix(mix(x00, x10, u.y), mix(x01, x11, u.y), u.z);
}

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (any(greaterThanEqual(id, uvec3(params.size)))) return;
    // voxel centres, so that REPEAT + linear filtering wraps seamlessly
    vec3 at = (vec3(id) + 0.5) / float(params.size);
    vec4 value;
    for (uint ch = 0u; ch < 4u; ch++) {
        uint cells = params.base_cells << ch;
        // 12-edge gradient noise peaks near ±0.87 (√3/2); scale it to about ±1.
        float n = perlin(at * float(cells), cells, ch) / 0.866;
        float amplitude = 0.5 / float(1u << ch);
        value[ch] = clamp(0.5 + amplitude * n, 0.0, 1.0);
    }
    imageStore(volume, ivec3(id), value);
}
