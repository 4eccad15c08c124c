//! environment: image-based sky lighting. The sky (atmosphere and clouds) is captured into a
//! cube map, then filtered into diffuse irradiance and a specular map with one GGX roughness
//! per mip (split sum, Karis 2013; the BRDF half is the lighting pass's table). Refreshed only
//! when what it sees changes: the sun, moon, exposure, atmosphere or clouds.
//! Reads: sky.view. Writes: environment.cube, environment.irradiance, environment.specular
//! (in the view: each view keeps its own capture). Taps: environment.face0 … face5 (the
//! captured cube's +X, -X, +Y, -Y, +Z, -Z faces).
//! Shaders: shaders/passes/environment_capture.wgsl, environment_filter.wgsl

use super::clouds::CloudsGpu;
use super::sky::SkyLuts;
use super::{ran, reused, LastFrame, Outcome, Pass, PassInit, Skip, TapSpec};
use crate::render::frame::ViewGpu;
use crate::settings::passes::Passes;
use crate::render::taps::{TapKind, TapSource};
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::environment::*;

pub const IRRADIANCE_SIZE: u32 = 8;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const STORE_ARRAY: BindingKind = BindingKind::StorageTexture { format: FORMAT, dim: TexDim::D2Array };
const CS: &[EntryDecl] = &[EntryDecl { name: "cs_main", stage: Stage::Compute }];
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const CAPTURE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "environment::capture",
    shader: "passes/environment_capture.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::scene::atmosphere::AtmosphereGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::environment::EnvCaptureGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::Sampler, F)],
    ],
};

pub const HDRI_PIPELINE: PipelineDecl = PipelineDecl {
    label: "environment::hdri",
    shader: "passes/environment_hdri.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::hdri::HdriGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::environment::EnvCaptureGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::Sampler, F)],
    ],
};

pub const FILTER_PIPELINE: PipelineDecl = PipelineDecl {
    label: "environment::filter",
    shader: "passes/environment_filter.wgsl",
    entries: CS,
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::environment::EnvFilterGpu::LAYOUT, C),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::Cube }, C),
        BindingDecl::new(2, BindingKind::Sampler, C),
        BindingDecl::new(3, STORE_ARRAY, C),
    ]],
};

/// A cube map with a cube view for sampling.
#[derive(Clone)]
pub struct Cube {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub size: u32,
    pub mips: u32,
}

impl Cube {
    fn new(device: &wgpu::Device, label: &str, size: u32, mips: u32) -> Cube {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
            mip_level_count: mips,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::Cube), ..Default::default() });
        Cube { texture, view, size, mips }
    }

    /// All six faces of one mip as a 2D array (for writing or for taps).
    pub fn faces(&self, mip: u32) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            base_mip_level: mip,
            mip_level_count: Some(1),
            ..Default::default()
        })
    }

    /// One face of one mip as a 2D view (for taps).
    pub fn face(&self, face: u32, mip: u32) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_mip_level: mip,
            mip_level_count: Some(1),
            base_array_layer: face,
            array_layer_count: Some(1),
            ..Default::default()
        })
    }
}

/// The maps the lighting pass samples.
#[derive(Clone)]
pub struct EnvMaps {
    pub cube: Cube,
    pub irradiance: Cube,
    pub specular: Cube,
}

/// The environment a frame is lit by: the captured cube (for taps), its diffuse irradiance
/// and its prefiltered specular mips, with the sampler for both.
#[derive(Clone)]
pub struct Environment {
    pub maps: EnvMaps,
    pub sampler: wgpu::Sampler,
}

/// A view's captured environment and what it was captured from (see [`crate::render::View`]).
#[derive(Default)]
pub struct EnvironmentCache {
    maps: Option<EnvMaps>,
    key: Option<Vec<u32>>,
}

