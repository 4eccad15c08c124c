//! ocean: the FFT ocean (Tessendorf 2001) on the GPU. The CPU samples each cascade's initial
//! spectrum h0(k) from the preset (src/scene/ocean.rs) and uploads it when the spectrum's
//! parameters change; each frame a compute pass evolves it to time t and packs eight fields
//! into four complex spectra, 2·log2(N) radix-2 Stockham stages invert them, and a resolve pass
//! writes displacement, slopes, the Jacobian and decaying foam for the water to sample.
//! Three cascades with non-commensurate patch lengths (233, 37.3, 5.9 m) split the band.
//! Reads: nothing of the frame. Writes: ocean.displacement, ocean.derivatives.
//! Taps: ocean.spectrum, ocean.cascade{0,1,2}.{displacement,slope,jacobian,foam}.
//! Shaders: shaders/passes/ocean_evolve.wgsl, ocean_fft.wgsl, ocean_resolve.wgsl

use serde::{Deserialize, Serialize};

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::scene::ocean::{Cascade, PATCH_LENGTHS};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

/// Which wave spectrum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpectrumKind {
    /// Phillips (Tessendorf; the seed's), amplitude in the seed's units.
    Phillips,
    /// JONSWAP (Hasselmann et al. 1973) for a fetch-limited sea, physical units, plus swell.
    #[default]
    Jonswap,
}

settings! {
    /// Tunables under `passes.ocean`.
    pub struct OceanParams {
        /// Simulate the FFT ocean (default false). Off: the pass records nothing and the water pass does not run.
        enabled: bool = false,
        /// FFT size per cascade: Low 64, Medium 128, High 256, Reference 512 (default Medium).
        quality: Quality = Quality::Medium,
        /// Phillips or Jonswap (default Jonswap).
        spectrum: SpectrumKind = SpectrumKind::Jonswap,
        /// Wind speed at 10 m, m/s (default 7, range 0-50). The seed used 30.
        wind_speed: f32 = 7.0 => 0.0..=50.0,
        /// Direction the wind blows towards, degrees clockwise from north (default 30, range -360 to 360).
        wind_direction_deg: f32 = 30.0 => -360.0..=360.0,
        /// Fetch: the distance over which the wind has blown, km (default 20, range 0.1-10000). Short fetch, young steep sea.
        fetch_km: f32 = 20.0 => 0.1..=10000.0,
        /// Spreading exponent s of cos^(2s)(θ/2) about the wind (default 6, range 0.5-64). Higher is more aligned.
        spread: f32 = 6.0 => 0.5..=64.0,
        /// Strength of a long swell from afar (default 0.3, range 0-4).
        swell: f32 = 0.3 => 0.0..=4.0,
        /// Direction the swell travels towards, degrees clockwise from north (default 70, range -360 to 360).
        swell_direction_deg: f32 = 70.0 => -360.0..=360.0,
        /// Phillips amplitude A (default 0.001, the seed's; range 0-1). Jonswap ignores it.
        phillips_amplitude: f32 = 0.001 => 0.0..=1.0,
        /// Horizontal displacement scale λ (default 0.8, range 0-2). Sharper crests; too high folds the surface.
        choppiness: f32 = 0.8 => 0.0..=2.0,
        /// Waves shorter than this are suppressed by exp(-k² l²), m (default 0.02, range 0-10).
        small_wave_cutoff_m: f32 = 0.02 => 0.0..=10.0,
        /// Foam where the Jacobian falls below this (default 0.6, range -2 to 2); higher gives more foam.
        foam_threshold: f32 = 0.6 => -2.0..=2.0,
        /// Foam per unit of Jacobian below the threshold (default 2, range 0-100).
        foam_gain: f32 = 2.0 => 0.0..=100.0,
        /// Time for foam to fade to 1/e, seconds (default 2, range 0.01-60).
        foam_decay_s: f32 = 2.0 => 0.01..=60.0,
        /// Seed of the random sea (default 1, range 0-1000000).
        seed: u32 = 1 => 0..=1000000,
    }
}

pub const CASCADES: usize = 3;

/// FFT size of a level.
pub fn fft_size(q: Quality) -> usize {
    match q {
        Quality::Low => 64,
        Quality::Medium => 128,
        Quality::High => 256,
        Quality::Reference => 512,
    }
}

const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const U: BindingKind = BindingKind::Uniform;
const RO: BindingKind = BindingKind::Storage { read_only: true };
const RW: BindingKind = BindingKind::Storage { read_only: false };
const STORE: BindingKind = BindingKind::StorageTexture { format: wgpu::TextureFormat::Rgba16Float, dim: TexDim::D2Array };
const CS: &[EntryDecl] = &[EntryDecl { name: "cs_main", stage: Stage::Compute }];

pub const EVOLVE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::evolve",
    shader: "passes/ocean_evolve.wgsl",
    entries: CS,
    groups: &[&[BindingDecl::new(0, U, C), BindingDecl::new(1, RO, C), BindingDecl::new(2, RW, C), BindingDecl::new(3, RW, C), BindingDecl::new(4, STORE, C)]],
};

