//! The passes, in frame order. Each pass is one module here, one shader under
//! `shaders/passes/`, one preset key `passes.<name>`, one timer label and the prefix of its taps.

pub mod bloom;
pub mod clouds;
pub mod dof;
pub mod environment;
pub mod flare;
pub mod fxaa;
pub mod gbuffer;
pub mod lanterns;
pub mod lighting;
pub mod ocean;
pub mod particles;
pub mod reflection;
pub mod shadows;
pub mod sky;
pub mod ssao;
pub mod tonemap;
pub mod transparent;
pub mod volumetrics;
pub mod water;

pub use crate::settings::passes::*;

use crate::render::frame::FrameSetup;
use crate::render::pipelines::{PipelineCache, PipelineKind, RenderState};
use crate::render::targets::Targets;
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::shader::PipelineDecl;

/// A pass as the UI and reports list it.
#[derive(Clone, Copy, Debug)]
pub struct PassInfo {
    pub name: &'static str,
    pub doc: &'static str,
    pub taps: &'static [&'static str],
}

/// Why a pass did not run this frame, said so a user can act on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Skip(pub std::borrow::Cow<'static, str>);

impl Skip {
    /// A pipeline the pass needs has not compiled (its errors are in the console).
    pub const NOT_COMPILED: Skip = Skip(std::borrow::Cow::Borrowed("its pipeline has not compiled"));
}

/// What a pass hands the passes after it, with why it ran; `recorded` is false when its
/// output from an earlier frame is still valid and nothing had to be recorded.
pub struct Done<T> {
    pub out: T,
    pub why: &'static str,
    pub recorded: bool,
}

/// A pass's result: its typed output, or why it was skipped.
pub type Outcome<T> = Result<Done<T>, Skip>;

/// The pass recorded its work this frame, for the reason `why`.
pub fn ran<T>(out: T, why: &'static str) -> Outcome<T> {
    Ok(Done { out, why, recorded: true })
}

/// The pass recorded nothing: its earlier output still holds, for the reason `why`.
pub fn reused<T>(out: T, why: &'static str) -> Outcome<T> {
    Ok(Done { out, why, recorded: false })
}

/// `Ok` when `cond` holds, else a skip for the reason `why`.
pub fn gate(cond: bool, why: &'static str) -> Result<(), Skip> {
    if cond { Ok(()) } else { Err(Skip(why.into())) }
}

/// `Ok` when `passes.<pass>.enabled` is on, else the skip that says it is off.
pub fn enabled(on: bool, pass: &'static str) -> Result<(), Skip> {
    if on { Ok(()) } else { Err(Skip(format!("passes.{pass}.enabled is false").into())) }
}

/// What a pass is created with.
pub struct PassInit<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub cache: &'a mut PipelineCache,
    /// Blue noise shared by the passes that jitter their marches (clouds, volumetrics).
    pub blue_noise: &'a wgpu::TextureView,
}

/// The last frame, as a pass's taps see it.
pub struct LastFrame<'a> {
    pub targets: &'a Targets,
    pub frame: &'a FrameSetup,
    /// The passes that ran.
    pub ran: &'a [&'static str],
    /// The view's environment the frame was lit by, when captured.
    pub environment: Option<&'a environment::Environment>,
    /// The ocean fields the frame used, when the ocean ran.
    pub ocean: Option<&'a ocean::OceanFields>,
}

impl LastFrame<'_> {
    /// `Ok` if `pass` ran in the last frame, else the error a tap of it reports.
    pub fn ran(&self, pass: &str) -> Result<(), String> {
        if self.ran.contains(&pass) { Ok(()) } else { Err(format!("the {pass} pass did not run in the last frame")) }
    }

    /// A tap of one channel (or all, 0) of a frame-sized target.
    pub fn full(&self, view: &wgpu::TextureView, channel: u32, kind: TapKind) -> TapSpec {
        TapSpec { source: TapSource::Color(view.clone(), channel), kind, size: (self.targets.width, self.targets.height) }
    }
}

/// Where a tap lives: the texture to copy, how to read it, its size.
pub struct TapSpec {
    pub source: TapSource,
    pub kind: TapKind,
    pub size: (u32, u32),
}

