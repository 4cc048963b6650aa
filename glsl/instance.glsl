// For vertex shaders: what a draw is, when it is one of a batch or skinned.
// A batched (instanced) draw pushes a model matrix whose [3][3] is 0, which
// no model matrix has, and its nodes' model matrices and parameters sit in
// the frame's instance buffer at gl_InstanceIndex (first instance +
// instance). A skinned draw pushes [3][3] = 2: [0][0] is the first of its
// joint matrices, and the vertex's influence is at gl_VertexIndex + [0][1].
// A single draw reads its push constants, as before.
#include "common.glsl"

bool batched() {
    return pc.model[3][3] == 0.0;
}

bool skinned() {
    return pc.model[3][3] == 2.0;
}

// Linear blend skinning (glTF 2.0 3.7.3): the vertex's joint matrices mixed
// by its weights; src/anim/pose.rs does the same on the CPU.
mat4 skin_matrix() {
    uint first = uint(pc.model[0][0]);
    Influence v = influences[gl_VertexIndex + int(pc.model[0][1])];
    return v.weights.x * joints[first + v.joints.x]
         + v.weights.y * joints[first + v.joints.y]
         + v.weights.z * joints[first + v.joints.z]
         + v.weights.w * joints[first + v.joints.w];
}

// Model space to world for this vertex.
mat4 draw_model() {
    if (skinned()) {
        return skin_matrix();
    }
    return batched() ? instances[gl_InstanceIndex].model : pc.model;
}
