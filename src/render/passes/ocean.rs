//! ocean: the FFT ocean (Tessendorf 2001) on the GPU. The CPU samples each cascade's initial
//! spectrum h0(k) from the preset (src/scene/ocean.rs) and uploads it when the spectrum's
//! parameters change; each frame a compute pass evolves it to time t and packs eight fields
//! into four complex spectra, 2·log2(N) radix-2 Stockham stages invert them (up to three a
//! dispatch), and a resolve pass writes displacement, slopes, the Jacobian and decaying foam
//! for the water to sample. On a CPU adapter (lavapipe) the evolve and the transforms run on the
//! CPU instead (rustfft, a thread per cascade: several times faster there than the compute
//! passes), the work buffers are uploaded and the same resolve pass runs (see
//! [`OceanPass::transform_on_cpu`]).
//! Three cascades with non-commensurate patch lengths (233, 37.3, 5.9 m) split the band.
//! Reads: nothing of the frame. Writes: ocean.displacement, ocean.derivatives.
//! Taps: ocean.spectrum, ocean.cascade{0,1,2}.{displacement,slope,jacobian,foam}.
//! Shaders: shaders/passes/ocean_evolve.wgsl, ocean_fft.wgsl, ocean_resolve.wgsl


use super::{ran, reused, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::scene::ocean::{patch_lengths, Cascade, SlopeBudget, Transform2d};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::ocean::*;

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

/// The FFT size a preset's ocean runs at: its `fft_size` (a power of two, 16-1024) where set,
/// else its quality's.
pub fn fft_size_of(p: &OceanParams) -> usize {
    match p.fft_size {
        0 => fft_size(p.quality),
        n => 1usize << (n.clamp(16, 1024).ilog2()),
    }
}

const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const RO: BindingKind = BindingKind::Storage { read_only: true };
const RW: BindingKind = BindingKind::Storage { read_only: false };
const STORE: BindingKind = BindingKind::StorageTexture { format: wgpu::TextureFormat::Rgba16Float, dim: TexDim::D2Array };
const CS: &[EntryDecl] = &[EntryDecl { name: "cs_main", stage: Stage::Compute }];

pub const EVOLVE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::evolve",
    shader: "passes/ocean_evolve.wgsl",
    entries: CS,
    groups: &[&[BindingDecl::uniform(0, &crate::render::passes::ocean::OceanFrameGpu::LAYOUT, C), BindingDecl::new(1, RO, C), BindingDecl::new(2, RW, C), BindingDecl::new(3, RW, C), BindingDecl::new(4, STORE, C)]],
};

pub const FFT_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::fft",
    shader: "passes/ocean_fft.wgsl",
    entries: CS,
    groups: &[&[BindingDecl::uniform(0, &crate::render::passes::ocean::FftStageGpu::LAYOUT, C), BindingDecl::new(1, RO, C), BindingDecl::new(2, RO, C), BindingDecl::new(3, RW, C), BindingDecl::new(4, RW, C)]],
};

/// Two or three stages in one dispatch (`cs_fused`), the same shader and bindings.
pub const FFT_FUSED_PIPELINE: PipelineDecl = PipelineDecl { label: "ocean::fft_fused", entries: &[EntryDecl { name: "cs_fused", stage: Stage::Compute }], ..FFT_PIPELINE };

pub const RESOLVE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ocean::resolve",
    shader: "passes/ocean_resolve.wgsl",
    entries: CS,
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::ocean::OceanFrameGpu::LAYOUT, C),
        BindingDecl::new(1, RO, C),
        BindingDecl::new(2, RO, C),
        BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2Array }, C),
        BindingDecl::new(4, STORE, C),
        BindingDecl::new(5, STORE, C),
    ]],
};

crate::uniform! {
    /// Mirrors `OceanFrame` in shaders/lib/ocean.wgsl.
    pub struct OceanFrameGpu {
        pub params: [f32; 4],
        pub lengths: [f32; 4],
        pub foam: [f32; 4],
        pub breaking: [f32; 4],
    }
}

