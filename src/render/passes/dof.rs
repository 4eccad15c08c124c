//! dof: depth of field of a physical thin-lens camera (focal length, f-number, focus
//! distance, sensor) — the circle of confusion per pixel, its tile maxima, then Low: the
//! seed's depth-band box blur; Medium / High / Reference: a scatter-as-gather bokeh of
//! 24 / 48 / 160 samples that does not bleed sharp foreground into blurred background.
//! A pinhole (f-number at its maximum) blurs nothing and leaves the image unchanged.
//! Runs before the particles, which blur themselves with the same lens.
//! Reads: lighting.hdr, gbuffer.depth. Writes: lighting.hdr. Taps: dof.coc.
//! Shaders: shaders/passes/dof_coc.wgsl, dof_tiles.wgsl, dof.wgsl

use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::dof::*;

pub const COC_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
const TILE: u32 = 16;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const COC_PIPELINE: PipelineDecl = PipelineDecl {
    label: "dof::coc",
    shader: "passes/dof_coc.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::passes::dof::DofGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F)],
    ],
};

pub const TILES_PIPELINE: PipelineDecl = PipelineDecl {
    label: "dof::tiles",
    shader: "passes/dof_tiles.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[BindingDecl::uniform(0, &crate::render::passes::dof::DofTilesGpu::LAYOUT, F), BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F)]],
};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "dof::gather",
    shader: "passes/dof.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::dof::DofGpu::LAYOUT, F),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
    ]],
};

/// (method, samples) of a level: 0 box bands, 1 gather.
pub fn level(q: Quality) -> (u32, u32) {
    match q {
        Quality::Low => (0, 25),
        Quality::Medium => (1, 24),
        Quality::High => (1, 48),
        Quality::Reference => (1, 160),
    }
}

/// The lens as the shaders take it: focal length (m), aperture diameter (m), focus distance
/// (m; 0 asks the shaders to autofocus on the image centre), sensor pixels per metre — from the camera's vertical field of view and image height.
pub fn lens(p: &DofParams, fov_deg: f32, height_px: u32) -> [f32; 4] {
    let sensor = p.sensor_height_mm * 1e-3;
    let focal = if p.focal_length_mm > 0.0 { p.focal_length_mm * 1e-3 } else { 0.5 * sensor / (0.5 * fov_deg.to_radians()).tan().max(1e-4) };
    [focal, focal / p.f_stop.max(0.1), p.focus_distance_m, height_px as f32 / sensor]
}

/// The thin lens of this frame, for what blurs itself by it (the particles).
#[derive(Clone, Copy, Debug)]
pub struct Lens {
    /// (focal length m, aperture diameter m, focus distance m or 0 for autofocus, pixels per metre on the sensor).
    pub lens: [f32; 4],
    pub max_coc_px: f32,
}

