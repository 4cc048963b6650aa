#version 450
// The background: a gradient sky from the horizon colour to the zenith
// colour, a soft glow around the light, and below the horizon an endless
// floor in the ground colour (where the scene has one): lit by the light
// with the scene's shadows, ruled every unit, and fogged into the horizon
// like every surface. Drawn after the meshes at depth 1, so it shades only
// empty pixels.
#include "common.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

// Faint lines every unit and stronger ones every five, anti-aliased by
// their footprint and faded where they get finer than a pixel.
float grid(vec2 p) {
    float lines = 0.0;
    for (int i = 0; i < 2; i++) {
        float scale = i == 0 ? 1.0 : 0.2;
        vec2 q = p * scale;
        vec2 w = fwidth(q);
        vec2 d = abs(fract(q - 0.5) - 0.5) / max(w, vec2(1e-6));
        float line = 1.0 - min(min(d.x, d.y), 1.0);
        float fade = 1.0 - smoothstep(0.15, 0.5, max(w.x, w.y));
        lines = max(lines, line * fade * (i == 0 ? 0.35 : 0.6));
    }
    return lines;
}

void main() {
    vec4 far = frame.inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 eye = frame.camera_pos.xyz;
    vec3 dir = normalize(far.xyz / far.w - eye);
    float up = dir.y;
    vec3 color = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, pow(clamp(up, 0.0, 1.0), 0.55));
    vec3 to_light = normalize(frame.light_pos.xyz - eye);
    float glow = pow(max(dot(dir, to_light), 0.0), 24.0);
    color += frame.light_color.rgb * glow * 0.25;

    bool has_floor = frame.sky_horizon.w > 0.5;
    float height = frame.ground.w;
    if (up < 0.0) {
        // Past any floor, far below the horizon: the ground colour.
        vec3 below = mix(frame.sky_horizon.rgb, frame.ground.rgb, smoothstep(0.0, 0.12, -up));
        color = below;
        if (has_floor && eye.y > height) {
            float t = (height - eye.y) / up;
            vec3 p = eye + dir * t;
            vec3 n = vec3(0.0, 1.0, 0.0);
            vec3 l = normalize(frame.light_pos.xyz - p);
            float lit = max(dot(n, l), 0.0) * light_visibility_at(p, n);
            vec3 sky = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, 0.5);
            vec3 albedo = frame.ground.rgb * (1.0 - 0.35 * grid(p.xz));
            vec3 floor_color = albedo * (sky * 0.45 + frame.light_color.rgb * lit);
            float f = smoothstep(frame.fog.x, frame.fog.y, t);
            color = mix(floor_color, frame.sky_horizon.rgb, f);
        }
    }
    out_color = vec4(color, 1.0);
}