impl TapSpec {
    /// A colour target's channel (0 = all) at the target's own size.
    pub fn of(t: &crate::render::targets::Target, channel: u32, kind: TapKind) -> TapSpec {
        TapSpec { source: TapSource::Color(t.view.clone(), channel), kind, size: (t.texture.width(), t.texture.height()) }
    }
}

/// The error for a tap name a pass does not have.
pub fn unknown_tap(name: &str) -> String {
    format!("unknown tap '{name}'; taps are: {}", tap_names().join(", "))
}

/// What every pass declares besides its typed `record`: the pipelines it builds, its taps
/// and its quality knobs. Registered once in [`crate::for_each_pass`].
pub trait Pass: Sized {
    /// Every pipeline the pass creates (validated by `pavilion check`).
    const PIPELINES: &'static [&'static PipelineDecl];
    /// Its debug taps, each `<pass>.<thing>`.
    const TAPS: &'static [&'static str] = &[];
    fn new(init: &mut PassInit) -> Self;
    /// Where tap `name` (one of [`Pass::TAPS`]) of the last frame lives, or why it does not exist.
    fn tap(&self, name: &str, _last: &LastFrame) -> Result<TapSpec, String> {
        Err(unknown_tap(name))
    }
    /// The knobs `tradeoff` measures and the workbench's frame budget chooses from; `None`
    /// for a pass without quality levels.
    fn knobs(_base: &Preset) -> Option<PassKnobs> {
        None
    }
}

/// One setting of one knob.
#[derive(Clone, Debug)]
pub struct Variant {
    pub knob: &'static str,
    pub value: String,
    pub preset: Preset,
}

/// The knobs of a pass and its reference.
pub struct PassKnobs {
    pub pass: &'static str,
    /// The passes whose GPU time the knobs change (shadow filtering runs in `lighting`).
    pub cost: &'static [&'static str],
    pub reference: Preset,
    pub variants: Vec<Variant>,
    /// The base preset with the pass turned on: what each variant changes one knob of.
    pub on: Preset,
    /// A setting beyond the reference, more accurate still, if the pass has one: what the
    /// reference's convergence is checked against (else the reference supersampled).
    pub beyond: Option<(&'static str, Preset)>,
}

impl PassKnobs {
    /// Knobs of `pass` measured in the passes `cost`; `on` turns the pass on in `base` (and
    /// anything else every variant needs), `reference` sets every knob at its most accurate.
    pub fn new(pass: &'static str, cost: &'static [&'static str], base: &Preset, on: impl Fn(&mut Preset), reference: impl Fn(&mut Preset)) -> PassKnobs {
        let mut base = base.clone();
        on(&mut base);
        let mut r = base.clone();
        reference(&mut r);
        PassKnobs { pass, cost, reference: r, variants: Vec::new(), on: base, beyond: None }
    }

    /// A setting beyond the reference, called `what`: `set` on the reference.
    pub fn beyond(mut self, what: &'static str, set: impl Fn(&mut Preset)) -> PassKnobs {
        let mut p = self.reference.clone();
        set(&mut p);
        self.beyond = Some((what, p));
        self
    }

    /// Adds one variant per value of knob `knob`, each `set` on the pass turned on.
    pub fn knob<T: std::fmt::Debug + Copy>(mut self, knob: &'static str, values: &[T], set: impl Fn(&mut Preset, T)) -> PassKnobs {
        for &v in values {
            let mut p = self.on.clone();
            set(&mut p, v);
            self.variants.push(Variant { knob, value: format!("{v:?}"), preset: p });
        }
        self
    }
}

/// The renderer's passes, the pass list, taps, knobs and pipelines, from the registry.
macro_rules! pass_set {
    ($($name:ident: $params:ident, $pass:ident, $doc:literal;)*) => {
        /// Every pass of the renderer, one field per registry line.
        pub struct PassSet {
            $( pub $name: $name::$pass, )*
        }

        impl PassSet {
            pub fn new(init: &mut PassInit) -> PassSet {
                PassSet { $( $name: <$name::$pass as Pass>::new(init), )* }
            }

            /// Where tap `name` of the last frame lives: the pass its prefix names answers.
            pub fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
                let pass = name.split('.').next().unwrap_or_default();
                match pass {
                    $( stringify!($name) if <$name::$pass as Pass>::TAPS.contains(&name) => self.$name.tap(name, last), )*
                    _ => Err(unknown_tap(name)),
                }
            }
        }

        /// Every pass in frame order.
        pub const PASSES: &[PassInfo] = &[$( PassInfo { name: stringify!($name), doc: $doc, taps: <$name::$pass as Pass>::TAPS }, )*];

        /// The knobs of pass `name`, from `base`; `None` when it has no quality levels.
        pub fn knobs(base: &Preset, name: &str) -> Option<PassKnobs> {
            match name {
                $( stringify!($name) => <$name::$pass as Pass>::knobs(base), )*
                _ => None,
            }
        }

        /// Every pipeline the renderer creates, for `pavilion check`.
        pub fn pipelines() -> Vec<&'static PipelineDecl> {
            let mut all: Vec<&'static PipelineDecl> = Vec::new();
            $( all.extend_from_slice(<$name::$pass as Pass>::PIPELINES); )*
            all.extend([&crate::render::taps::COLOR_PIPELINE, &crate::render::taps::DEPTH_PIPELINE, &crate::render::brdf::PROBE_PIPELINE, &crate::render::brdf::PHASE_PROBE_PIPELINE, &crate::render::floor::PIPELINE, &crate::render::viewport::PIPELINE, &crate::render::viewport::RANGE_PIPELINE, &crate::render::health::PIPELINE]);
            all
        }
    };
}