crate::uniform! {
    /// Mirrors `Stage` in shaders/passes/ocean_fft.wgsl.
    pub struct FftStageGpu {
        /// N, butterfly span of the (first) stage (1 << stage), columns (1) or rows (0), stages
        /// of a fused dispatch (2 or 3; 1 for a single stage).
        pub params: [u32; 4],
    }
}

/// An array texture of the three cascades with its views.
#[derive(Clone)]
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
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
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
    /// Each dispatch's parameters and how many stages it does (1-3), rows then columns.
    stages: Vec<(wgpu::Buffer, u32)>,
    spectrum: CascadeTexture,
    displacement: CascadeTexture,
    /// The pair of work buffers the last run's transform left its result in (0 or 2).
    result: std::sync::atomic::AtomicUsize,
}

/// The ocean of one frame, as the water reads it: displacement, and slopes, Jacobian and foam
/// per cascade, with the slope variance the shading adds below the grid.
#[derive(Clone)]
pub struct OceanFields {
    pub n: u32,
    pub spectrum: CascadeTexture,
    pub displacement: CascadeTexture,
    pub derivatives: CascadeTexture,
    /// Patch length of each cascade (m).
    pub lengths: [f32; CASCADES],
    /// Slope variance per cascade and below the grids.
    pub slopes: SlopeBudget,
    /// The direction the wind blows towards on the water (x, z; unit) and its speed (m/s).
    pub wind: ([f32; 2], f32),
    /// Expected significant wave height (m; 0 for Phillips, whose units are not metres).
    pub hs_m: f32,
    /// How far the drawn surface can move from its grid point (the displacement's units, m
    /// but for Phillips): across, along the vertical. See [`OceanPass::reach`].
    pub reach: [f32; 2],
}

/// A view's ocean history: the foam carries from frame to frame (see [`crate::render::View`]).
pub struct OceanHistory {
    /// The previous and the current derivatives (foam in w), at one FFT size.
    derivatives: Option<(usize, [CascadeTexture; 2])>,
    current: usize,
    last_time: Option<f32>,
    /// Tells this view's history from another's (the pass's fields are shared by the views).
    token: u64,
}

impl Default for OceanHistory {
    fn default() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        OceanHistory { derivatives: None, current: 0, last_time: None, token: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed) }
    }
}

/// What the ocean's last run was computed from: the same again, with no time gone by and the
/// foam carried on, computes the same fields.
#[derive(Clone, PartialEq)]
struct RunKey {
    history: u64,
    current: usize,
    frame: [u8; std::mem::size_of::<OceanFrameGpu>()],
    uploads: u32,
    built: u64,
    cpu: bool,
}

impl OceanHistory {
    /// The next frame starts its foam afresh.
    pub fn reset(&mut self) {
        self.last_time = None;
    }
}

pub struct OceanPass {
    evolve: PipelineId,
    fft: PipelineId,
    fft_fused: PipelineId,
    resolve: PipelineId,
    uniform: wgpu::Buffer,
    sized: Option<Sized>,
    /// The parameters h0 was sampled from.
    spectrum_of: Option<(OceanParams, usize)>,
    /// Where the slopes of the sampled sea are (for the water's roughness and the breaking).
    pub slopes: SlopeBudget,
    /// Patch lengths of the sampled sea (m).
    pub lengths: [f32; CASCADES],
    /// Expected significant wave height of the sampled sea, 4 σ of its heights (m).
    pub hs_m: f32,
    /// The largest RMS the sampled heights reach at any time, summed over the cascades (the
    /// displacement's units): per wave vector |h(k, t)| ≤ |h0(k)| + |h0(-k)|.
    pub height_rms_bound: f32,
    pub uploads: u32,
    /// Reuse the last run's fields when nothing they depend on changed (default true; off
    /// runs the ocean every frame, for timing it).
    pub reuse: bool,
    last_run: Option<RunKey>,
    /// Evolve and transform the spectra on the CPU and upload the result for the resolve pass
    /// (default: on a CPU adapter, where rustfft is several times faster than the compute
    /// passes; `PAVILION_OCEAN_FFT=cpu` or `gpu` chooses). The fields agree with the GPU's
    /// transform to f32 rounding (tests/ocean.rs); the CPU time counts in the pass's time.
    pub transform_on_cpu: bool,
    /// The cascades' initial spectra as sampled, and a planned transform for each.
    cpu: Option<(Vec<Cascade>, Vec<Transform2d>)>,
}