crate::uniform! {
    /// Mirrors `EnvParams` in shaders/lib/cubemap.wgsl.
    pub struct EnvCaptureGpu {
        /// Face size (texels), unused ×2, face index.
        pub params: [f32; 4],
        /// rgb cloud-base radiance (pre-exposed), cover opacity.
        pub cloud: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `FilterParams` in shaders/passes/environment_filter.wgsl.
    pub struct EnvFilterGpu {
        /// Mode (0 specular, 1 irradiance, 2 copy), roughness, output size, sample grid.
        pub params: [f32; 4],
    }
}

/// What the environment is captured from: the physical sky (its LUTs and the clouds' cover)
/// or an HDRI.
pub enum EnvSource<'a> {
    Sky(&'a SkyLuts, super::clouds::CloudCover),
    Hdri(&'a crate::render::hdri::GpuHdri, &'a crate::render::passes::HdriParams),
}

impl EnvironmentPass {
    /// The latest build of the capture's pipelines.
    pub fn built(&self, cache: &crate::render::pipelines::PipelineCache) -> u64 {
        cache.built(&[self.capture, self.hdri_capture, self.filter])
    }
}

pub struct EnvironmentPass {
    capture: PipelineId,
    hdri_capture: PipelineId,
    filter: PipelineId,
    face_uniforms: Vec<wgpu::Buffer>,
    filter_uniforms: Vec<wgpu::Buffer>,
    /// A black environment for when the pass is off.
    black: EnvMaps,
    sampler: wgpu::Sampler,
    /// Captures made, in every view (for tests and `--explain`).
    pub captures: u32,
}

/// What the environment capture depends on, as bits: a new capture only when it changes.
pub fn key(v: &ViewGpu, clouds: &CloudsGpu, p: &Passes) -> Vec<u32> {
    let mut key: Vec<u32> = Vec::new();
    let mut push = |xs: &[f32]| key.extend(xs.iter().map(|x| x.to_bits()));
    push(&v.dir_to_sun);
    push(&v.sun_top);
    push(&v.dir_to_moon);
    push(&v.moon_top);
    push(&[v.camera_pos[1], v.camera_pos[3]]);
    let atmosphere = crate::scene::atmosphere::Atmosphere::from_params(&p.sky).gpu();
    push(bytemuck::cast_slice(&[atmosphere]));
    push(&[p.sky.intensity, if p.sky.quality == crate::settings::Quality::Low { 0.0 } else { 1.0 }]);
    if p.clouds.enabled {
        push(bytemuck::cast_slice(&[*clouds]));
    }
    key
}

fn mips_for(size: u32) -> u32 {
    (32 - size.leading_zeros()).clamp(1, 6)
}

impl EnvironmentPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let maps = |label: &str, size: u32| EnvMaps {
            cube: Cube::new(device, &format!("{label}::cube"), size, 1),
            irradiance: Cube::new(device, &format!("{label}::irradiance"), IRRADIANCE_SIZE, 1),
            specular: Cube::new(device, &format!("{label}::specular"), size, mips_for(size)),
        };
        EnvironmentPass {
            capture: cache.register(&CAPTURE_PIPELINE, super::fullscreen(FORMAT)),
            hdri_capture: cache.register(&HDRI_PIPELINE, super::fullscreen(FORMAT)),
            filter: cache.register(&FILTER_PIPELINE, PipelineKind::Compute),
            face_uniforms: (0..6)
                .map(|_| {
                    device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("environment::face_params"),
                        size: 32,
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                })
                .collect(),
            filter_uniforms: Vec::new(),
            black: maps("environment::black", 8),
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("environment::sampler"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            }),
            captures: 0,
        }
    }

    /// The environment of a frame without one: black, so the sky adds no light.
    pub fn black(&self) -> Environment {
        Environment { maps: self.black.clone(), sampler: self.sampler.clone() }
    }

    /// Captures and filters the view's environment if what it sees changed since its last
    /// capture. `key` identifies that (the view uniform's sky fields, atmosphere and clouds).
    pub fn record(&mut self, f: &mut Frame, cache: &mut EnvironmentCache, p: &EnvironmentParams, source: EnvSource, key: Vec<u32>) -> Outcome<Environment> {
        let size = p.resolution.clamp(8, 256).next_power_of_two().min(256);
        if cache.maps.as_ref().is_none_or(|m| m.cube.size != size) {
            cache.maps = Some(EnvMaps {
                cube: Cube::new(f.device, "environment::cube", size, 1),
                irradiance: Cube::new(f.device, "environment::irradiance", IRRADIANCE_SIZE, 1),
                specular: Cube::new(f.device, "environment::specular", size, mips_for(size)),
            });
            cache.key = None;
        }
        let Some(maps) = cache.maps.clone() else { return Err(Skip::NOT_COMPILED) };
        let out = Environment { maps, sampler: self.sampler.clone() };
        let mut key = key;
        key.extend([size]);
        match &source {
            EnvSource::Sky(_, cover) => key.extend(cover.zenith_rgba.iter().chain([&cover.stratiform]).map(|x| x.to_bits())),
            EnvSource::Hdri(h, hp) => key.extend([u32::MAX, h.id, hp.rotation_deg.to_bits(), hp.intensity.to_bits(), h.lighting(hp).width]),
        }
        if cache.key.as_ref() == Some(&key) {
            return reused(out, "the sky it captured is unchanged; the maps are reused");
        }
        let capture_id = match source {
            EnvSource::Sky(..) => self.capture,
            EnvSource::Hdri(..) => self.hdri_capture,
        };
        let (Some(capture), Some(filter)) = (f.cache.get_render(capture_id), f.cache.get_compute(self.filter)) else { return Err(Skip::NOT_COMPILED) };
        let maps = &out.maps;
        let tex = wgpu::BindingResource::TextureView;
        let (cover, frame_uniform, g1) = match source {
            EnvSource::Sky(sky, cover) => {
                let g1 = super::bind_group(f.device, "environment::inputs", f.cache.layout(capture_id, 1), &[tex(&sky.sky_view), wgpu::BindingResource::Sampler(&sky.wrap_sampler)]);
                (if p.clouds { cover } else { Default::default() }, &sky.atmosphere, g1)
            }
            EnvSource::Hdri(h, hp) => {
                let map = h.lighting(hp);
                let g1 = super::bind_group(f.device, "environment::hdri_inputs", f.cache.layout(capture_id, 1), &[tex(&map.view), wgpu::BindingResource::Sampler(&h.sampler)]);
                (Default::default(), &map.uniform, g1)
            }
        };
        let face_binds: Vec<wgpu::BindGroup> = (0..6)
            .map(|face| {
                let params = EnvCaptureGpu { params: [size as f32, cover.stratiform, 0.0, face as f32], cloud: cover.zenith_rgba };
                f.queue.write_buffer(&self.face_uniforms[face], 0, bytemuck::bytes_of(&params));
                super::bind_group(
                    f.device,
                    "environment::frame",
                    f.cache.layout(capture_id, 0),
                    &[f.view.as_entire_binding(), frame_uniform.as_entire_binding(), self.face_uniforms[face].as_entire_binding()],
                )
            })
            .collect();
        // One filter dispatch per specular mip plus one for the irradiance.
        let spec_mips = maps.specular.mips;
        let jobs: Vec<(f32, f32, u32, u32, bool)> = (0..spec_mips)
            .map(|m| {
                let rough = if spec_mips > 1 { m as f32 / (spec_mips - 1) as f32 } else { 0.0 };
                let mode = if m == 0 { 2.0 } else { 0.0 };
                (mode, rough, size >> m, m, false)
            })
            .chain(std::iter::once((1.0, 1.0, IRRADIANCE_SIZE, 0, true)))
            .collect();
        while self.filter_uniforms.len() < jobs.len() {
            self.filter_uniforms.push(super::uniform_buffer::<EnvFilterGpu>(f.device, "environment::filter_params"));
        }
        let grid = size.min(16) as f32;
        let outs: Vec<wgpu::TextureView> =
            jobs.iter().map(|j| if j.4 { maps.irradiance.faces(0) } else { maps.specular.faces(j.3) }).collect();
        let mut binds = Vec::new();
        for (i, (&(mode, rough, out_size, _, _), out)) in jobs.iter().zip(&outs).enumerate() {
            f.queue.write_buffer(&self.filter_uniforms[i], 0, bytemuck::bytes_of(&EnvFilterGpu { params: [mode, rough, out_size as f32, grid] }));
            binds.push((
                super::bind_group(
                    f.device,
                    "environment::filter",
                    f.cache.layout(self.filter, 0),
                    &[self.filter_uniforms[i].as_entire_binding(), tex(&maps.cube.view), wgpu::BindingResource::Sampler(&self.sampler), tex(out)],
                ),
                out_size,
            ));
        }
        for (face, bind) in face_binds.iter().enumerate() {
            let view = maps.cube.face(face as u32, 0);
            let mut pass = f.fullscreen_pass("environment", &view, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
            pass.set_pipeline(capture);
            pass.set_bind_group(0, bind, &[]);
            pass.set_bind_group(1, &g1, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("environment"), timestamp_writes: f.timer.compute_pass("environment") });
        pass.set_pipeline(filter);
        for (bind, out_size) in &binds {
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(out_size.div_ceil(8), out_size.div_ceil(8), 6);
        }
        drop(pass);
        cache.key = Some(key);
        self.captures += 1;
        ran(out, if capture_id == self.hdri_capture { "the HDRI or its rotation, intensity or exposure changed" } else { "the sky it captures changed" })
    }
}

impl Pass for EnvironmentPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&CAPTURE_PIPELINE, &HDRI_PIPELINE, &FILTER_PIPELINE];
    const TAPS: &'static [&'static str] =
        &["environment.face0", "environment.face1", "environment.face2", "environment.face3", "environment.face4", "environment.face5"];

    fn new(init: &mut PassInit) -> Self {
        EnvironmentPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        let env = last.environment.ok_or("the last frame had no environment (passes.environment off, or no sky)")?;
        let face: u32 = name["environment.face".len()..].parse().map_err(|_| super::unknown_tap(name))?;
        let cube = &env.maps.cube;
        Ok(TapSpec { source: TapSource::Color(cube.face(face, 0), 0), kind: TapKind::Hdr, size: (cube.size, cube.size) })
    }
}
