//! Pipeline declarations on the Rust side — shader file, entry points, bind-group layouts — and
//! the check that a composed shader really has them (naga reflection).

use naga::{AddressSpace, ImageClass, ImageDimension, ScalarKind, TypeInner};

use super::{ShaderError, ShaderLibrary};

pub use crate::util::uniform::UniformLayout;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
    Compute,
}

/// An entry point a pipeline needs.
#[derive(Clone, Copy, Debug)]
pub struct EntryDecl {
    pub name: &'static str,
    pub stage: Stage,
}

/// What sits at one binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// A uniform buffer; with the Rust struct uploaded to it, whose layout must match the
    /// WGSL struct's.
    Uniform(Option<&'static UniformLayout>),
    Storage { read_only: bool },
    /// A filterable float texture (`texture_2d<f32>` and friends).
    Texture { dim: TexDim },
    /// An unfilterable float texture (e.g. Rgba32Float without the filtering feature).
    TextureUnfilterable { dim: TexDim },
    DepthTexture { dim: TexDim },
    Sampler,
    ComparisonSampler,
    /// A write-only storage texture (compute outputs such as lookup tables).
    StorageTexture { format: wgpu::TextureFormat, dim: TexDim },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexDim {
    D2,
    D2Array,
    Cube,
    D3,
}

/// One binding of a bind group, with the stages that see it.
#[derive(Clone, Copy, Debug)]
pub struct BindingDecl {
    pub binding: u32,
    pub kind: BindingKind,
    pub visibility: wgpu::ShaderStages,
}

impl BindingDecl {
    pub const fn new(binding: u32, kind: BindingKind, visibility: wgpu::ShaderStages) -> Self {
        BindingDecl { binding, kind, visibility }
    }

    /// A uniform buffer holding the Rust struct with `layout`.
    pub const fn uniform(binding: u32, layout: &'static UniformLayout, visibility: wgpu::ShaderStages) -> Self {
        BindingDecl { binding, kind: BindingKind::Uniform(Some(layout)), visibility }
    }

    pub fn layout_entry(&self) -> wgpu::BindGroupLayoutEntry {
        use wgpu::{BindingType as B, TextureSampleType as S};
        let view = |d: TexDim| match d {
            TexDim::D2 => wgpu::TextureViewDimension::D2,
            TexDim::D2Array => wgpu::TextureViewDimension::D2Array,
            TexDim::Cube => wgpu::TextureViewDimension::Cube,
            TexDim::D3 => wgpu::TextureViewDimension::D3,
        };
        let ty = match self.kind {
            BindingKind::Uniform(_) => B::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
            BindingKind::Storage { read_only } => B::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            BindingKind::Texture { dim } => B::Texture { sample_type: S::Float { filterable: true }, view_dimension: view(dim), multisampled: false },
            BindingKind::TextureUnfilterable { dim } => {
                B::Texture { sample_type: S::Float { filterable: false }, view_dimension: view(dim), multisampled: false }
            }
            BindingKind::DepthTexture { dim } => B::Texture { sample_type: S::Depth, view_dimension: view(dim), multisampled: false },
            BindingKind::Sampler => B::Sampler(wgpu::SamplerBindingType::Filtering),
            BindingKind::ComparisonSampler => B::Sampler(wgpu::SamplerBindingType::Comparison),
            BindingKind::StorageTexture { format, dim } => {
                B::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension: view(dim) }
            }
        };
        wgpu::BindGroupLayoutEntry { binding: self.binding, visibility: self.visibility, ty, count: None }
    }
}

/// A pipeline as the Rust side uses it. The single source of truth for its bind-group layouts.
#[derive(Clone, Copy, Debug)]
pub struct PipelineDecl {
    /// `"{pass}::{thing}"`.
    pub label: &'static str,
    /// Entry file relative to the shader root (`passes/gbuffer.wgsl`).
    pub shader: &'static str,
    pub entries: &'static [EntryDecl],
    /// Bind groups in group order.
    pub groups: &'static [&'static [BindingDecl]],
}

