//! The binary buffer being built: its views (each 4-byte aligned) and
//! accessors; and the packing of a document's glTF and its buffer into a
//! `.gltf` file (the buffer a base64 data URI) or a `.glb` file.

use std::borrow::Cow;

use base64::Engine;

use super::schema::{
    ARRAY_BUFFER, Accessor, Buffer, ELEMENT_ARRAY_BUFFER, FLOAT, Root, UNSIGNED_INT,
    UNSIGNED_SHORT, View,
};

/// The accessors, buffer views and bytes being built.
#[derive(Default)]
pub(super) struct Builder {
    pub(super) bin: Vec<u8>,
    pub(super) views: Vec<View>,
    pub(super) accessors: Vec<Accessor>,
}

impl Builder {
    pub(super) fn view(
        &mut self,
        bytes: impl Iterator<Item = [u8; 4]>,
        target: Option<u32>,
    ) -> usize {
        // Every view starts 4-byte aligned, as f32 and u32 accessors need.
        let offset = self.bin.len();
        for b in bytes {
            self.bin.extend_from_slice(&b);
        }
        self.views.push(View {
            buffer: 0,
            byte_offset: offset,
            byte_length: self.bin.len() - offset,
            target,
        });
        self.views.len() - 1
    }

    /// An accessor of `width`-component float elements (SCALAR, VEC3, VEC4),
    /// with min and max when `bounds` (positions and animation inputs need them).
    pub(super) fn floats(
        &mut self,
        data: &[f32],
        width: usize,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let view = self.view(data.iter().map(|f| f.to_le_bytes()), target);
        let kind = match width {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            4 => "VEC4",
            16 => "MAT4",
            _ => unreachable!("only scalars, VEC2, VEC3, VEC4 and MAT4 are written"),
        };
        let mut a = Accessor {
            buffer_view: view,
            component_type: FLOAT,
            count: data.len() / width,
            kind,
            min: None,
            max: None,
        };
        if bounds {
            let mut lo = vec![f32::MAX; width];
            let mut hi = vec![f32::MIN; width];
            for e in data.chunks(width) {
                for k in 0..width {
                    lo[k] = lo[k].min(e[k]);
                    hi[k] = hi[k].max(e[k]);
                }
            }
            a.min = Some(lo);
            a.max = Some(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// A JOINTS_0 accessor: four unsigned shorts per vertex.
    pub(super) fn joints(&mut self, data: impl Iterator<Item = [u16; 4]>) -> usize {
        let mut count = 0;
        let words = data.flat_map(|j| {
            count += 1;
            let b = j.map(u16::to_le_bytes);
            [
                [b[0][0], b[0][1], b[1][0], b[1][1]],
                [b[2][0], b[2][1], b[3][0], b[3][1]],
            ]
        });
        let view = self.view(words, Some(ARRAY_BUFFER));
        self.accessors.push(Accessor {
            buffer_view: view,
            component_type: UNSIGNED_SHORT,
            count,
            kind: "VEC4",
            min: None,
            max: None,
        });
        self.accessors.len() - 1
    }

    pub(super) fn indices(&mut self, data: &[u32]) -> usize {
        let view = self.view(
            data.iter().map(|i| i.to_le_bytes()),
            Some(ELEMENT_ARRAY_BUFFER),
        );
        self.accessors.push(Accessor {
            buffer_view: view,
            component_type: UNSIGNED_INT,
            count: data.len(),
            kind: "SCALAR",
            min: None,
            max: None,
        });
        self.accessors.len() - 1
    }

    /// The one buffer the views point into; none when nothing was written.
    /// Views start 4-byte aligned, so the buffer is a multiple of 4 long, as
    /// GLB requires of its chunk.
    pub(super) fn buffers(&self) -> Vec<Buffer> {
        if self.bin.is_empty() {
            Vec::new()
        } else {
            vec![Buffer {
                byte_length: self.bin.len(),
                uri: None,
            }]
        }
    }
}

/// A `.gltf` file: the JSON, with the buffer embedded as a base64 data URI.
pub(super) fn gltf_file(mut root: Root, bin: &[u8]) -> Vec<u8> {
    if let Some(b) = root.buffers.first_mut() {
        let data = base64::engine::general_purpose::STANDARD.encode(bin);
        b.uri = Some(format!("data:application/octet-stream;base64,{data}"));
    }
    let mut out = serde_json::to_vec(&root).expect("glTF serialises");
    out.push(b'\n');
    out
}

/// A `.glb` file: the JSON and the buffer in one binary container.
pub(super) fn glb_file(root: &Root, bin: Vec<u8>) -> Vec<u8> {
    let json = serde_json::to_vec(root).expect("glTF serialises");
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0, // to_vec works the length out itself
        },
        json: Cow::Owned(json),
        bin: (!bin.is_empty()).then_some(Cow::Owned(bin)),
    };
    glb.to_vec().expect("writing to memory does not fail")
}
