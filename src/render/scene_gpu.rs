//! The scene on the GPU: one vertex and index buffer for all meshes, a storage buffer of
//! per-draw objects, and a bind group per material (factors + four textures).

use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

use crate::scene::mesh::{AlphaMode, LightData, MaterialData, SamplerData, TextureData, Wrap};
use crate::settings::preset::MaterialOverride;
use crate::scene::SceneAssets;

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectGpu {
    pub world_from_local: [[f32; 4]; 4],
    pub normal_from_local: [[f32; 4]; 4],
    /// x 1 when the mesh has vertex colours, yzw unused.
    pub flags: [f32; 4],
}

crate::uniform! {
    pub struct MaterialGpu {
        pub base_color: [f32; 4],
        pub emissive_roughness: [f32; 4],
        pub params: [f32; 4],
    }
}

/// One indexed draw of one mesh instance.
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
    pub base_vertex: i32,
    /// Index into the objects buffer, passed as the instance index.
    pub object: u32,
    pub material: usize,
    pub casts_shadow: bool,
    pub alpha: AlphaMode,
    pub double_sided: bool,
    /// Its mesh has vertex colours (glTF COLOR_0).
    pub colored: bool,
    /// World-space centre of its bounds, for sorting blended draws back to front.
    pub center: Vec3,
    /// Radius of the sphere around `center` that holds it.
    pub radius: f32,
    /// Its mesh's levels of detail in [`GpuScene::lods`], when it has them.
    pub lod: Option<usize>,
    /// World from the mesh's space, and the largest scale it applies (for the levels' errors).
    pub world: Mat4,
    pub scale: f32,
}

/// One cluster of a mesh's levels of detail: its bounds in the mesh's space and, per level
/// from the full triangles to the coarsest, its range in the index buffer and its error.
#[derive(Clone, Debug)]
pub struct ClusterGpu {
    pub center: Vec3,
    pub radius: f32,
    pub levels: Vec<ClusterLevel>,
}

#[derive(Clone, Copy, Debug)]
pub struct ClusterLevel {
    pub first_index: u32,
    pub index_count: u32,
    /// Bound on its distance from the full surface, in the mesh's units.
    pub error: f32,
}

/// Which clusters a view draws and at which level: given a cluster's world bounding sphere
/// (centre, radius) and its levels' world errors (ascending, 0 first), the level, or `None`
/// where the view cannot see it.
pub type Pick<'p> = &'p dyn Fn(Vec3, f32, &[f32]) -> Option<usize>;

/// A view's frustum as planes (`n · p + d ≥ 0` inside), for culling bounding spheres.
#[derive(Clone, Debug)]
pub struct Frustum {
    planes: Vec<glam::Vec4>,
}

impl Frustum {
    /// The side planes of `clip_from_world` (any depth convention), and with `depth` also its
    /// near and far planes (clip depth 0 … w, as wgpu's).
    pub fn new(clip_from_world: Mat4, depth: bool) -> Frustum {
        let r = |i: usize| clip_from_world.row(i);
        let mut planes = vec![r(3) + r(0), r(3) - r(0), r(3) + r(1), r(3) - r(1)];
        if depth {
            planes.extend([r(2), r(3) - r(2)]);
        }
        Frustum { planes }
    }

    /// The frustum cut by one more plane (`n · p + d ≥ 0` kept).
    pub fn with_plane(mut self, plane: glam::Vec4) -> Frustum {
        self.planes.push(plane);
        self
    }

    /// [`Self::sees`] through a projection jittered by under a pixel (the frame's): the
    /// sphere grown by 1 % and 1 cm for it.
    pub fn sees_jittered(&self, center: Vec3, radius: f32) -> bool {
        self.sees(center, radius * 1.01 + 0.01)
    }

    /// Whether any of the sphere may be inside.
    pub fn sees(&self, center: Vec3, radius: f32) -> bool {
        self.planes.iter().all(|p| p.truncate().dot(center) + p.w >= -radius * p.truncate().length())
    }
}