impl PipelineDecl {
    pub fn bind_group_layouts(&self, device: &wgpu::Device) -> Vec<wgpu::BindGroupLayout> {
        self.groups
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let entries: Vec<_> = g.iter().map(BindingDecl::layout_entry).collect();
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(&format!("{}::group{i}", self.label)),
                    entries: &entries,
                })
            })
            .collect()
    }

    /// Entry points and bindings the shader must have for this pipeline; every mismatch is an
    /// error located at the shader's declaration.
    pub fn check(&self, module: &naga::Module, lib: &ShaderLibrary) -> Vec<ShaderError> {
        let (path, source) = lib.file(self.shader).map(|f| (f.display.as_str(), f.source.as_str())).unwrap_or_default();
        let mut errors = Vec::new();
        let locate = |needle: &str, msg: String| {
            let off = source.find(needle).unwrap_or(0);
            ShaderError::at_offset(path, source, off, msg)
        };
        for e in self.entries {
            let stage = match e.stage {
                Stage::Vertex => naga::ShaderStage::Vertex,
                Stage::Fragment => naga::ShaderStage::Fragment,
                Stage::Compute => naga::ShaderStage::Compute,
            };
            match module.entry_points.iter().find(|ep| ep.name == e.name) {
                None => {
                    let have: Vec<_> = module.entry_points.iter().map(|ep| ep.name.as_str()).collect();
                    errors.push(ShaderError::unlocated(
                        path,
                        format!(
                            "pipeline '{}' needs {:?} entry point '{}', the shader has [{}]",
                            self.label,
                            e.stage,
                            e.name,
                            have.join(", ")
                        ),
                    ));
                }
                Some(ep) if ep.stage != stage => errors.push(locate(
                    &format!("fn {}", e.name),
                    format!("entry point '{}' is {:?}, pipeline '{}' needs {:?}", e.name, ep.stage, self.label, e.stage),
                )),
                Some(_) => {}
            }
        }
        // Every shader binding must be declared, and every declared binding must exist in the
        // shader with a matching kind (unused declared bindings are allowed by wgpu, but they
        // usually mean a renamed or deleted binding, so they are reported too).
        let mut seen = Vec::new();
        for (_, var) in module.global_variables.iter() {
            let Some(rb) = &var.binding else { continue };
            let name = var.name.clone().unwrap_or_default();
                        let declared = self.groups.get(rb.group as usize).and_then(|g| g.iter().find(|b| b.binding == rb.binding));
            let actual = reflect_kind(module, var);
            match (declared, actual) {
                (None, _) => errors.push(locate_var(path, source, &name, format!(
                    "binding @group({}) @binding({}) '{name}' is not in the layout pipeline '{}' declares",
                    rb.group, rb.binding, self.label
                ))),
                (Some(d), Some(a)) if !kind_matches(d.kind, a) => errors.push(locate_var(path, source, &name, format!(
                    "binding @group({}) @binding({}) '{name}' is {a:?} in the shader but {:?} in pipeline '{}'",
                    rb.group, rb.binding, d.kind, self.label
                ))),
                (Some(BindingDecl { kind: BindingKind::Uniform(Some(layout)), .. }), _) => {
                    if let Some(e) = check_uniform(module, var, layout, lib, self) {
                        errors.push(e);
                    }
                }
                _ => {}
            }
            seen.push((rb.group, rb.binding));
        }
        for (g, group) in self.groups.iter().enumerate() {
            for b in *group {
                if !seen.contains(&(g as u32, b.binding)) {
                    errors.push(ShaderError::unlocated(
                        path,
                        format!(
                            "pipeline '{}' declares @group({g}) @binding({}) ({:?}) but the shader has no such binding",
                            self.label, b.binding, b.kind
                        ),
                    ));
                }
            }
        }
        errors
    }
}

fn locate_var(path: &str, source: &str, name: &str, msg: String) -> ShaderError {
    // The declaration: a line with `var` (any address space) that declares `name`.
    let mut off = 0;
    let mut found = None;
    for line in source.split_inclusive('\n') {
        if let Some(v) = line.find("var") {
            let rest = &line[v + 3..];
            let after_space = if rest.starts_with('<') { rest.find('>').map_or(rest, |k| &rest[k + 1..]) } else { rest };
            let decl = after_space.trim_start();
            if decl.strip_prefix(name).is_some_and(|t| t.trim_start().starts_with(':')) {
                found = Some(off + v);
                break;
            }
        }
        off += line.len();
    }
    ShaderError::at_offset(path, source, found.unwrap_or(0), msg)
}

