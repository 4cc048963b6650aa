#version 450
// The background: a gradient sky from the horizon colour to the zenith
// colour, a soft glow around the light, and below the horizon an endless
// floor in the ground colour (where the scene has one): lit by the light
// with the scene's shadows, ruled every unit, and fogged into the horizon
// like every surface (sky.glsl). Drawn after the meshes at depth 1, so it
// shades only empty pixels.
#include "common.glsl"
#include "sky.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

void main() {
    vec4 far = frame.inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 eye = frame.camera_pos.xyz;
    vec3 dir = normalize(far.xyz / far.w - eye);
    float up = dir.y;
    SkyLook s = SkyLook(frame.sky_zenith.rgb, frame.sky_horizon.rgb, frame.ground.rgb,
                        frame.light_pos.xyz, frame.light_color.rgb, frame.fog.xy);
    vec3 color = sky_above(s, dir, normalize(frame.light_pos.xyz - eye));
    bool has_floor = frame.sky_horizon.w > 0.5;
    float height = frame.ground.w;
    if (up < 0.0) {
        // Past any floor, far below the horizon: the ground colour.
        color = sky_below(s, up);
        if (has_floor && eye.y > height) {
            float t = (height - eye.y) / up;
            vec3 p = eye + dir * t;
            float lit = light_visibility_at(p, vec3(0.0, 1.0, 0.0));
            color = floor_color(s, p, t, fwidth(p.xz), lit);
        }
    }
    out_color = vec4(color, 1.0);
}
