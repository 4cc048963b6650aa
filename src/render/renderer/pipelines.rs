//! The renderer's pipelines: what each is made from (its recipe, from the
//! settings and the output's format), all of them built at start-up, and a
//! material's rebuilt from edited SPIR-V while frames are in flight.

use ash::vk;

use super::Renderer;
use super::deletion::Garbage;
use crate::common::material::{Pass, Shader};
use crate::render::context::Context;
use crate::render::error::Result;
use crate::render::guard::Guard;
use crate::render::pipeline::{
    Blending, PassFormat, Recipe, compute_pipeline, graphics_pipeline, graphics_pipelines,
    material_name,
};
use crate::render::shaders;
use crate::render::targets::{DEPTH_FORMAT, HDR_FORMAT};

impl Renderer {
    /// The scene pass's formats.
    pub(super) fn scene_format(&self) -> PassFormat {
        PassFormat {
            color: Some(if self.settings.hdr {
                HDR_FORMAT
            } else {
                self.output_format
            }),
            depth: Some(DEPTH_FORMAT),
            samples: self.samples,
        }
    }

    /// The flame pass: onto the resolved picture, one sample, no depth.
    pub(super) fn flame_format(&self) -> PassFormat {
        PassFormat {
            depth: None,
            samples: vk::SampleCountFlags::TYPE_1,
            ..self.scene_format()
        }
    }

