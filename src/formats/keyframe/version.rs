//! What a keyframe file says it is: the name of its format and its versions,
//! and the limits that every version keeps.

pub const FORMAT: &str = "inbetween-keyframes";
/// The newest version this build reads and writes; it reads every older one.
/// Version 8: the strip track (`strips`: clips in sequence, crossfading);
/// written only when the document has strips.
pub const VERSION: u64 = 8;
/// Version 7: a node's mesh may have an alpha mode (glTF's alphaMode), and
/// a mesh vertex colours, the pbr shader's metal/rough, occlusion and
/// emissive maps, and a texture as the JPEG it came from; written only
/// when the document has one of them.
pub const VERSION_7: u64 = 7;
/// Version 6: a mesh may have morph targets (and a node's key their
/// weights) and a normal map with tangents; written only when a mesh has
/// one of them.
pub const VERSION_6: u64 = 6;
/// Version 5: a mesh may have texture coordinates and a base-colour
/// texture; written only when one does.
pub const VERSION_5: u64 = 5;
/// Version 4: a keyframe after frame 0 may hold some of the nodes (keys per
/// node); written only when one does.
pub const VERSION_4: u64 = 4;
/// The version with skins and clips, where every keyframe holds every node;
/// still written when every keyframe does.
pub const VERSION_3: u64 = 3;
/// The version with the scene's own meshes but no skins, still written when
/// no mesh has a skin.
pub const VERSION_2: u64 = 2;
/// The version without the scene's own meshes, still written when there are none.
pub const VERSION_1: u64 = 1;
/// Frames above this are refused (about 39 days at 30 fps).
pub const MAX_FRAME: u64 = 100_000_000;
/// How deep JSON arrays and objects may nest: serde_json's limit, which
/// keeps a hostile file from exhausting the stack. Nodes nest two levels per
/// generation (the node and its "children"), so a hierarchy can be about 60
/// generations deep; saving refuses anything deeper, so that every saved
/// file loads again.
pub const MAX_NESTING: usize = 127;