/// The binding kind naga sees; filterability is not visible in WGSL, so both float texture
/// kinds match a sampled float image.
fn reflect_kind(module: &naga::Module, var: &naga::GlobalVariable) -> Option<BindingKind> {
    let dim = |d: ImageDimension, arrayed: bool| match (d, arrayed) {
        (ImageDimension::D2, false) => Some(TexDim::D2),
        (ImageDimension::D2, true) => Some(TexDim::D2Array),
        (ImageDimension::Cube, false) => Some(TexDim::Cube),
        (ImageDimension::D3, _) => Some(TexDim::D3),
        _ => None,
    };
    match (&var.space, &module.types[var.ty].inner) {
        (AddressSpace::Uniform, _) => Some(BindingKind::Uniform(None)),
        (AddressSpace::Storage { access }, _) => {
            Some(BindingKind::Storage { read_only: !access.contains(naga::StorageAccess::STORE) })
        }
        (_, TypeInner::Sampler { comparison }) => {
            Some(if *comparison { BindingKind::ComparisonSampler } else { BindingKind::Sampler })
        }
        (_, TypeInner::Image { dim: d, arrayed, class }) => match class {
            ImageClass::Sampled { kind: ScalarKind::Float, .. } => Some(BindingKind::Texture { dim: dim(*d, *arrayed)? }),
            ImageClass::Depth { .. } => Some(BindingKind::DepthTexture { dim: dim(*d, *arrayed)? }),
            ImageClass::Storage { format, .. } => {
                let format = match format {
                    naga::StorageFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
                    naga::StorageFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
                    naga::StorageFormat::Rgba8Unorm => wgpu::TextureFormat::Rgba8Unorm,
                    naga::StorageFormat::R32Float => wgpu::TextureFormat::R32Float,
                    _ => return None,
                };
                Some(BindingKind::StorageTexture { format, dim: dim(*d, *arrayed)? })
            }
            _ => None,
        },
        _ => None,
    }
}

fn kind_matches(declared: BindingKind, actual: BindingKind) -> bool {
    match (declared, actual) {
        (BindingKind::Uniform(_), BindingKind::Uniform(_)) => true,
        (BindingKind::TextureUnfilterable { dim: a }, BindingKind::Texture { dim: b }) => a == b,
        (a, b) => a == b,
    }
}

/// The original name of a type naga_oil may have decorated with its module.
fn undecorated(name: &str) -> &str {
    name.split("X_naga_oil_mod_X").next().unwrap_or(name)
}

/// Compares the WGSL struct behind uniform `var` with the Rust `layout`; a mismatch is located
/// at the WGSL struct's declaration (in whichever library file declares it) with both layouts.
fn check_uniform(module: &naga::Module, var: &naga::GlobalVariable, layout: &UniformLayout, lib: &ShaderLibrary, decl: &PipelineDecl) -> Option<ShaderError> {
    let ty = &module.types[var.ty];
    let TypeInner::Struct { members, span } = &ty.inner else {
        return Some(ShaderError::unlocated(decl.shader, format!("uniform '{}' is not a struct, but Rust uploads {}", var.name.as_deref().unwrap_or("?"), layout.name)));
    };
    let wgsl: Vec<(String, u32, u32)> =
        members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset, module.types[m.ty].inner.size(module.to_ctx()))).collect();
    let rust: Vec<(String, u32, u32)> = layout.members.iter().map(|&(n, o, s)| (n.to_owned(), o, s)).collect();
    if *span == layout.size && wgsl == rust {
        return None;
    }
    let struct_name = undecorated(ty.name.as_deref().unwrap_or("?")).to_owned();
    let needle = format!("struct {struct_name}");
    // The entry file first, then the modules it imports.
    let file = lib.file(decl.shader).into_iter().chain(lib.files()).find(|f| {
        f.source.match_indices(&needle).any(|(i, _)| f.source[i + needle.len()..].starts_with([' ', '{', '\n']))
    });
    let message = format!(
        "uniform struct {struct_name} does not match the Rust struct pipeline '{}' uploads: WGSL {}; Rust {}",
        decl.label,
        UniformLayout::describe(&struct_name, *span, &wgsl),
        UniformLayout::describe(layout.name, layout.size, &rust),
    );
    Some(match file {
        Some(f) => {
            let off = f.source.match_indices(&needle).map(|(i, _)| i).find(|&i| f.source[i + needle.len()..].starts_with([' ', '{', '\n'])).unwrap_or(0);
            ShaderError::at_offset(f.display.clone(), &f.source, off, message)
        }
        None => ShaderError::unlocated(decl.shader, message),
    })
}