crate::uniform! {
    /// Mirrors `DofParams` in shaders/passes/dof.wgsl and dof_coc.wgsl.
    pub struct DofGpu {
        /// Focal length (m), aperture (m), focus distance (m, 0 autofocus), pixels per metre on the sensor.
        pub lens: [f32; 4],
        /// Max CoC (px), samples, method, tile size (px).
        pub gather: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `TileParams` in shaders/passes/dof_tiles.wgsl.
    pub struct DofTilesGpu {
        /// Tile size (px), unused ×3.
        pub params: [f32; 4],
    }
}

pub struct DofPass {
    coc_pipeline: PipelineId,
    tiles_pipeline: PipelineId,
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    tile_uniform: wgpu::Buffer,
    /// (coc, tile maxima, result) at the frame's size.
    pub targets: Option<(Target, Target, Target)>,
}

impl DofPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        DofPass {
            coc_pipeline: cache.register(&COC_PIPELINE, super::fullscreen(COC_FORMAT)),
            tiles_pipeline: cache.register(&TILES_PIPELINE, super::fullscreen(COC_FORMAT)),
            pipeline: cache.register(&PIPELINE, super::fullscreen(HDR_FORMAT)),
            uniform: super::uniform_buffer::<DofGpu>(device, "dof::params"),
            tile_uniform: super::uniform_buffer::<DofTilesGpu>(device, "dof::tiles"),
            targets: None,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, fov_deg: f32, p: &DofParams) -> Outcome<Lens> {
        let (w, h) = (targets.width, targets.height);
        if self.targets.as_ref().is_none_or(|(c, _, _)| c.texture.width() != w || c.texture.height() != h) {
            self.targets = Some((
                Target::new(f.device, "dof::coc", w, h, 1, COC_FORMAT),
                Target::new(f.device, "dof::tiles", w.div_ceil(TILE), h.div_ceil(TILE), 1, COC_FORMAT),
                Target::new(f.device, "dof::result", w, h, 1, HDR_FORMAT),
            ));
        }
        let (Some(coc_p), Some(tiles_p), Some(gather_p), Some((coc, tiles, result))) = (
            f.cache.get_render(self.coc_pipeline),
            f.cache.get_render(self.tiles_pipeline),
            f.cache.get_render(self.pipeline),
            self.targets.as_ref(),
        ) else {
            return Err(Skip::NOT_COMPILED);
        };
        let (method, samples) = level(p.quality);
        let lens = lens(p, fov_deg, h);
        let data = DofGpu { lens, gather: [p.max_coc_px, samples as f32, method as f32, TILE as f32] };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&data));
        f.queue.write_buffer(&self.tile_uniform, 0, bytemuck::bytes_of(&DofTilesGpu { params: [TILE as f32, 0.0, 0.0, 0.0] }));
        let tex = wgpu::BindingResource::TextureView;
        let c0 = super::bind_group(f.device, "dof::coc_frame", f.cache.layout(self.coc_pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding()]);
        let c1 = super::bind_group(f.device, "dof::coc_depth", f.cache.layout(self.coc_pipeline, 1), &[tex(&targets.depth.view)]);
        let t0 = super::bind_group(f.device, "dof::tiles", f.cache.layout(self.tiles_pipeline, 0), &[self.tile_uniform.as_entire_binding(), tex(&coc.view)]);
        let g0 = super::bind_group(
            f.device,
            "dof::gather",
            f.cache.layout(self.pipeline, 0),
            &[self.uniform.as_entire_binding(), tex(&targets.hdr.view), tex(&coc.view), tex(&tiles.view)],
        );
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        for (pipeline, target, groups) in [(coc_p, &coc.view, vec![&c0, &c1]), (tiles_p, &tiles.view, vec![&t0]), (gather_p, &result.view, vec![&g0])] {
            let mut pass = f.fullscreen_pass("dof", target, clear);
            pass.set_pipeline(pipeline);
            for (i, g) in groups.into_iter().enumerate() {
                pass.set_bind_group(i as u32, g, &[]);
            }
            pass.draw(0..3, 0..1);
        }
        f.enc.copy_texture_to_texture(result.texture.as_image_copy(), targets.hdr.texture.as_image_copy(), result.texture.size());
        ran(Lens { lens, max_coc_px: p.max_coc_px }, "passes.dof.enabled")
    }
}

impl Pass for DofPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&COC_PIPELINE, &TILES_PIPELINE, &PIPELINE];
    const TAPS: &'static [&'static str] = &["dof.coc"];

    fn new(init: &mut PassInit) -> Self {
        DofPass::new(init.device, init.cache)
    }

    fn tap(&self, _name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("dof")?;
        let (coc, _, _) = self.targets.as_ref().ok_or("the dof pass has no targets yet")?;
        Ok(last.full(&coc.view, 1, TapKind::Data))
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("dof", &["dof"], base, |p| p.passes.dof.enabled = true, |p| p.passes.dof.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.dof.quality = q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lens_follows_the_view_and_the_f_number() {
        let p = DofParams { f_stop: 2.0, focus_distance_m: 20.0, ..Default::default() };
        // A 45° vertical view on a 24 mm sensor is a 29 mm lens; its aperture is f / N.
        let [f, a, s, px] = lens(&p, 45.0, 720);
        assert!((f - 0.028970).abs() < 1e-5 && (a - f / 2.0).abs() < 1e-7 && s == 20.0, "{f} {a}");
        assert!((px - 720.0 / 0.024).abs() < 1e-2);
        let long = DofParams { focal_length_mm: 85.0, ..p };
        assert!((lens(&long, 45.0, 720)[0] - 0.085).abs() < 1e-7);
    }
}