pub const FFT_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::fft",
    shader: "passes/ocean_fft.wgsl",
    entries: CS,
    groups: &[&[BindingDecl::new(0, U, C), BindingDecl::new(1, RO, C), BindingDecl::new(2, RO, C), BindingDecl::new(3, RW, C), BindingDecl::new(4, RW, C)]],
};

pub const RESOLVE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::resolve",
    shader: "passes/ocean_resolve.wgsl",
    entries: CS,
    groups: &[&[
        BindingDecl::new(0, U, C),
        BindingDecl::new(1, RO, C),
        BindingDecl::new(2, RO, C),
        BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2Array }, C),
        BindingDecl::new(4, STORE, C),
        BindingDecl::new(5, STORE, C),
    ]],
};

/// Mirrors `OceanFrame` in shaders/lib/ocean.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct OceanFrameGpu {
    params: [f32; 4],
    lengths: [f32; 4],
    foam: [f32; 4],
}

/// An array texture of the three cascades with its views.
pub struct CascadeTexture {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl CascadeTexture {
    fn new(device: &wgpu::Device, label: &str, n: u32) -> CascadeTexture {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: n, height: n, depth_or_array_layers: CASCADES as u32 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() });
        CascadeTexture { texture, view }
    }

    pub fn layer(&self, i: u32) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: i,
            array_layer_count: Some(1),
            ..Default::default()
        })
    }
}

/// Everything sized by N.
struct Sized {
    n: usize,
    h0: wgpu::Buffer,
    work: [wgpu::Buffer; 4],
    stages: Vec<wgpu::Buffer>,
    spectrum: CascadeTexture,
    displacement: CascadeTexture,
    derivatives: [CascadeTexture; 2],
}

pub struct OceanPass {
    evolve: PipelineId,
    fft: PipelineId,
    resolve: PipelineId,
    uniform: wgpu::Buffer,
    sized: Option<Sized>,
    /// The parameters h0 was sampled from.
    spectrum_of: Option<(OceanParams, usize)>,
    /// Which derivatives texture holds the current frame; the time of the last frame.
    current: usize,
    last_time: Option<f32>,
    /// Slope variance of each cascade (for the water's roughness at distance).
    pub slope_variance: [f32; CASCADES],
    pub uploads: u32,
}