pub struct GpuMaterial {
    pub name: String,
    pub source: MaterialData,
    /// Its occlusion is the red of its metallic-roughness texture (the same texture and
    /// sampler, glTF's packed ORM, or neither) and it has no emissive texture: the G-buffer
    /// draws it with the pipeline that samples three textures, not five.
    pub packed: bool,
    pub uniform: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

pub struct GpuScene {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub objects: wgpu::Buffer,
    pub draws: Vec<Draw>,
    pub materials: Vec<GpuMaterial>,
    /// World bounds of the shadow casters.
    pub caster_bounds: (Vec3, Vec3),
    pub triangles: usize,
    /// The HDRI environment, when the preset names one.
    pub hdri: Option<crate::render::hdri::GpuHdri>,
    /// The glTF files' point and spot lights, in world space.
    pub lights: Vec<LightData>,
    /// The glTF files' cameras, in world space.
    pub cameras: Vec<crate::scene::mesh::CameraData>,
    /// Per mesh with levels of detail, its clusters ([`Draw::lod`] indexes this).
    pub lods: Vec<Vec<ClusterGpu>>,
}

impl GpuScene {
    /// Uploads the assets; `material_layout` is the G-buffer pipeline's group 1 layout.
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &SceneAssets,
        material_layout: &wgpu::BindGroupLayout,
        overrides: &std::collections::BTreeMap<String, MaterialOverride>,
    ) -> GpuScene {
        let mut vertices = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut objects = Vec::new();
        let mut draws = Vec::new();
        let mut materials = Vec::new();
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut samplers: std::collections::HashMap<SamplerData, wgpu::Sampler> = Default::default();
        let mut lights = Vec::new();
        let mut lods: Vec<Vec<ClusterGpu>> = Vec::new();
        let defaults = DefaultTextures::new(device, queue);
        for (asset, placement, aref) in &scene.assets {
            let mat_base = materials.len();
            let mut cache: std::collections::HashMap<(usize, bool), wgpu::TextureView> = Default::default();
            for m in &asset.materials {
                let mut view = |tex: Option<usize>, srgb: bool, kind: TexKind| -> wgpu::TextureView {
                    match tex.and_then(|t| asset.textures.get(t).map(|d| (t, d))) {
                        Some((t, data)) => cache
                            .entry((t, srgb))
                            .or_insert_with(|| upload_texture(device, queue, data, srgb, kind))
                            .clone(),
                        None => defaults.for_kind(kind),
                    }
                };
                let views = [
                    view(m.base_color_tex, true, TexKind::Color),
                    view(m.normal_tex, false, TexKind::Normal),
                    view(m.metallic_roughness_tex, false, TexKind::Data),
                    view(m.occlusion_tex, false, TexKind::Data),
                    view(m.emissive_tex, true, TexKind::Color),
                ];
                let samp: Vec<wgpu::Sampler> = m.samplers.iter().map(|d| samplers.entry(*d).or_insert_with(|| create_sampler(device, d)).clone()).collect();
                let gpu = material_gpu(m, overrides.get(&m.name));
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("gbuffer::material"),
                    contents: bytemuck::bytes_of(&gpu),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("gbuffer::material"),
                    layout: material_layout,
                    // The uniform, the five textures, then their five samplers.
                    entries: &std::iter::once(wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() })
                        .chain(views.iter().enumerate().map(|(i, v)| wgpu::BindGroupEntry { binding: 1 + i as u32, resource: wgpu::BindingResource::TextureView(v) }))
                        .chain(samp.iter().enumerate().map(|(i, s)| wgpu::BindGroupEntry { binding: 6 + i as u32, resource: wgpu::BindingResource::Sampler(s) }))
                        .collect::<Vec<_>>(),
                });
                // Slots 2 and 3 (TEXTURE_SLOTS) are the metallic-roughness and the occlusion.
                let packed = m.occlusion_tex == m.metallic_roughness_tex && m.samplers[2] == m.samplers[3] && m.emissive_tex.is_none();
                materials.push(GpuMaterial { name: m.name.clone(), source: m.clone(), packed, uniform, bind_group });
            }
            let mut mesh_ranges = Vec::with_capacity(asset.meshes.len());
            let mut mesh_lods = Vec::with_capacity(asset.meshes.len());
            for mesh in &asset.meshes {
                let base_vertex = vertices.len() as i32;
                let first_index = indices.len() as u32;
                vertices.extend_from_slice(&mesh.vertices);
                indices.extend_from_slice(&mesh.indices);
                mesh_ranges.push((first_index, mesh.indices.len() as u32, base_vertex));
                // The levels follow the full index data, so drawing a mesh whole is unchanged.
                let clusters = crate::scene::lod::build(&mesh.vertices, &mesh.indices);
                mesh_lods.push((!clusters.is_empty()).then(|| {
                    lods.push(
                        clusters
                            .into_iter()
                            .map(|c| ClusterGpu {
                                center: c.center,
                                radius: c.radius,
                                levels: c
                                    .levels
                                    .into_iter()
                                    .map(|l| {
                                        let first_index = indices.len() as u32;
                                        indices.extend_from_slice(&l.indices);
                                        ClusterLevel { first_index, index_count: l.indices.len() as u32, error: l.error }
                                    })
                                    .collect(),
                            })
                            .collect(),
                    );
                    lods.len() - 1
                }));
            }
            for node in &asset.nodes {
                let world = *placement * node.world_from_local;
                let normal = Mat4::from_mat3(glam::Mat3::from_mat4(world).inverse().transpose());
                let mesh = &asset.meshes[node.mesh];
                let (first_index, index_count, base_vertex) = mesh_ranges[node.mesh];
                let (mut dlo, mut dhi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                for v in &mesh.vertices {
                    let p = world.transform_point3(Vec3::from(v.position));
                    dlo = dlo.min(p);
                    dhi = dhi.max(p);
                }
                if aref.cast_shadows && !mesh.vertices.is_empty() {
                    lo = lo.min(dlo);
                    hi = hi.max(dhi);
                }
                let material = mat_base + mesh.material.min(asset.materials.len().saturating_sub(1));
                let m = &materials[material].source;
                draws.push(Draw {
                    first_index,
                    index_count,
                    base_vertex,
                    object: objects.len() as u32,
                    material,
                    casts_shadow: aref.cast_shadows,
                    alpha: m.alpha_mode,
                    double_sided: m.double_sided,
                    colored: mesh.has_colors,
                    center: (dlo + dhi) * 0.5,
                    radius: if mesh.vertices.is_empty() { 0.0 } else { (dhi - dlo).length() * 0.5 },
                    lod: mesh_lods[node.mesh],
                    world,
                    scale: world.x_axis.truncate().length().max(world.y_axis.truncate().length()).max(world.z_axis.truncate().length()),
                });
                let flags = [if mesh.has_colors { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0];
                objects.push(ObjectGpu { world_from_local: world.to_cols_array_2d(), normal_from_local: normal.to_cols_array_2d(), flags });
            }
            for l in &asset.lights {
                lights.push(LightData { position: placement.transform_point3(l.position), direction: placement.transform_vector3(l.direction).normalize_or(l.direction), ..l.clone() });
            }
        }
        if objects.is_empty() {
            objects.push(ObjectGpu { world_from_local: Mat4::IDENTITY.to_cols_array_2d(), normal_from_local: Mat4::IDENTITY.to_cols_array_2d(), flags: [0.0; 4] });
        }
        if lo.x > hi.x {
            (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
        }
        // wgpu refuses empty buffers; a scene with nothing still needs valid bindings.
        if vertices.is_empty() {
            vertices.push(Default::default());
            indices.extend([0, 0, 0]);
        }
        let triangles = draws.iter().map(|d| d.index_count as usize / 3).sum();
        let lods = lods;
        GpuScene {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene::vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene::indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            objects: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene::objects"),
                contents: bytemuck::cast_slice(&objects),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            draws,
            materials,
            caster_bounds: (lo, hi),
            triangles,
            hdri: scene.hdri.clone().map(|m| crate::render::hdri::GpuHdri::upload(device, queue, m)),
            lights,
            cameras: scene.cameras(),
            lods,
        }
    }

    /// Rewrites the material factors after the preset's overrides changed.
    pub fn apply_overrides(&self, queue: &wgpu::Queue, overrides: &std::collections::BTreeMap<String, MaterialOverride>) {
        for m in &self.materials {
            let gpu = material_gpu(&m.source, overrides.get(&m.name));
            queue.write_buffer(&m.uniform, 0, bytemuck::bytes_of(&gpu));
        }
    }

    /// Records the draws `keep` selects, in order (vertex/index buffers bound here); with
    /// `material_group`, each draw's material is bound there.
    pub fn draw<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>, material_group: Option<u32>, keep: impl Fn(&Draw) -> bool) {
        self.draw_list(pass, material_group, self.draws.iter().filter(|d| keep(d)));
    }

    /// Records `draws` in the order given.
    pub fn draw_list<'a, 'd>(&'a self, pass: &mut wgpu::RenderPass<'a>, material_group: Option<u32>, draws: impl Iterator<Item = &'d Draw>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, self.objects.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for d in draws {
            if let Some(g) = material_group {
                pass.set_bind_group(g, &self.materials[d.material].bind_group, &[]);
            }
            pass.draw_indexed(d.first_index..d.first_index + d.index_count, d.base_vertex, d.object..d.object + 1);
        }
    }

    /// Records the draws `keep` selects as `pick` sees them: a mesh with levels of detail
    /// cluster by cluster at the level `pick` chooses, another whole; what `pick` cannot see
    /// is left out.
    pub fn draw_picked<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>, material_group: Option<u32>, keep: impl Fn(&Draw) -> bool, pick: Pick) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, self.objects.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        let mut errors = Vec::new();
        for d in self.draws.iter().filter(|d| keep(d)) {
            let mut bound = false;
            let mut draw = |pass: &mut wgpu::RenderPass<'a>, first: u32, count: u32| {
                if let (Some(g), false) = (material_group, bound) {
                    pass.set_bind_group(g, &self.materials[d.material].bind_group, &[]);
                    bound = true;
                }
                pass.draw_indexed(first..first + count, d.base_vertex, d.object..d.object + 1);
            };
            match d.lod.and_then(|i| self.lods.get(i)) {
                Some(clusters) => {
                    for c in clusters {
                        errors.clear();
                        errors.extend(c.levels.iter().map(|l| l.error * d.scale));
                        let Some(l) = pick(d.world.transform_point3(c.center), c.radius * d.scale, &errors).and_then(|l| c.levels.get(l)) else { continue };
                        draw(pass, l.first_index, l.index_count);
                    }
                }
                None => {
                    if pick(d.center, d.radius, &[0.0]).is_some() {
                        draw(pass, d.first_index, d.index_count);
                    }
                }
            }
        }
    }

    /// Whether any draw is blended (alphaMode BLEND): the transparent pass runs only then.
    pub fn has_blended(&self) -> bool {
        self.draws.iter().any(|d| d.alpha == AlphaMode::Blend)
    }

    /// The blended draws, farthest from `eye` first.
    pub fn blended_back_to_front(&self, eye: Vec3) -> Vec<&Draw> {
        let mut v: Vec<&Draw> = self.draws.iter().filter(|d| d.alpha == AlphaMode::Blend).collect();
        v.sort_by(|a, b| b.center.distance_squared(eye).total_cmp(&a.center.distance_squared(eye)));
        v
    }
}

