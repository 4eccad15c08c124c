//! The trivial full-screen pass `bench` measures the frame against (shaders/debug/floor.wgsl):
//! a copy of one HDR image into another at the frame's size, timed like a pass.

use super::pipelines::{PipelineCache, PipelineId};
use super::targets::{Target, HDR_FORMAT};
use crate::gpu::GpuTimer;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "floor",
    shader: "debug/floor.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[BindingDecl::new(0, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT)]],
};

#[derive(Default)]
pub struct FloorPass {
    pipeline: Option<PipelineId>,
    /// Source and destination at the last size timed.
    targets: Option<((u32, u32), Target, Target)>,
}

impl FloorPass {
    /// GPU milliseconds of one floor pass at `width`×`height`; None without timestamp queries
    /// or when the pipeline does not build.
    pub fn time(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, cache: &mut PipelineCache, view: &wgpu::Buffer, timer: &mut GpuTimer, width: u32, height: u32) -> Option<f64> {
        let id = *self.pipeline.get_or_insert_with(|| cache.register(&PIPELINE, super::passes::fullscreen(HDR_FORMAT)));
        let size = (width.max(1), height.max(1));
        if self.targets.as_ref().is_none_or(|(s, _, _)| *s != size) {
            let make = |label| Target::new(device, label, size.0, size.1, 1, HDR_FORMAT);
            self.targets = Some((size, make("floor::source"), make("floor::target")));
        }
        let (_, source, target) = self.targets.as_ref()?;
        let pipeline = cache.get_render(id)?;
        let bind = super::passes::bind_group(device, "floor", cache.layout(id, 0), &[wgpu::BindingResource::TextureView(&source.view)]);
        let mut f = super::frame::Frame::begin(device, queue, cache, view, timer);
        {
            let mut pass = f.fullscreen_pass("floor", &target.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        f.finish_timings().into_iter().find(|t| t.name == "floor").and_then(|t| t.gpu_ms)
    }
}