/// Whether the ocean transforms on the CPU on an adapter of `device_type`: `PAVILION_OCEAN_FFT`
/// (`cpu` or `gpu`) where set, else on a CPU adapter.
pub fn transform_on_cpu(device_type: wgpu::DeviceType) -> bool {
    match std::env::var("PAVILION_OCEAN_FFT").map(|v| v.to_ascii_lowercase()).as_deref() {
        Ok("cpu") => true,
        Ok("gpu") => false,
        _ => device_type == wgpu::DeviceType::Cpu,
    }
}

/// A work buffer's texels: two complex values each.
pub type Work = Vec<[f32; 4]>;

/// One cascade's work at time `t` as the GPU's evolve and transform leave it: the eight fields
/// packed two per complex value, (h, Dx, Dz, ∂h/∂x) and (∂h/∂z, ∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z), before
/// the (-1)^(x+z) factor; and the spectrum tap's texels (|h(k, t)|, |h0(k)|, |k|).
fn cpu_work(c: &Cascade, transform: &mut Transform2d, t: f32, choppiness: f32) -> (Work, Work, Vec<[half::f16; 4]>) {
    let n = c.size;
    let h = c.h_at(t);
    let mut s = crate::scene::ocean::packed_spectra_of(c, &h, choppiness);
    for field in s.iter_mut() {
        transform.inverse(field);
    }
    let a = (0..n * n).map(|i| [s[0][i].re, s[0][i].im, s[1][i].re, s[1][i].im]).collect();
    let b = (0..n * n).map(|i| [s[2][i].re, s[2][i].im, s[3][i].re, s[3][i].im]).collect();
    let half = (n / 2) as f32;
    let dk = std::f32::consts::TAU / c.length;
    let f16 = half::f16::from_f32;
    let tap = (0..n * n)
        .map(|i| {
            let k = glam::Vec2::new((i % n) as f32 - half, (i / n) as f32 - half) * dk;
            [f16(h[i].norm()), f16(c.h0[i].norm()), f16(k.length()), f16(1.0)]
        })
        .collect();
    (a, b, tap)
}

