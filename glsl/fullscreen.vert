#version 450
// One triangle that covers the viewport, at the far plane (depth 1): the sky
// draws behind everything, and the tone-mapping pass reads its pixels.
// v_ndc: the point in normalised device coordinates.
layout(location = 0) out vec2 v_ndc;

void main() {
    vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2)) * 2.0 - 1.0;
    v_ndc = p;
    gl_Position = vec4(p, 1.0, 1.0);
}
