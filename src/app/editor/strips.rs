//! Edits of the strip track: a strip added at a frame, moved, given a fade
//! or deleted; each one undo step that bakes the track into its clip and
//! plays it (the clips played as the editor plays them, linear or cubic).

use super::{EditError, Editor};
use crate::anim::strips::{strip_added, strip_faded, strip_moved, strip_removed};
use crate::app::history::MergeKey;

/// A change of the strip track; strips by their place in it.
#[derive(Clone, Debug, PartialEq)]
pub enum StripEdit {
    /// Clip `clip` from frame `start`.
    Add {
        clip: String,
        start: u32,
    },
    /// Strip `index` from frame `start` instead.
    Move {
        index: usize,
        start: u32,
    },
    /// Strip `index` fading in over `fade` frames (a drag of it is one step).
    Fade {
        index: usize,
        fade: u32,
    },
    Delete(usize),
}

impl Editor {
    pub(super) fn edit_strips(&mut self, edit: StripEdit) -> Result<(), EditError> {
        let track = &self.doc().strips;
        let name = |i: usize| track.get(i).map_or(String::new(), |s| s.clip.clone());
        let mut merge = None;
        let (strips, label) = match edit {
            StripEdit::Add { clip, start } => (
                strip_added(track, &clip, start)?,
                format!("Add strip {clip} at frame {start}"),
            ),
            StripEdit::Move { index, start } => (
                strip_moved(track, index, start)?,
                format!("Move strip {} to frame {start}", name(index)),
            ),
            StripEdit::Fade { index, fade } => {
                merge = track.get(index).map(|s| MergeKey::StripFade(s.start));
                (
                    strip_faded(track, index, fade)?,
                    format!("Fade strip {} in over {fade} frames", name(index)),
                )
            }
            StripEdit::Delete(index) => (
                strip_removed(track, index)?,
                format!("Delete strip {}", name(index)),
            ),
        };
        let mode = self.playback.mode;
        self.history.edit(merge, |s| {
            s.doc_mut().set_strips(strips, mode)?;
            s.overrides.clear();
            Ok::<_, EditError>(label)
        })
    }
}