impl OceanPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        OceanPass {
            evolve: cache.register(&EVOLVE_PIPELINE, PipelineKind::Compute),
            fft: cache.register(&FFT_PIPELINE, PipelineKind::Compute),
            fft_fused: cache.register(&FFT_FUSED_PIPELINE, PipelineKind::Compute),
            resolve: cache.register(&RESOLVE_PIPELINE, PipelineKind::Compute),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ocean::frame"),
                size: std::mem::size_of::<OceanFrameGpu>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sized: None,
            spectrum_of: None,
            slopes: SlopeBudget::default(),
            lengths: crate::scene::ocean::PATCH_LENGTHS,
            hs_m: 0.0,
            height_rms_bound: 0.0,
            uploads: 0,
            reuse: true,
            last_run: None,
            transform_on_cpu: false,
            cpu: None,
        }
    }

    fn make_sized(device: &wgpu::Device, n: usize) -> Sized {
        let count = (CASCADES * n * n) as u64;
        let buffer = |label, size: u64, usage| device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
        let work_usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let log = n.trailing_zeros();
        // One uniform per dispatch: the table is fixed for a size. Stages go three at a time
        // while three are left in a direction.
        let mut stages = Vec::new();
        for columns in [0u32, 1] {
            let mut s = 0;
            while s < log {
                let count = (log - s).min(3);
                let data = FftStageGpu { params: [n as u32, 1u32 << s, columns, count] };
                let buffer = wgpu::util::DeviceExt::create_buffer_init(
                    device,
                    &wgpu::util::BufferInitDescriptor { label: Some("ocean::stage"), contents: bytemuck::bytes_of(&data), usage: wgpu::BufferUsages::UNIFORM },
                );
                stages.push((buffer, count));
                s += count;
            }
        }
        Sized {
            n,
            h0: buffer("ocean::h0", count * 8, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST),
            work: std::array::from_fn(|_| buffer("ocean::work", count * 16, work_usage)),
            stages,
            spectrum: CascadeTexture::new(device, "ocean::spectrum", n as u32),
            displacement: CascadeTexture::new(device, "ocean::displacement", n as u32),
            result: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    /// Evolves and transforms the ocean to `time_s`, the foam carried on from the view's last frame.
    pub fn record(&mut self, f: &mut Frame, history: &mut OceanHistory, p: &OceanParams, time_s: f32) -> Outcome<OceanFields> {
        let n = fft_size_of(p);
        if self.sized.as_ref().is_none_or(|s| s.n != n) {
            self.sized = Some(Self::make_sized(f.device, n));
            self.spectrum_of = None;
        }
        if history.derivatives.as_ref().is_none_or(|(hn, _)| *hn != n) {
            let make = |label| CascadeTexture::new(f.device, label, n as u32);
            history.derivatives = Some((n, [make("ocean::derivatives0"), make("ocean::derivatives1")]));
            (history.current, history.last_time) = (0, None);
        }
        let on_cpu = self.transform_on_cpu;
        let gpu_transform = (f.cache.get_compute(self.evolve), f.cache.get_compute(self.fft), f.cache.get_compute(self.fft_fused));
        let (Some(resolve), true) = (f.cache.get_compute(self.resolve), on_cpu || matches!(gpu_transform, (Some(_), Some(_), Some(_)))) else {
            return Err(Skip::NOT_COMPILED);
        };
        if self.sized.is_none() || history.derivatives.is_none() {
            return Err(Skip::NOT_COMPILED);
        }
        // The spectrum depends on everything but the foam and the quality's timing.
        let key = (OceanParams { foam_threshold: 0.0, foam_gain: 0.0, foam_decay_s: 0.0, foam_plume_m: 0.0, choppiness: 0.0, ..p.clone() }, n);
        if self.spectrum_of.as_ref() != Some(&key) {
            let mut h0 = Vec::with_capacity(CASCADES * n * n);
            let (mut resolved, mut heights, mut filtered_out) = ([0.0; CASCADES], 0.0, [0.0; CASCADES]);
            let mut rms_bound = 0.0;
            let mut cascades = Vec::with_capacity(CASCADES);
            for (i, r) in resolved.iter_mut().enumerate() {
                let c = Cascade::new(p, i, n);
                *r = c.slope_variance;
                heights += c.height_variance;
                rms_bound += c.height_rms_bound();
                filtered_out[i] = (c.slope_variance - c.filtered_slope_variance).max(0.0);
                h0.extend(c.h0.iter().map(|v| [v.re, v.im]));
                cascades.push(c);
            }
            let transforms = match self.cpu.take() {
                Some((_, t)) if t.first().is_some_and(|t| t.size() == n) => t,
                _ => (0..CASCADES).map(|_| Transform2d::new(n)).collect(),
            };
            self.cpu = Some((cascades, transforms));
            self.slopes = SlopeBudget { filtered_out, ..SlopeBudget::new(resolved, p) };
            self.lengths = patch_lengths(p);
            // Phillips is in the seed's units, not metres.
            self.hs_m = if p.spectrum == crate::settings::passes::SpectrumKind::Phillips { 0.0 } else { 4.0 * heights.sqrt() };
            self.height_rms_bound = rms_bound;
            if let Some(sized) = &self.sized {
                f.queue.write_buffer(&sized.h0, 0, bytemuck::cast_slice(&h0));
            }
            self.spectrum_of = Some(key);
            self.uploads += 1;
        }
        let dt = history.last_time.map_or(0.0, |t| (time_s - t).abs().min(1.0));
        let keep = if history.last_time.is_some() { 1.0 } else { 0.0 };
        let l = self.lengths;
        // Breaking is judged on the linear sea's own displacement (λ = 1), not the drawn one.
        let sigma = |c| self.slopes.jacobian_sigma_without(c, 1.0);
        // Bigger breakers carry their bubbles deeper and the foam lasts while they rise: the
        // decay time grows with the simulated sea's significant height, and the cover at
        // balance (birth rate x lifetime) with it.
        let lasting = 1.0 + self.hs_m / p.foam_plume_m.max(0.1);
        let frame = OceanFrameGpu {
            params: [n as f32, crate::scene::ocean::loop_time(time_s), p.choppiness, p.foam_decay_s * lasting],
            lengths: [l[0], l[1], l[2], std::f32::consts::TAU / crate::scene::ocean::LOOP_S],
            foam: [p.foam_threshold, p.foam_gain * lasting, dt, keep],
            breaking: [sigma(0), sigma(1), sigma(2), self.slopes.unresolved.sqrt()],
        };
        // At the same time as the last run, which carried its own foam on unchanged (no time
        // passed: the foam keeps what it had), the fields would come out the same.
        let run = RunKey {
            history: history.token,
            current: history.current,
            frame: bytemuck::bytes_of(&frame).try_into().unwrap_or([0; std::mem::size_of::<OceanFrameGpu>()]),
            uploads: self.uploads,
            built: f.cache.built(&[self.evolve, self.fft, self.fft_fused, self.resolve]),
            cpu: on_cpu,
        };
        let (Some(sized), Some((_, derivatives))) = (self.sized.as_ref(), history.derivatives.as_ref()) else { return Err(Skip::NOT_COMPILED) };
        let still = frame.foam[2] == 0.0 && frame.foam[3] == 1.0;
        if self.reuse && still && self.last_run.as_ref() == Some(&run) {
            return reused(self.fields(sized, &derivatives[history.current], p), "the sea's time, settings and foam are those of the last frame; its fields are reused");
        }
        self.last_run = None;
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&frame));
        // On the CPU: each cascade evolved and transformed on a thread of its own, uploaded
        // into the work buffers the resolve reads.
        let cpu_work = match (on_cpu, self.cpu.as_mut()) {
            (true, Some((cascades, transforms))) => {
                let started = std::time::Instant::now();
                let (t, choppiness) = (time_s, p.choppiness);
                let work: Vec<_> = std::thread::scope(|scope| {
                    let jobs: Vec<_> = cascades.iter().zip(transforms.iter_mut()).map(|(c, tr)| scope.spawn(move || cpu_work(c, tr, t, choppiness))).collect();
                    jobs.into_iter().filter_map(|j| j.join().ok()).collect()
                });
                if work.len() != CASCADES {
                    return Err(Skip("the ocean's transform on the CPU failed".into()));
                }
                // Each cascade where the GPU's evolve would have put it: its layer, its slice.
                for (c, (a, b, tap)) in work.iter().enumerate() {
                    let offset = (c * n * n * std::mem::size_of::<[f32; 4]>()) as u64;
                    f.queue.write_buffer(&sized.work[0], offset, bytemuck::cast_slice(a));
                    f.queue.write_buffer(&sized.work[1], offset, bytemuck::cast_slice(b));
                    f.queue.write_texture(
                        wgpu::TexelCopyTextureInfo { origin: wgpu::Origin3d { x: 0, y: 0, z: c as u32 }, ..sized.spectrum.texture.as_image_copy() },
                        bytemuck::cast_slice(tap),
                        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(8 * n as u32), rows_per_image: Some(n as u32) },
                        wgpu::Extent3d { width: n as u32, height: n as u32, depth_or_array_layers: 1 },
                    );
                }
                Some(started.elapsed().as_secs_f64() * 1e3)
            }
            _ => None,
        };
        let result = if cpu_work.is_some() || sized.stages.len() % 2 == 0 { 0 } else { 2 };
        sized.result.store(result, std::sync::atomic::Ordering::Relaxed);
        let tex = wgpu::BindingResource::TextureView;
        let w = &sized.work;
        // The compute passes' transform, where it runs: the evolve's group and each stage's.
        let transform = (cpu_work.is_none()).then(|| {
            let evolve = super::bind_group(
                f.device,
                "ocean::evolve",
                f.cache.layout(self.evolve, 0),
                &[self.uniform.as_entire_binding(), sized.h0.as_entire_binding(), w[0].as_entire_binding(), w[1].as_entire_binding(), tex(&sized.spectrum.view)],
            );
            // Stage s reads pair s % 2 and writes the other: (0, 1) -> (2, 3) -> (0, 1) ...
            let stages: Vec<wgpu::BindGroup> = sized
                .stages
                .iter()
                .enumerate()
                .map(|(s, (u, _))| {
                    let (src, dst) = if s % 2 == 0 { (0, 2) } else { (2, 0) };
                    super::bind_group(
                        f.device,
                        "ocean::fft",
                        f.cache.layout(self.fft, 0),
                        &[u.as_entire_binding(), w[src].as_entire_binding(), w[src + 1].as_entire_binding(), w[dst].as_entire_binding(), w[dst + 1].as_entire_binding()],
                    )
                })
                .collect();
            (evolve, stages)
        });
        let next = 1 - history.current;
        let r_bind = super::bind_group(
            f.device,
            "ocean::resolve",
            f.cache.layout(self.resolve, 0),
            &[
                self.uniform.as_entire_binding(),
                w[result].as_entire_binding(),
                w[result + 1].as_entire_binding(),
                tex(&derivatives[history.current].view),
                tex(&sized.displacement.view),
                tex(&derivatives[next].view),
            ],
        );
        let g = (n as u32).div_ceil(8);
        if let Some(ms) = cpu_work {
            f.host_time("ocean", ms);
        }
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("ocean"), timestamp_writes: f.timer.compute_pass("ocean") });
        if let (Some((e_bind, stage_binds)), (Some(evolve), Some(fft), Some(fused))) = (&transform, gpu_transform) {
            pass.set_pipeline(evolve);
            pass.set_bind_group(0, e_bind, &[]);
            pass.dispatch_workgroups(g, g, CASCADES as u32);
            for (b, &(_, count)) in stage_binds.iter().zip(&sized.stages) {
                // An invocation per butterfly of the first stage, else per four of them.
                pass.set_pipeline(if count == 1 { fft } else { fused });
                pass.set_bind_group(0, b, &[]);
                let per_line = if count == 1 { n / 2 } else { n / 8 };
                pass.dispatch_workgroups((per_line as u32).div_ceil(64), n as u32, CASCADES as u32);
            }
        }
        pass.set_pipeline(resolve);
        pass.set_bind_group(0, &r_bind, &[]);
        pass.dispatch_workgroups(g, g, CASCADES as u32);
        drop(pass);
        history.current = next;
        history.last_time = Some(time_s);
        self.last_run = Some(RunKey { current: next, ..run });
        ran(self.fields(sized, &derivatives[next], p), "passes.ocean.enabled")
    }

    fn fields(&self, sized: &Sized, derivatives: &CascadeTexture, p: &OceanParams) -> OceanFields {
        OceanFields {
            n: sized.n as u32,
            spectrum: sized.spectrum.clone(),
            displacement: sized.displacement.clone(),
            derivatives: derivatives.clone(),
            lengths: self.lengths,
            slopes: self.slopes,
            hs_m: self.hs_m,
            reach: self.reach(p),
            wind: (crate::scene::ocean::wind_direction(p).to_array(), p.wind_speed),
        }
    }

    /// How far the drawn surface can move from its grid point: across (the choppy
    /// displacement, λ times the heights' magnitude per wave) and up or down, each six times
    /// the heights' largest RMS. A Gaussian sea passes six sigma at one point in 10⁹; a single
    /// swell, a sinusoid, peaks at 1.4 times its RMS.
    pub fn reach(&self, p: &OceanParams) -> [f32; 2] {
        let v = 6.0 * self.height_rms_bound;
        [v * p.choppiness.abs(), v]
    }

    pub fn size(&self) -> Option<usize> {
        self.sized.as_ref().map(|s| s.n)
    }

    /// Reads back the transformed work buffers of the last frame: per cascade the eight
    /// fields, before the (-1)^(x+z) factor is applied (the raw FFT output).
    pub fn read_work(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(Work, Work), String> {
        let s = self.sized.as_ref().ok_or("the ocean has not run")?;
        let result = s.result.load(std::sync::atomic::Ordering::Relaxed);
        let read = |buf: &wgpu::Buffer| -> Result<Vec<[f32; 4]>, String> {
            let bytes = crate::gpu::read_buffer(device, queue, buf).map_err(|e| e.to_string())?;
            Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&bytes).to_vec())
        };
        Ok((read(&s.work[result])?, read(&s.work[result + 1])?))
    }
}

