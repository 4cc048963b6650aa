#version 450
// Clouds (spec §3.3): like fire but calmer: no recursive sampling; two noise
// lookups drifting in different directions blend so the clouds evolve as well
// as move; the cloud pattern is the diffuse colour, lit from the light position.
// params: sky, speed, cloud, scale, coverage, softness
#include "shading.glsl"

void main() {
    vec3 sky = COLOR_A;
    vec3 cloud = COLOR_B;
    float speed = SCALAR_0;
    float scale = SCALAR_1;
    float coverage = SCALAR_2;
    float softness = SCALAR_3;

    float t = shader_time() * speed;
    vec3 p = v_model * scale * 0.4;
    float a = fbm(noise_aa(p + vec3(t, 0.0, t * 0.5)));
    float b = fbm(noise_aa(p.zxy * 1.7 + vec3(0.0, t * 0.8, -t * 0.3)));
    float density = mix(a, b, 0.35 + 0.15 * sin(t * 2.0));
    float edge = 1.0 - coverage;
    float c = smoothstep(edge - softness * 0.5, edge + softness * 0.5, density);
    emit(diffuse(mix(sky, cloud, c)));
}
