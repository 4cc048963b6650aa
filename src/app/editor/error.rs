//! Why an edit was refused: the status line says it, and nothing changed.

use crate::anim::strips::StripError;
use crate::anim::{ClipError, SceneError, TimelineError};
use crate::common::material::ParamError;

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditError {
    #[error(transparent)]
    Timeline(#[from] TimelineError),
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Clip(#[from] ClipError),
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Strips(#[from] StripError),
    #[error("there is no node {0}")]
    NoNode(usize),
    #[error("node {0} has no mesh")]
    NoMesh(usize),
    #[error("a transform must be finite numbers")]
    NotFinite,
    #[error("the scene needs at least one node")]
    LastNode,
    #[error("`{0}` keeps its name: a node needs a name")]
    EmptyName(String),
    #[error("`{old}` keeps its name: another node is called `{name}`")]
    NameTaken { old: String, name: String },
    #[error("`{node}` cannot move under `{parent}`, which is inside it")]
    IntoItself { node: String, parent: String },
    #[error("`{0}` has no parent: IK turns the joints above a node")]
    NoChain(String),
    #[error("select a node to key it")]
    NothingSelected,
    #[error("no pose copied yet: Pose > Copy pose first")]
    NothingCopied,
    #[error("the camera is not animated")]
    CameraNotAnimated,
    #[error("the animation has a keyframe at frame {last}: it is at least {min} frames long")]
    TooShort { last: u32, min: u32 },
}
