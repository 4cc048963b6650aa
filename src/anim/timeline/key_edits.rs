//! Edits of the keys: whole keyframes and some nodes' keys set, unkeyed
//! and moved in time, a key's shape, and the camera's keys.

use std::sync::Arc;

use super::Timeline;
use super::error::TimelineError;
use super::keyframe::Keyframe;
use crate::anim::curve::{Interpolation, KeyShape};
use crate::anim::scene::Transform;
use crate::anim::stage_spec::CameraSpec;

impl Timeline {
    /// Adds a keyframe, or replaces the one at the same frame. A node with
    /// morph targets that had no key there gets its weights' value there
    /// when played linearly (see [`Self::set_keyframe_in`]).
    pub fn set_keyframe(
        &mut self,
        frame: u32,
        transforms: Vec<Transform>,
    ) -> Result<(), TimelineError> {
        self.set_keyframe_in(frame, transforms, Interpolation::Linear)
    }

    /// [`Self::set_keyframe`], new keys' morph target weights as `mode`
    /// plays them there (what a player of that mode shows does not change).
    pub fn set_keyframe_in(
        &mut self,
        frame: u32,
        transforms: Vec<Transform>,
        mode: Interpolation,
    ) -> Result<(), TimelineError> {
        if transforms.len() != self.scene.len() {
            return Err(TimelineError::WrongNodeCount {
                got: transforms.len(),
                want: self.scene.len(),
            });
        }
        if !transforms.iter().all(Transform::is_finite) {
            return Err(TimelineError::NotFinite(frame));
        }
        let mut key = Keyframe::new(transforms);
        // An animated camera stays keyed everywhere: a replaced keyframe
        // keeps its camera, a new one gets the camera's path at its frame.
        // ...and its keys keep their shapes. Morph target weights: those of
        // the node's key there, else their curve's linear value.
        key.camera = match self.frames.binary_search(&frame) {
            Ok(i) => {
                key.shapes = self.keys[i].shapes.clone();
                self.keys[i].camera
            }
            Err(_) => self.camera_at(frame, Interpolation::Linear),
        };
        if self.keys.first().is_some_and(|k| !k.weights.is_empty()) {
            key.weights = (0..self.scene.len())
                .map(|n| self.node_weights(n, frame, mode).into())
                .collect();
        }
        self.insert(frame, key);
        Ok(())
    }

    /// Puts `key` at `frame` (replacing any keyframe there).
    fn insert(&mut self, frame: u32, key: Keyframe) {
        let key = Arc::new(key);
        match self.frames.binary_search(&frame) {
            Ok(i) => self.keys[i] = key,
            Err(i) => {
                self.frames.insert(i, frame);
                self.keys.insert(i, key);
            }
        }
        self.length = self.length.max(frame + 1);
        self.reindex();
    }

    /// Keys some nodes at `frame` ("Key selected"): each `(node, transform)`
    /// goes into the keyframe there, which is made (holding only these
    /// nodes) where there is none. The other nodes' keys do not change. A
    /// node with morph targets not keyed there before gets its weights'
    /// value there played linearly (see [`Self::key_nodes_in`]).
    pub fn key_nodes(
        &mut self,
        frame: u32,
        keys: &[(usize, Transform)],
    ) -> Result<(), TimelineError> {
        self.key_nodes_in(frame, keys, Interpolation::Linear)
    }

    /// [`Self::key_nodes`], new keys' morph target weights as `mode` plays
    /// them there.
    pub fn key_nodes_in(
        &mut self,
        frame: u32,
        keys: &[(usize, Transform)],
        mode: Interpolation,
    ) -> Result<(), TimelineError> {
        if let Some(&(n, _)) = keys.iter().find(|(n, _)| *n >= self.scene.len()) {
            return Err(TimelineError::NoNode(n));
        }
        if !keys.iter().all(|(_, t)| t.is_finite()) {
            return Err(TimelineError::NotFinite(frame));
        }
        if keys.is_empty() {
            return Ok(());
        }
        let mut key = match self.frames.binary_search(&frame) {
            Ok(i) => (*self.keys[i]).clone(),
            Err(_) => {
                let rest = &self.keys[0];
                let mut key = Keyframe::new(rest.transforms.clone());
                key.weights = rest.weights.clone();
                key.held = Some(vec![false; self.scene.len()]);
                key.camera = self.camera_at(frame, Interpolation::Linear);
                key
            }
        };
        let fresh: Vec<(usize, Box<[f32]>)> = if self.has_morphs() {
            keys.iter()
                .filter(|&&(n, _)| !key.holds(n))
                .map(|&(n, _)| (n, self.node_weights(n, frame, mode).into()))
                .collect()
        } else {
            Vec::new()
        };
        for &(n, t) in keys {
            key.set(n, t);
        }
        for (n, w) in fresh {
            key.weights[n] = w;
        }
        self.insert(frame, key);
        Ok(())
    }

