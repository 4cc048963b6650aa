#version 450
// Fire (spec §3.2): model-space position samples the noise volume; a first
// lookup displaces the second (recursive sampling, noise(p + noise(p))) for
// turbulence; the octaves are summed with abs() creases; the result picks
// between FireColor2 (cool edge) and FireColor1 (hot core), white-hot above,
// as light above 1 for the tone mapper. It fades out in -y: black at model
// y = -1, fully visible at y = 1.
//
// Not a rigid scroll (which the spec warns against): the lookup rises, and
// two lookups drifting at different rates through the volume blend back and
// forth over time, while the distorting field turns slowly about the up
// axis, so tongues form, rise and die. Each object starts at its own place
// in the noise (its seed). With world_up, "up" is the world's +y seen from
// the object, so a tilted torch still flames upward.
// @param color1 color 1.0 0.85 0.25 "FireColor1: the hot core"
// @param speed scalar 0 4 0.6 "how fast the flames rise"
// @param color2 color 0.75 0.08 0.0 "FireColor2: the cooler edge"
// @param scale scalar 0.1 4 1 "noise frequency in model space"
// @param turbulence scalar 0 2 0.6 "strength of the recursive distortion"
// @param crease scalar 0 1 0.5 "where abs() folds the noise"
// @param intensity scalar 0.1 8 1.4 "brightness of the flame"
// @param world_up toggle off "flames rise toward the world's up, not the model's +y (off: the spec's model space)"
// @param seed
#include "shading.glsl"
#include "params"

void main() {
    vec3 color1 = P_color1;
    vec3 color2 = P_color2;
    float speed = P_speed;
    float scale = P_scale;
    float turbulence = P_turbulence;
    float crease = P_crease;
    float intensity = P_intensity;
    bool world_up = P_world_up;

    // Up, and the position along it: model y, or the world's up in model space.
    vec3 up = world_up ? normalize(inverse(mat3(pc.model)) * vec3(0.0, 1.0, 0.0)) : vec3(0.0, 1.0, 0.0);
    float h = dot(v_model, up);
    vec3 across = v_model - up * h;

    float t = shader_time() * speed;
    // Flames rise: the lookup slides down through the volume over time, and
    // the height is sampled at half rate so the tongues come out tall.
    vec3 p = (across + up * (h * 0.5 - t)) * scale * 0.4;
    // The distorting field turns slowly about the up axis (Rodrigues' formula).
    float a = t * 0.21;
    vec3 turned = p * cos(a) + cross(up, p) * sin(a) + up * dot(up, p) * (1.0 - cos(a));
    vec4 warp = noise_aa(turned * 0.6 + up * (t * 0.15));
    vec3 bend = (warp.rgb - 0.5) * turbulence;
    // Two lookups, one a little faster and elsewhere in the volume, blended
    // back and forth: what one shows fades out while the other fades in.
    float phase = fract(t * 0.3);
    float blend = abs(phase * 2.0 - 1.0);
    vec4 n1 = noise_aa(p + bend);
    vec4 n2 = noise_aa(p * 1.05 + bend + vec3(0.41, 0.13, 0.67) - up * (phase * 0.25));
    vec4 n = mix(n1, n2, blend);
    // Octaves folded at `crease` and summed: small along the creases, which
    // become the bright tongues; large between them, which go dark.
    float flame = clamp(1.0 - 2.0 * creased(n, crease), 0.0, 1.0);
    vec3 color = color2 * smoothstep(0.05, 0.45, flame);
    color = mix(color, color1, smoothstep(0.35, 0.85, flame));
    color += vec3(1.0, 0.95, 0.8) * smoothstep(0.8, 1.0, flame) * 1.2;
    // Fade out toward the bottom (black) from the top (full), quadratically
    // so that the lower part reads as dark and not as dim.
    float fade = clamp((h + 1.0) * 0.5, 0.0, 1.0);
    fade *= fade;
    emit(color * intensity * fade);
}