fn material_gpu(m: &MaterialData, o: Option<&MaterialOverride>) -> MaterialGpu {
    let tint = o.and_then(|o| o.albedo_tint).unwrap_or([1.0; 3]);
    let rough = o.and_then(|o| o.roughness_factor).unwrap_or(m.roughness);
    let metal = o.and_then(|o| o.metalness_factor).unwrap_or(m.metalness);
    let b = m.base_color;
    MaterialGpu {
        base_color: [b[0] * tint[0], b[1] * tint[1], b[2] * tint[2], b[3]],
        emissive_roughness: [m.emissive[0], m.emissive[1], m.emissive[2], rough.clamp(0.0, 1.0)],
        params: [metal.clamp(0.0, 1.0), m.normal_scale, m.alpha_mode as u32 as f32, m.alpha_cutoff],
    }
}

fn create_sampler(device: &wgpu::Device, d: &SamplerData) -> wgpu::Sampler {
    let address = |w: Wrap| match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
        Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
    };
    let filter = |linear: bool| if linear { wgpu::FilterMode::Linear } else { wgpu::FilterMode::Nearest };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("gbuffer::material_sampler"),
        address_mode_u: address(d.wrap[0]),
        address_mode_v: address(d.wrap[1]),
        mag_filter: filter(d.mag_linear),
        min_filter: filter(d.min_linear),
        mipmap_filter: if d.mip_linear { wgpu::MipmapFilterMode::Linear } else { wgpu::MipmapFilterMode::Nearest },
        // Without a mipmap mode only the top level is read.
        lod_max_clamp: if d.mipmaps { 32.0 } else { 0.0 },
        ..Default::default()
    })
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum TexKind {
    Color,
    Normal,
    Data,
}