    /// The recipe of a material shader's pipeline, from its fragment SPIR-V.
    pub(super) fn material_recipe<'a>(
        &self,
        shader: Shader,
        name: &'a str,
        frag: &'a [u8],
    ) -> Recipe<'a> {
        if shader.pass() == Pass::Volume {
            Recipe {
                name,
                vertex: shaders::FLAME_VERT,
                fragment: Some(frag),
                meshes: true,
                normals: true,
                pass: self.flame_format(),
                depth_test: None,
                depth_write: false,
                blending: Blending::Add,
                alpha_to_coverage: false,
                alpha_mode: 0,
                depth_bias: false,
            }
        } else {
            Recipe::material(name, frag, self.scene_format())
        }
    }

    /// The recipes of pbr's masked and blended pipelines (glTF's MASK and
    /// BLEND), from its fragment SPIR-V: a mask cuts its fragments, or
    /// under MSAA covers the samples its alpha says; a blend is laid over
    /// the opaque scene, depth-tested but not written.
    fn alpha_recipes<'a>(&self, names: &'a [String; 2], frag: &'a [u8]) -> [Recipe<'a>; 2] {
        let msaa = self.samples != vk::SampleCountFlags::TYPE_1;
        let material = |name| Recipe::material(name, frag, self.scene_format());
        [
            Recipe {
                alpha_to_coverage: msaa,
                alpha_mode: if msaa { 3 } else { 1 },
                ..material(&names[0])
            },
            Recipe {
                blending: Blending::Over,
                depth_write: false,
                alpha_mode: 2,
                ..material(&names[1])
            },
        ]
    }

    /// Every pipeline: one per material shader, pbr's masked and blended
    /// ones, the sky, the shadow map's depth (and a masked caster's), the
    /// tone map (and its upscaling form), and bloom.
    pub(super) fn build_pipelines(&mut self, ctx: &Context) -> Result<()> {
        let names: Vec<String> = Shader::ALL.iter().map(|&s| material_name(s)).collect();
        let mut recipes: Vec<Recipe> = Shader::ALL
            .iter()
            .zip(&names)
            .map(|(&s, name)| self.material_recipe(s, name, shaders::fragment(s)))
            .collect();
        let alpha_names = alpha_names(Shader::Pbr);
        recipes.extend(self.alpha_recipes(&alpha_names, shaders::fragment(Shader::Pbr)));
        recipes.extend(self.pass_recipes());
        let mut made = graphics_pipelines(ctx, self.layouts.pipeline, &recipes)?;
        self.pipelines.volume_upsample = made.pop().expect("made");
        self.pipelines.upscale = made.pop().expect("made");
        self.pipelines.tonemap = made.pop().expect("made");
        self.pipelines.shadow_masked = made.pop().expect("made");
        self.pipelines.shadow = made.pop().expect("made");
        self.pipelines.sky = made.pop().expect("made");
        self.pipelines.blended = made.pop().expect("made");
        self.pipelines.masked = made.pop().expect("made");
        self.pipelines.materials = made;
        self.pipelines.bloom =
            compute_pipeline(ctx, self.layouts.bloom, shaders::BLOOM_COMP, "bloom")?;
        Ok(())
    }

    /// The recipes of the passes' own pipelines, in this order: the sky,
    /// the shadow map, a masked caster's, the tone map, the tone map scaled
    /// up, the volumes' upsample.
    fn pass_recipes(&self) -> Vec<Recipe<'static>> {
        let mut recipes = vec![
            Recipe {
                name: "sky",
                vertex: shaders::FULLSCREEN_VERT,
                fragment: Some(shaders::SKY_FRAG),
                meshes: false,
                normals: false,
                pass: self.scene_format(),
                depth_test: Some(vk::CompareOp::LESS_OR_EQUAL),
                depth_write: false,
                blending: Blending::Replace,
                alpha_to_coverage: false,
                alpha_mode: 0,
                depth_bias: false,
            },
            Recipe {
                name: "shadow",
                vertex: shaders::SHADOW_VERT,
                fragment: None,
                meshes: true,
                normals: false,
                pass: PassFormat {
                    color: None,
                    depth: Some(DEPTH_FORMAT),
                    samples: vk::SampleCountFlags::TYPE_1,
                },
                depth_test: Some(vk::CompareOp::LESS),
                depth_write: true,
                blending: Blending::Replace,
                alpha_to_coverage: false,
                alpha_mode: 0,
                depth_bias: true,
            },
        ];
        // A masked caster's: the same, cutting its holes (glsl/shadow_mask.frag).
        recipes.push(Recipe {
            name: "shadow, masked",
            vertex: shaders::SHADOW_MASK_VERT,
            fragment: Some(shaders::SHADOW_MASK_FRAG),
            ..recipes[1]
        });
        for (name, fragment) in [
            ("tone mapping", shaders::TONEMAP_FRAG),
            ("tone mapping, scaled up", shaders::UPSCALE_FRAG),
        ] {
            recipes.push(Recipe {
                name,
                vertex: shaders::FULLSCREEN_VERT,
                fragment: Some(fragment),
                meshes: false,
                normals: false,
                pass: PassFormat {
                    color: Some(self.output_format),
                    depth: None,
                    samples: vk::SampleCountFlags::TYPE_1,
                },
                depth_test: None,
                depth_write: false,
                blending: Blending::Replace,
                alpha_to_coverage: false,
                alpha_mode: 0,
                depth_bias: false,
            });
        }
        recipes.push(Recipe {
            name: "volume upsample",
            vertex: shaders::FULLSCREEN_VERT,
            fragment: Some(shaders::VOLUME_UPSAMPLE_FRAG),
            meshes: false,
            normals: false,
            pass: self.flame_format(),
            depth_test: None,
            depth_write: false,
            blending: Blending::Add,
            alpha_to_coverage: false,
            alpha_mode: 0,
            depth_bias: false,
        });
        recipes
    }

    /// Swaps a material shader's pipeline for one built from new fragment
    /// SPIR-V (a shader edited while the program runs). On failure the old
    /// pipeline keeps drawing; the old one is destroyed once every frame
    /// that used it has finished.
    pub fn replace_material(
        &mut self,
        ctx: &Context,
        shader: Shader,
        fragment: &[u8],
    ) -> Result<()> {
        let name = format!("{} (edited)", material_name(shader));
        let layout = self.layouts.pipeline;
        let recipe = self.material_recipe(shader, &name, fragment);
        let opaque = graphics_pipeline(ctx, layout, &recipe)?;
        // SAFETY: a fresh pipeline no submission uses; destroyed by the guard if a variant
        // below fails to build.
        let opaque = unsafe { Guard::new(ctx, opaque) };
        let variants = if shader.has_alpha() {
            let names = alpha_names(shader).map(|n| format!("{n} (edited)"));
            let [masked, blended] = self.alpha_recipes(&names, fragment);
            let masked = graphics_pipeline(ctx, layout, &masked)?;
            // SAFETY: as the opaque one's.
            let masked = unsafe { Guard::new(ctx, masked) };
            let blended = graphics_pipeline(ctx, layout, &blended)?;
            Some((masked.keep(), blended))
        } else {
            None
        };
        let p = &mut self.pipelines;
        let mut old = vec![std::mem::replace(
            &mut p.materials[shader as usize],
            opaque.keep(),
        )];
        if let Some((masked, blended)) = variants {
            old.push(std::mem::replace(&mut p.masked, masked));
            old.push(std::mem::replace(&mut p.blended, blended));
        }
        self.forget_pictures();
        for p in old {
            self.deletion.retire(ctx, Garbage::Pipeline(p));
        }
        Ok(())
    }
}

/// The names of a shader's masked and blended pipelines.
fn alpha_names(shader: Shader) -> [String; 2] {
    let name = material_name(shader);
    [format!("{name}, masked"), format!("{name}, blended")]
}
