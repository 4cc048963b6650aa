//! What the graph editor shows of a node's keys: a key by its frame and
//! channel, and the node's keyed frames with their nine values.

use crate::anim::Channel;

/// A key of the shown node: its frame and channel.
pub type KeyId = (u32, Channel);

/// The shown node's keys: each keyed frame and the nine channels' values
/// there (as [`crate::app::editor::Editor::channel_keys`] gives them).
pub type Keys = [(u32, [f32; 9])];
