//! Why a timeline edit was refused.

use crate::anim::scene::SceneError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimelineError {
    #[error("frame 0 is the first keyframe and cannot be removed")]
    RemoveFrameZero,
    #[error("there is no keyframe at frame {0}")]
    NoKeyframe(u32),
    #[error("a keyframe has {got} node transforms but the scene has {want} nodes")]
    WrongNodeCount { got: usize, want: usize },
    #[error("frame 0 holds every node: its keys cannot be removed")]
    UnkeyFrameZero,
    #[error("there is no node {0}")]
    NoNode(usize),
    #[error("tension, continuity and bias are numbers from -1 to 1")]
    BadShape,
    #[error("node {node} has no key at frame {frame}")]
    NoNodeKey { node: usize, frame: u32 },
    #[error("node {node} already has a key at frame {frame}")]
    NodeKeyExists { node: usize, frame: u32 },
    #[error("a transform at frame {0} is not finite")]
    NotFinite(u32),
    #[error("node {node} has {want} morph targets, so a key of it has {want} weights, not {got}")]
    WrongWeightCount {
        node: usize,
        got: usize,
        want: usize,
    },
    #[error("a morph target weight of node {node} at frame {frame} is not finite")]
    WeightNotFinite { node: usize, frame: u32 },
    #[error("fps must be a positive number, not {0}")]
    BadFps(f32),
    #[error("frame 0 is the first keyframe and stays where it is")]
    MoveFrameZero,
    #[error("there is already a keyframe at frame {0}")]
    KeyframeExists(u32),
    #[error("the camera at frame {0} is not a camera: {1}")]
    BadCamera(u32, &'static str),
    #[error(transparent)]
    Scene(#[from] SceneError),
}