    /// Moves some of node `node`'s keys in time, all at once: each
    /// `(from, to)` takes its key at `from` to `to`. Its key at frame 0
    /// stays, and a frame where the node keeps another key is refused
    /// (nothing is overwritten); on a refusal nothing changes.
    pub fn move_node_keys(
        &mut self,
        node: usize,
        moves: &[(u32, u32)],
    ) -> Result<(), TimelineError> {
        if node >= self.scene.len() {
            return Err(TimelineError::NoNode(node));
        }
        let moves: Vec<(u32, u32)> = moves.iter().copied().filter(|(f, t)| f != t).collect();
        let mut keys = Vec::with_capacity(moves.len());
        for &(from, _) in &moves {
            if from == 0 {
                return Err(TimelineError::MoveFrameZero);
            }
            match self.keyframe(from) {
                Some(k) if k.holds(node) => {
                    keys.push((k.transforms[node], k.shape(node), k.weights(node).to_vec()))
                }
                _ => return Err(TimelineError::NoNodeKey { node, frame: from }),
            }
        }
        let leaving: Vec<u32> = moves.iter().map(|m| m.0).collect();
        let mut landing: Vec<u32> = Vec::with_capacity(moves.len());
        for &(_, to) in &moves {
            let kept = self.node_frames(node).contains(&to) && !leaving.contains(&to);
            if kept || landing.contains(&to) {
                return Err(TimelineError::NodeKeyExists { node, frame: to });
            }
            landing.push(to);
        }
        for &from in &leaving {
            self.unkey_nodes(from, &[node])?;
        }
        for (&(_, to), (t, shape, weights)) in moves.iter().zip(keys) {
            self.key_nodes(to, &[(node, t)])?;
            self.set_key_shape(to, node, shape)?;
            self.key_weights(to, node, &weights)?;
        }
        Ok(())
    }

    /// Takes some nodes' keys out of the keyframe at `frame`; the keyframe
    /// goes when it holds no node any more (and does not key the camera).
    /// Frame 0 keeps every node's key.
    pub fn unkey_nodes(&mut self, frame: u32, nodes: &[usize]) -> Result<(), TimelineError> {
        if frame == 0 {
            return Err(TimelineError::UnkeyFrameZero);
        }
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        if let Some(&n) = nodes.iter().find(|&&n| n >= self.scene.len()) {
            return Err(TimelineError::NoNode(n));
        }
        let len = self.scene.len();
        let key = Arc::make_mut(&mut self.keys[i]);
        for &n in nodes {
            key.set_shape(n, KeyShape::DEFAULT);
        }
        let held = key.held.get_or_insert_with(|| vec![true; len]);
        for &n in nodes {
            held[n] = false;
        }
        if held.iter().all(|&h| h) {
            key.held = None;
        }
        if !self.camera_keyed() && !(0..len).any(|n| self.keys[i].holds(n)) {
            self.frames.remove(i);
            self.keys.remove(i);
        }
        self.reindex();
        Ok(())
    }

    /// Gives node `node`'s key at `frame` a shape (tension, continuity,
    /// bias and hold for cubic mode; the hold also in linear mode).
    pub fn set_key_shape(
        &mut self,
        frame: u32,
        node: usize,
        shape: KeyShape,
    ) -> Result<(), TimelineError> {
        if !shape.is_valid() {
            return Err(TimelineError::BadShape);
        }
        let i = self.node_key(frame, node)?;
        Arc::make_mut(&mut self.keys[i]).set_shape(node, shape);
        self.reindex();
        Ok(())
    }

    /// Removes a keyframe. Frame 0 is refused, as is a frame with no keyframe.
    pub fn remove_keyframe(&mut self, frame: u32) -> Result<(), TimelineError> {
        if frame == 0 {
            return Err(TimelineError::RemoveFrameZero);
        }
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        self.frames.remove(i);
        self.keys.remove(i);
        self.reindex();
        Ok(())
    }

    /// Moves the keyframe at `from` to `to`. Frame 0 stays, and a frame that
    /// already has a keyframe is refused (nothing is overwritten by a drag).
    pub fn move_keyframe(&mut self, from: u32, to: u32) -> Result<(), TimelineError> {
        if from == 0 {
            return Err(TimelineError::MoveFrameZero);
        }
        let i = self
            .frames
            .binary_search(&from)
            .map_err(|_| TimelineError::NoKeyframe(from))?;
        if from == to {
            return Ok(());
        }
        if self.frames.binary_search(&to).is_ok() {
            return Err(TimelineError::KeyframeExists(to));
        }
        self.frames.remove(i);
        let key = self.keys.remove(i);
        let j = self.frames.binary_search(&to).unwrap_err();
        self.frames.insert(j, to);
        self.keys.insert(j, key);
        self.length = self.length.max(to + 1);
        self.reindex();
        Ok(())
    }

    /// Keys the camera at the keyframe at `frame`. Where the camera was not
    /// keyed yet, every other keyframe gets `elsewhere` (the still camera
    /// until now), so that it is keyed everywhere.
    pub fn key_camera(
        &mut self,
        frame: u32,
        camera: CameraSpec,
        elsewhere: CameraSpec,
    ) -> Result<(), TimelineError> {
        let i = self
            .frames
            .binary_search(&frame)
            .map_err(|_| TimelineError::NoKeyframe(frame))?;
        for (c, f) in [(&camera, frame), (&elsewhere, frame)] {
            c.check().map_err(|e| TimelineError::BadCamera(f, e))?;
        }
        if !self.camera_keyed() {
            for key in &mut self.keys {
                Arc::make_mut(key).camera = Some(elsewhere);
            }
        }
        Arc::make_mut(&mut self.keys[i]).camera = Some(camera);
        Ok(())
    }

    /// Stops keying the camera: no keyframe holds one any more.
    pub fn unkey_camera(&mut self) {
        if self.camera_keyed() {
            for key in &mut self.keys {
                Arc::make_mut(key).camera = None;
            }
        }
    }
}