impl OceanPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        OceanPass {
            evolve: cache.register(&EVOLVE_PIPELINE, PipelineKind::Compute),
            fft: cache.register(&FFT_PIPELINE, PipelineKind::Compute),
            resolve: cache.register(&RESOLVE_PIPELINE, PipelineKind::Compute),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ocean::frame"),
                size: std::mem::size_of::<OceanFrameGpu>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sized: None,
            spectrum_of: None,
            current: 0,
            last_time: None,
            slope_variance: [0.0; CASCADES],
            uploads: 0,
        }
    }

    fn make_sized(device: &wgpu::Device, n: usize) -> Sized {
        let count = (CASCADES * n * n) as u64;
        let buffer = |label, size: u64, usage| device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
        let work_usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let log = n.trailing_zeros();
        // One uniform per stage: the stage table is fixed for a size.
        let stage_buffers = [0u32, 1]
            .iter()
            .flat_map(|&columns| (0..log).map(move |s| [n as u32, 1u32 << s, columns, 0u32]))
            .map(|data| {
                wgpu::util::DeviceExt::create_buffer_init(
                    device,
                    &wgpu::util::BufferInitDescriptor { label: Some("ocean::stage"), contents: bytemuck::cast_slice(&data), usage: wgpu::BufferUsages::UNIFORM },
                )
            })
            .collect();
        Sized {
            n,
            h0: buffer("ocean::h0", count * 8, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST),
            work: std::array::from_fn(|_| buffer("ocean::work", count * 16, work_usage)),
            stages: stage_buffers,
            spectrum: CascadeTexture::new(device, "ocean::spectrum", n as u32),
            displacement: CascadeTexture::new(device, "ocean::displacement", n as u32),
            derivatives: [CascadeTexture::new(device, "ocean::derivatives0", n as u32), CascadeTexture::new(device, "ocean::derivatives1", n as u32)],
        }
    }

    /// Evolves and transforms the ocean to `time_s`; false if a pipeline is missing.
    pub fn record(&mut self, f: &mut Frame, p: &OceanParams, time_s: f32) -> bool {
        let n = fft_size(p.quality);
        if self.sized.as_ref().is_none_or(|s| s.n != n) {
            self.sized = Some(Self::make_sized(f.device, n));
            self.spectrum_of = None;
            self.last_time = None;
        }
        let (Some(evolve), Some(fft), Some(resolve)) = (f.cache.get_compute(self.evolve), f.cache.get_compute(self.fft), f.cache.get_compute(self.resolve)) else {
            return false;
        };
        let Some(sized) = self.sized.as_ref() else { return false };
        // The spectrum depends on everything but the foam and the quality's timing.
        let key = (OceanParams { foam_threshold: 0.0, foam_gain: 0.0, foam_decay_s: 0.0, choppiness: 0.0, ..p.clone() }, n);
        if self.spectrum_of.as_ref() != Some(&key) {
            let mut h0 = Vec::with_capacity(CASCADES * n * n);
            for i in 0..CASCADES {
                let c = Cascade::new(p, i, n);
                self.slope_variance[i] = c.slope_variance;
                h0.extend(c.h0.iter().map(|v| [v.re, v.im]));
            }
            f.queue.write_buffer(&sized.h0, 0, bytemuck::cast_slice(&h0));
            self.spectrum_of = Some(key);
            self.uploads += 1;
        }
        let dt = self.last_time.map_or(0.0, |t| (time_s - t).abs().min(1.0));
        let keep = if self.last_time.is_some() { 1.0 } else { 0.0 };
        let frame = OceanFrameGpu {
            params: [n as f32, crate::scene::ocean::loop_time(time_s), p.choppiness, p.foam_decay_s],
            lengths: [PATCH_LENGTHS[0], PATCH_LENGTHS[1], PATCH_LENGTHS[2], std::f32::consts::TAU / crate::scene::ocean::LOOP_S],
            foam: [p.foam_threshold, p.foam_gain, dt, keep],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&frame));
        let tex = wgpu::BindingResource::TextureView;
        let w = &sized.work;
        let e_bind = super::bind_group(
            f.device,
            "ocean::evolve",
            f.cache.layout(self.evolve, 0),
            &[self.uniform.as_entire_binding(), sized.h0.as_entire_binding(), w[0].as_entire_binding(), w[1].as_entire_binding(), tex(&sized.spectrum.view)],
        );
        // Stage s reads pair s % 2 and writes the other: (0, 1) -> (2, 3) -> (0, 1) ...
        let stage_binds: Vec<wgpu::BindGroup> = sized
            .stages
            .iter()
            .enumerate()
            .map(|(s, u)| {
                let (src, dst) = if s % 2 == 0 { (0, 2) } else { (2, 0) };
                super::bind_group(
                    f.device,
                    "ocean::fft",
                    f.cache.layout(self.fft, 0),
                    &[u.as_entire_binding(), w[src].as_entire_binding(), w[src + 1].as_entire_binding(), w[dst].as_entire_binding(), w[dst + 1].as_entire_binding()],
                )
            })
            .collect();
        let result = if sized.stages.len() % 2 == 0 { 0 } else { 2 };
        let next = 1 - self.current;
        let r_bind = super::bind_group(
            f.device,
            "ocean::resolve",
            f.cache.layout(self.resolve, 0),
            &[
                self.uniform.as_entire_binding(),
                w[result].as_entire_binding(),
                w[result + 1].as_entire_binding(),
                tex(&sized.derivatives[self.current].view),
                tex(&sized.displacement.view),
                tex(&sized.derivatives[next].view),
            ],
        );
        let g = (n as u32).div_ceil(8);
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("ocean"), timestamp_writes: f.timer.compute_pass("ocean") });
        pass.set_pipeline(evolve);
        pass.set_bind_group(0, &e_bind, &[]);
        pass.dispatch_workgroups(g, g, CASCADES as u32);
        pass.set_pipeline(fft);
        for b in &stage_binds {
            pass.set_bind_group(0, b, &[]);
            pass.dispatch_workgroups((n as u32 / 2).div_ceil(64), n as u32, CASCADES as u32);
        }
        pass.set_pipeline(resolve);
        pass.set_bind_group(0, &r_bind, &[]);
        pass.dispatch_workgroups(g, g, CASCADES as u32);
        drop(pass);
        self.current = next;
        self.last_time = Some(time_s);
        true
    }

    /// The displacement and the current derivatives textures.
    pub fn textures(&self) -> Option<(&CascadeTexture, &CascadeTexture)> {
        self.sized.as_ref().map(|s| (&s.displacement, &s.derivatives[self.current]))
    }

    pub fn spectrum_texture(&self) -> Option<&CascadeTexture> {
        self.sized.as_ref().map(|s| &s.spectrum)
    }

    pub fn size(&self) -> Option<usize> {
        self.sized.as_ref().map(|s| s.n)
    }

    /// Reads back the transformed work buffers of the last frame: per cascade the eight
    /// fields, before the (-1)^(x+z) factor is applied (the raw FFT output).
    pub fn read_work(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(Vec<[f32; 4]>, Vec<[f32; 4]>), String> {
        let s = self.sized.as_ref().ok_or("the ocean has not run")?;
        let result = if s.stages.len() % 2 == 0 { 0 } else { 2 };
        let read = |buf: &wgpu::Buffer| -> Result<Vec<[f32; 4]>, String> {
            let bytes = crate::gpu::read_buffer(device, queue, buf).map_err(|e| e.to_string())?;
            Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&bytes).to_vec())
        };
        Ok((read(&s.work[result])?, read(&s.work[result + 1])?))
    }
}
