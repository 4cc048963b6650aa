#version 450
// A lowered frame into the output: the scene was drawn smaller (the
// viewport lowered its resolution) and tone-mapped at that size; this
// scales it up into the view, bilinear (in linear light: the picture is
// sRGB), within the scene's rectangle. One lookup a pixel: the full-size
// pass of a lowered frame is as cheap as a pass can be. While a still frame
// is drawn band by band, the last lowered picture, kept, stands in for the
// bands not drawn yet.
#include "common.glsl"

layout(set = 1, binding = 3) uniform sampler2D lowered_color;

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

void main() {
    vec2 size = vec2(textureSize(lowered_color, 0));
    vec2 at = frame.lowered.xy
        + (gl_FragCoord.xy - frame.output_rect.xy) * frame.lowered.zw / frame.output_rect.zw;
    at = clamp(at, frame.lowered.xy + 0.5, frame.lowered.xy + frame.lowered.zw - 0.5);
    out_color = vec4(textureLod(lowered_color, at / size, 0.0).rgb, 1.0);
}
