// For vertex shaders: what a draw is, when it is one of a batch or skinned.
// A batched (instanced) draw pushes a model matrix whose [3][3] is 0, which
// no model matrix has, and its nodes' model matrices and parameters sit in
// the frame's instance buffer at gl_InstanceIndex (first instance +
// instance). A deformed (skinned or morphed) draw pushes [3][3] = 2: [0][0]
// is the first of its joint matrices; skinned ([0][2] = 1), the vertex's
// influence is at gl_VertexIndex + [0][1], else joint [0][0] is its model
// matrix; morphed, [0][3] targets, their weights from joint slot [1][0]
// on (16 floats a slot), target t's offsets of the vertex in record
// gl_VertexIndex + [1][1] + t * [1][2] of the influences buffer
// (src/render/layout.rs, PushConstants::deformed). A single draw reads its
// push constants, as before.
#include "common.glsl"

bool batched() {
    return pc.model[3][3] == 0.0;
}

bool deformed() {
    return pc.model[3][3] == 2.0;
}

// The vertex's position (normal: false) or normal (true) moved by the
// draw's morph targets at their weights: v + sum of w_t * offset_t, in
// target order, as src/common/geometry.rs (Morph::apply) does it on the CPU.
vec3 morphed(vec3 v, bool normal) {
    uint count = deformed() ? uint(pc.model[0][3]) : 0u;
    uint slot = uint(pc.model[1][0]);
    int record = gl_VertexIndex + int(pc.model[1][1]);
    uint stride = uint(pc.model[1][2]);
    for (uint t = 0u; t < count; t++) {
        uint k = t % 16u;
        float w = joints[slot + t / 16u][k / 4u][k % 4u];
        if (w != 0.0) {
            Influence r = influences[record + int(t * stride)];
            v += w * (normal ? r.weights.xyz : uintBitsToFloat(r.joints.xyz));
        }
    }
    return v;
}

// Linear blend skinning (glTF 2.0 3.7.3): the vertex's joint matrices mixed
// by its weights; src/anim/pose/morphs.rs does the same on the CPU.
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
    if (deformed()) {
        return pc.model[0][2] == 1.0 ? skin_matrix() : joints[uint(pc.model[0][0])];
    }
    return batched() ? instances[gl_InstanceIndex].model : pc.model;
}
