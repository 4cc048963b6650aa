#version 450
// Depth from the point light, for the shadow map: the mesh seen through the
// light's projection (FrameUniforms.shadow). No fragment shader.
#include "instance.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = frame.shadow * draw_model() * vec4(morphed(in_position, false), 1.0);
}
