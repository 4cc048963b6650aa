#version 450
// The background: a gradient sky from the horizon colour to the zenith
// colour, the ground colour below the horizon, and a soft glow around the
// light. Drawn after the meshes at depth 1, so it shades only empty pixels.
#include "common.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

void main() {
    vec4 far = frame.inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 dir = normalize(far.xyz / far.w - frame.camera_pos.xyz);
    float up = dir.y;
    vec3 sky = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, pow(clamp(up, 0.0, 1.0), 0.55));
    // Below the horizon: the ground colour, blending in over a few degrees.
    vec3 ground = mix(frame.sky_horizon.rgb, frame.ground.rgb, smoothstep(0.0, 0.12, -up));
    vec3 color = up >= 0.0 ? sky : ground;
    vec3 to_light = normalize(frame.light_pos.xyz - frame.camera_pos.xyz);
    float glow = pow(max(dot(dir, to_light), 0.0), 24.0);
    color += frame.light_color.rgb * glow * 0.25;
    out_color = vec4(color, 1.0);
}