struct DefaultTextures {
    white_srgb: wgpu::TextureView,
    white: wgpu::TextureView,
    flat_normal: wgpu::TextureView,
}

impl DefaultTextures {
    fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let one = |rgba: [u8; 4], name: &str| TextureData { name: name.into(), width: 1, height: 1, rgba: rgba.to_vec() };
        DefaultTextures {
            white_srgb: upload_texture(device, queue, &one([255; 4], "white"), true, TexKind::Color),
            white: upload_texture(device, queue, &one([255; 4], "white"), false, TexKind::Data),
            flat_normal: upload_texture(device, queue, &one([128, 128, 255, 255], "flat_normal"), false, TexKind::Normal),
        }
    }

    fn for_kind(&self, k: TexKind) -> wgpu::TextureView {
        match k {
            TexKind::Color => self.white_srgb.clone(),
            TexKind::Normal => self.flat_normal.clone(),
            TexKind::Data => self.white.clone(),
        }
    }
}

/// Uploads an RGBA8 texture with a full mip chain built on the CPU (linear-light averaging
/// for colour, renormalised vectors for normal maps).
fn upload_texture(device: &wgpu::Device, queue: &wgpu::Queue, t: &TextureData, srgb: bool, kind: TexKind) -> wgpu::TextureView {
    let levels = 32 - t.width.max(t.height).max(1).leading_zeros();
    let format = if srgb { wgpu::TextureFormat::Rgba8UnormSrgb } else { wgpu::TextureFormat::Rgba8Unorm };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(&t.name),
        size: wgpu::Extent3d { width: t.width, height: t.height, depth_or_array_layers: 1 },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let (mut w, mut h) = (t.width, t.height);
    let mut level: Vec<f32> = t.rgba.iter().enumerate().map(|(i, &b)| decode(b, srgb && i % 4 != 3)).collect();
    for mip in 0..levels {
        let bytes: Vec<u8> = level.iter().enumerate().map(|(i, &v)| encode(v, srgb && i % 4 != 3)).collect();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: mip, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            &bytes,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(4 * w), rows_per_image: Some(h) },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        if mip + 1 == levels {
            break;
        }
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut next = vec![0f32; (nw * nh * 4) as usize];
        for y in 0..nh {
            for x in 0..nw {
                let mut acc = [0f32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                    let i = ((sy * w + sx) * 4) as usize;
                    for c in 0..4 {
                        acc[c] += level[i + c] * 0.25;
                    }
                }
                if kind == TexKind::Normal {
                    let n = Vec3::new(acc[0] * 2.0 - 1.0, acc[1] * 2.0 - 1.0, acc[2] * 2.0 - 1.0).normalize_or(Vec3::Z);
                    acc[..3].copy_from_slice(&(n * 0.5 + 0.5).to_array());
                }
                let o = ((y * nw + x) * 4) as usize;
                next[o..o + 4].copy_from_slice(&acc);
            }
        }
        level = next;
        (w, h) = (nw, nh);
    }
    texture.create_view(&Default::default())
}

fn decode(b: u8, srgb: bool) -> f32 {
    let v = b as f32 / 255.0;
    if !srgb {
        v
    } else if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn encode(v: f32, srgb: bool) -> u8 {
    let e = if srgb { crate::util::linear_to_srgb(v) } else { v.clamp(0.0, 1.0) };
    (e * 255.0).round() as u8
}
