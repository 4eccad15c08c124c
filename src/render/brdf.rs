//! The CPU mirror of shaders/lib/brdf.wgsl: the same Cook–Torrance terms in f64-free f32 Rust,
//! used as the oracle for the GPU lighting (tests/brdf.rs) and for numerical identities.

use glam::Vec3;

use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

pub const MIN_ALPHA: f32 = 0.002;

pub fn alpha_from_roughness(roughness: f32) -> f32 {
    let r = roughness.clamp(0.0, 1.0);
    (r * r).max(MIN_ALPHA)
}

/// GGX / Trowbridge-Reitz normal distribution.
pub fn d_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (std::f32::consts::PI * d * d)
}

/// Height-correlated Smith visibility V = G2 / (4 N·L N·V) (Heitz 2014).
pub fn v_smith_ggx_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    0.5 / (gv + gl).max(1e-7)
}

/// Exact Smith G1 for GGX: 2μ / (μ + sqrt(α² + (1 − α²) μ²)).
pub fn g1_smith_ggx(mu: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    2.0 * mu / (mu + (a2 + (1.0 - a2) * mu * mu).sqrt())
}

pub fn f_schlick(f0: Vec3, v_dot_h: f32) -> Vec3 {
    let f = (1.0 - v_dot_h.clamp(0.0, 1.0)).powi(5);
    f0 + (Vec3::ONE - f0) * f
}

#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub base_color: Vec3,
    pub roughness: f32,
    pub metalness: f32,
}

impl Surface {
    pub fn f0(&self) -> Vec3 {
        Vec3::splat(0.04).lerp(self.base_color, self.metalness)
    }
}

/// BRDF times N·L, as `brdf_cos` in the shader.
pub fn brdf_cos(s: &Surface, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return Vec3::ZERO;
    }
    let n_dot_v = n.dot(v).max(1e-4);
    let h = (v + l).normalize();
    let n_dot_h = n.dot(h).max(0.0);
    let v_dot_h = v.dot(h).max(0.0);
    let alpha = alpha_from_roughness(s.roughness);
    let f = f_schlick(s.f0(), v_dot_h);
    let spec = f * d_ggx(n_dot_h, alpha) * v_smith_ggx_correlated(n_dot_v, n_dot_l, alpha);
    let diffuse = (Vec3::ONE - f) * (1.0 - s.metalness) * s.base_color * std::f32::consts::FRAC_1_PI;
    (diffuse + spec) * n_dot_l
}

/// Mirrors `Probe` in shaders/debug/brdf_probe.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ProbeGpu {
    pub n: [f32; 4],
    pub v: [f32; 4],
    pub l: [f32; 4],
    pub base_rough: [f32; 4],
    pub metal: [f32; 4],
}

pub const PROBE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "brdf_probe::main",
    shader: "debug/brdf_probe.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[
        BindingDecl::new(0, BindingKind::Storage { read_only: true }, wgpu::ShaderStages::COMPUTE),
        BindingDecl::new(1, BindingKind::Storage { read_only: false }, wgpu::ShaderStages::COMPUTE),
    ]],
};

/// The phase-function probe (shaders/debug/phase_probe.wgsl): input (g, cos θ, 0, 0),
/// output (Rayleigh, Henyey–Greenstein, Cornette–Shanks, 0).
pub const PHASE_PROBE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "phase_probe::main",
    shader: "debug/phase_probe.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: PROBE_PIPELINE.groups,
};
