//! The trivial full-screen pass `bench` measures the frame against (shaders/debug/floor.wgsl):
//! a copy of one HDR image into another at the frame's size, timed like a pass.

use super::pipelines::{PipelineCache, PipelineId};
use super::targets::{Target, HDR_FORMAT};
use super::frame::Frame;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "floor",
    shader: "debug/floor.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[BindingDecl::new(0, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT)]],
};

pub struct FloorPass {
    pipeline: PipelineId,
    /// Source and destination at the last size timed.
    targets: Option<((u32, u32), Target, Target)>,
}

impl FloorPass {
    pub fn new(cache: &mut PipelineCache) -> FloorPass {
        FloorPass { pipeline: cache.register(&PIPELINE, super::passes::fullscreen(HDR_FORMAT)), targets: None }
    }

    /// Records one floor pass at `width`×`height` into `f`, timed as "floor"; false when the
    /// pipeline does not build.
    pub fn record(&mut self, f: &mut Frame, width: u32, height: u32) -> bool {
        let size = (width.max(1), height.max(1));
        if self.targets.as_ref().is_none_or(|(s, _, _)| *s != size) {
            let make = |label| Target::new(f.device, label, size.0, size.1, 1, HDR_FORMAT);
            self.targets = Some((size, make("floor::source"), make("floor::target")));
        }
        let (Some((_, source, target)), Some(pipeline)) = (self.targets.as_ref(), f.cache.get_render(self.pipeline)) else { return false };
        let bind = super::passes::bind_group(f.device, "floor", f.cache.layout(self.pipeline, 0), &[wgpu::BindingResource::TextureView(&source.view)]);
        let mut pass = f.fullscreen_pass("floor", &target.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