crate::for_each_pass!(pass_set);

/// The pass a pipeline shader belongs to (`passes/sky_view.wgsl` is `sky`'s); None for modules.
pub fn shader_pass(file: &str) -> Option<&'static str> {
    let stem = file.strip_prefix("passes/")?.strip_suffix(".wgsl")?;
    PASSES
        .iter()
        .map(|p| p.name)
        .filter(|n| stem == *n || stem.strip_prefix(n).is_some_and(|r| r.starts_with('_')))
        .max_by_key(|n| n.len())
}

/// The tap that holds what a pass shader writes (its pass's output as it leaves the pass):
/// where the expression probe of that shader is seen.
pub fn probe_tap(shader: &str) -> Option<&'static str> {
    Some(match shader {
        "passes/lighting.wgsl" | "passes/water.wgsl" | "passes/sky.wgsl" | "passes/particles.wgsl" | "passes/clouds_composite.wgsl"
        | "passes/volumetrics_composite.wgsl" | "passes/lanterns_light.wgsl" | "passes/dof.wgsl" => "lighting.hdr",
        "passes/ssao.wgsl" => "ssao.raw",
        "passes/ssao_blur.wgsl" => "ssao.blurred",
        "passes/tonemap.wgsl" => "tonemap.ldr",
        "passes/fxaa.wgsl" => "fxaa.ldr",
        "passes/dof_coc.wgsl" => "dof.coc",
        "passes/sky_transmittance.wgsl" => "sky.transmittance",
        "passes/sky_multiscatter.wgsl" => "sky.multiscatter",
        "passes/sky_view.wgsl" => "sky.view",
        "passes/volumetrics.wgsl" => "volumetrics.inscatter",
        _ => return None,
    })
}

/// Names of every tap, in frame order.
pub fn tap_names() -> Vec<&'static str> {
    PASSES.iter().flat_map(|p| p.taps.iter().copied()).collect()
}

/// The passes that have quality levels (knobs), in frame order.
pub fn passes_with_levels() -> Vec<&'static str> {
    PASSES.iter().map(|p| p.name).filter(|n| knobs(&Preset::default(), n).is_some()).collect()
}

/// A render pass that draws one full-screen triangle into `target`.
pub fn fullscreen_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &'static str,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    fullscreen_pass_with_depth(enc, label, target, load, None, timestamps)
}

/// A render pass that writes only `depth`, cleared to `clear` first: the shadow maps, the
/// lanterns' cube faces, the SSAO's surfaces.
pub fn depth_pass<'e>(enc: &'e mut wgpu::CommandEncoder, label: &'static str, depth: &wgpu::TextureView, clear: f32, timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// [`fullscreen_pass`] with the frame's depth bound read-only, for a pipeline of
/// [`fullscreen_over_surfaces`]; the passes may read the same depth as a texture.
pub fn fullscreen_pass_with_depth<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &'static str,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    depth: Option<&wgpu::TextureView>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: depth.map(|view| wgpu::RenderPassDepthStencilAttachment { view, depth_ops: None, stencil_ops: None }),
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Which pixels of the frame a full-screen pass shades, by a read-only test of the frame's
/// depth against its triangle's depth 0 (reverse-Z: nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Where {
    /// Those in front of which a surface was drawn (the stored depth is above 0).
    Surfaces,
    /// Those with nothing drawn in them: the sky.
    Sky,
}

