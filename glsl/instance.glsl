// For vertex shaders: what a draw is, when it is one of a batch. A batched
// (instanced) draw pushes a model matrix whose [3][3] is 0, which no model
// matrix has, and its nodes' model matrices and parameters sit in the frame's
// instance buffer at gl_InstanceIndex (first instance + instance). A single
// draw reads its push constants, as before.
#include "common.glsl"

bool batched() {
    return pc.model[3][3] == 0.0;
}

mat4 draw_model() {
    return batched() ? instances[gl_InstanceIndex].model : pc.model;
}
