#version 450
// Clouds (spec §3.3): like fire but calmer: no recursive sampling; two noise
// lookups drifting in different directions blend so the clouds evolve as well
// as move; the cloud pattern is the diffuse colour, lit from the light position.
// @param sky color 0.25 0.5 0.9 "colour between clouds"
// @param speed scalar 0 1 0.08 "how fast the clouds drift and evolve"
// @param cloud color 1 1 1 "cloud colour"
// @param scale scalar 0.1 4 1 "cloud size (noise frequency)"
// @param coverage scalar 0 1 0.5 "share of the sky under cloud"
// @param softness scalar 0.01 1 0.25 "width of the cloud edges"
// @param seed
#include "shading.glsl"
#include "params"

void main() {
    vec3 sky = P_sky;
    vec3 cloud = P_cloud;
    float speed = P_speed;
    float scale = P_scale;
    float coverage = P_coverage;
    float softness = P_softness;

    float t = shader_time() * speed;
    vec3 p = v_model * scale * 0.4;
    float a = fbm(noise_aa(p + vec3(t, 0.0, t * 0.5)));
    float b = fbm(noise_aa(p.zxy * 1.7 + vec3(0.0, t * 0.8, -t * 0.3)));
    float density = mix(a, b, 0.35 + 0.15 * sin(t * 2.0));
    float edge = 1.0 - coverage;
    float c = smoothstep(edge - softness * 0.5, edge + softness * 0.5, density);
    emit(diffuse(mix(sky, cloud, c)));
}
