#version 450
// Evaluates ibl.glsl's functions at the points a test asks for and writes
// what they return: the API a material shader calls, run on the device
// against the renderer's own environment (src/render/environment/probe.rs).
#include "common.glsl"
#include "ibl.glsl"

layout(local_size_x = 16, local_size_y = 1, local_size_z = 1) in;

// One question and its answers.
struct Probe {
    vec4 normal;   // xyz: n; w: roughness
    vec4 view;     // xyz: v
    vec4 f0;       // rgb
    vec4 specular; // out: ibl_specular(n, v, f0, roughness)
    vec4 diffuse;  // out: ibl_diffuse(n)
    vec4 lut;      // out: xy brdf_lut(n.v, roughness); z: n.v
    vec4 radiance; // out: ibl_radiance(n, roughness)
};
layout(std430, set = 1, binding = 0) buffer Probes {
    Probe probes[];
};

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(probes.length())) {
        return;
    }
    vec3 n = probes[i].normal.xyz;
    float roughness = probes[i].normal.w;
    vec3 v = probes[i].view.xyz;
    float n_dot_v = clamp(dot(n, v), 1e-4, 1.0);
    probes[i].specular = vec4(ibl_specular(n, v, probes[i].f0.rgb, roughness), 0.0);
    probes[i].diffuse = vec4(ibl_diffuse(n), 0.0);
    probes[i].lut = vec4(brdf_lut(n_dot_v, roughness), n_dot_v, 0.0);
    probes[i].radiance = vec4(ibl_radiance(n, roughness), 0.0);
}