/// `kind` (a full-screen pass) shading only the pixels `at` selects; the pass binds the
/// frame's depth with [`fullscreen_pass_with_depth`] and may read it as a texture too. A
/// branch that returned or discarded for the other pixels saved nothing on a driver that runs
/// both of its sides (lavapipe masks its SIMD lanes); the early depth test leaves whole blocks
/// out. The pixels left out keep what the target held (its clear colour, or what was there).
pub fn shading(kind: PipelineKind, at: Where) -> PipelineKind {
    let PipelineKind::Render(state) = kind else { return kind };
    PipelineKind::Render(RenderState {
        depth: Some(wgpu::DepthStencilState {
            format: crate::render::targets::DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(match at {
                Where::Surfaces => wgpu::CompareFunction::Less,
                Where::Sky => wgpu::CompareFunction::GreaterEqual,
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        ..state
    })
}

/// A full-screen pass of one colour target that shades only where a surface is.
pub fn fullscreen_over_surfaces(format: wgpu::TextureFormat) -> PipelineKind {
    shading(fullscreen(format), Where::Surfaces)
}

/// Pipeline state of a full-screen pass that writes one colour target.
pub fn fullscreen(format: wgpu::TextureFormat) -> PipelineKind {
    PipelineKind::Render(RenderState {
        scene_vertices: false,
        position_only: false,
        targets: vec![Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
        depth: None,
        cull: None,
    })
}

/// Blending a pass's (luminance, transmittance) over what the target has:
/// dst = src.rgb + dst.rgb * src.a — how the sky, clouds and fog composite.
pub fn over_blend() -> wgpu::BlendState {
    wgpu::BlendState {
        color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::SrcAlpha, operation: wgpu::BlendOperation::Add },
        alpha: wgpu::BlendComponent::REPLACE,
    }
}

/// Adding a pass's light to what the target has: dst = src.rgb + dst.rgb (flare, lanterns).
pub fn add_blend() -> wgpu::BlendState {
    wgpu::BlendState {
        color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::One, operation: wgpu::BlendOperation::Add },
        alpha: wgpu::BlendComponent::REPLACE,
    }
}

/// A pass without scene vertices (full-screen, or pulling its own) that blends its colour into
/// one target with `blend`, leaving the target's alpha as it was.
pub fn blended(format: wgpu::TextureFormat, blend: wgpu::BlendState) -> PipelineKind {
    PipelineKind::Render(RenderState {
        scene_vertices: false,
        position_only: false,
        targets: vec![Some(wgpu::ColorTargetState { format, blend: Some(blend), write_mask: wgpu::ColorWrites::COLOR })],
        depth: None,
        cull: None,
    })
}

/// A full-screen pass that composites over an HDR target with [`over_blend`].
pub fn fullscreen_over(format: wgpu::TextureFormat) -> PipelineKind {
    blended(format, over_blend())
}

/// A bilinear sampler with `address` on every axis.
pub fn linear_sampler(device: &wgpu::Device, label: &'static str, address: wgpu::AddressMode) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        address_mode_u: address,
        address_mode_v: address,
        address_mode_w: address,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

/// A uniform buffer for one `T` (a struct declared with [`crate::uniform`]).
/// The scene's depth test: reverse-Z (nearer is greater), writing the depth or not.
pub fn scene_depth_test(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: crate::render::targets::DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::Greater),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

pub fn uniform_buffer<T: bytemuck::Pod>(device: &wgpu::Device, label: &'static str) -> wgpu::Buffer {
    params_uniform_sized(device, label, std::mem::size_of::<T>() as u64)
}

/// A uniform buffer of `size` bytes for a pass's parameters.
pub fn params_uniform_sized(device: &wgpu::Device, label: &'static str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false })
}

/// A bind group with `resources` at bindings 0, 1, 2, ... in order.
pub fn bind_group(device: &wgpu::Device, label: &'static str, layout: &wgpu::BindGroupLayout, resources: &[wgpu::BindingResource]) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> =
        resources.iter().enumerate().map(|(i, r)| wgpu::BindGroupEntry { binding: i as u32, resource: r.clone() }).collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}