impl Pass for OceanPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&EVOLVE_PIPELINE, &FFT_PIPELINE, &FFT_FUSED_PIPELINE, &RESOLVE_PIPELINE];
    const TAPS: &'static [&'static str] = &[
        "ocean.spectrum",
        "ocean.cascade0.displacement",
        "ocean.cascade0.slope",
        "ocean.cascade0.jacobian",
        "ocean.cascade0.foam",
        "ocean.cascade1.displacement",
        "ocean.cascade1.slope",
        "ocean.cascade1.jacobian",
        "ocean.cascade1.foam",
        "ocean.cascade2.displacement",
        "ocean.cascade2.slope",
        "ocean.cascade2.jacobian",
        "ocean.cascade2.foam",
    ];

    fn new(init: &mut PassInit) -> Self {
        OceanPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("ocean")?;
        field_tap(last.ocean.ok_or("the ocean has not run")?, name)
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let on = |p: &mut Preset| p.passes.ocean.enabled = true;
        let knobs = PassKnobs::new("ocean", &["ocean", "water"], base, on, |p| p.passes.ocean.quality = Quality::Reference);
        Some(knobs.knob("quality (FFT size)", &Quality::ALL, |p, q| p.passes.ocean.quality = q).beyond("FFT 1024", |p| p.passes.ocean.fft_size = 1024))
    }
}

/// A tap of an ocean's fields (also after an ocean step outside a frame).
pub fn field_tap(fields: &OceanFields, n: &str) -> Result<TapSpec, String> {
    let size = fields.n;
    let (view, ch) = if n == "ocean.spectrum" {
        (fields.spectrum.layer(0), 0)
    } else {
        let unknown = || super::unknown_tap(n);
        let rest = n.strip_prefix("ocean.cascade").ok_or_else(unknown)?;
        let (i, what) = rest.split_once('.').ok_or_else(unknown)?;
        let i: u32 = i.parse().ok().filter(|&i| i < 3).ok_or_else(unknown)?;
        let (t, ch) = match what {
            "displacement" => (&fields.displacement, 0),
            "slope" => (&fields.derivatives, 0),
            "jacobian" => (&fields.derivatives, 3),
            "foam" => (&fields.derivatives, 4),
            _ => return Err(unknown()),
        };
        (t.layer(i), ch)
    };
    Ok(TapSpec { source: TapSource::Color(view, ch), kind: TapKind::Data, size: (size, size) })
}
