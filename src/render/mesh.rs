//! The shapes' geometry (see [`crate::geometry`]) uploaded once to one
//! device-local vertex buffer and one index buffer.

use ash::vk;

use super::context::Context;
use super::error::Result;
use super::memory::Buffer;
use crate::geometry::{self, Vertex};
use crate::material::Shape;

/// Where one shape lies in the shared buffers.
#[derive(Clone, Copy, Debug)]
pub struct MeshRange {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
}

/// Every shape, uploaded once to device-local memory.
pub struct Meshes {
    pub vertices: Buffer,
    pub indices: Buffer,
    ranges: [MeshRange; Shape::ALL.len()],
}

impl Meshes {
    pub fn new(ctx: &Context) -> Result<Meshes> {
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let ranges = Shape::ALL.map(|shape| {
            let g = geometry::shape(shape);
            let r = MeshRange {
                first_index: indices.len() as u32,
                index_count: g.indices.len() as u32,
                vertex_offset: vertices.len() as i32,
            };
            vertices.extend_from_slice(&g.vertices);
            indices.extend_from_slice(&g.indices);
            r
        });
        let vertex_bytes: Vec<u8> = vertices
            .iter()
            .flat_map(|v| {
                v.position
                    .iter()
                    .chain(&v.normal)
                    .flat_map(|f| f.to_le_bytes())
            })
            .collect();
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vertices = Buffer::device_local(
            ctx,
            &vertex_bytes,
            vk::BufferUsageFlags::VERTEX_BUFFER,
            "mesh vertices",
        )?;
        let indices = match Buffer::device_local(
            ctx,
            &index_bytes,
            vk::BufferUsageFlags::INDEX_BUFFER,
            "mesh indices",
        ) {
            Ok(b) => b,
            Err(e) => {
                vertices.destroy(ctx);
                return Err(e);
            }
        };
        Ok(Meshes {
            vertices,
            indices,
            ranges,
        })
    }

    pub fn range(&self, shape: Shape) -> MeshRange {
        self.ranges[shape as usize]
    }

    pub fn destroy(self, ctx: &Context) {
        self.vertices.destroy(ctx);
        self.indices.destroy(ctx);
    }
}
