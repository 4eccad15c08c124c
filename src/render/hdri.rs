//! An HDRI environment on the GPU: the whole map with its mip chain (the background), and the
//! map without its extracted light (the image-based light with `light: Extract`), smaller,
//! since the environment capture never reads it finer than a cube face's texels. Full floats
//! where the adapter filters them; otherwise half floats scaled to fit, the scale undone in
//! the `Hdri` uniform.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use crate::scene::hdri::{downsample, HdriMap};
use crate::settings::passes::{HdriLight, HdriParams};

crate::uniform! {
    /// Mirrors `Hdri` in shaders/lib/hdri.wgsl.
    pub struct HdriGpu {
        /// cos and sin of the map's rotation, cd/m^2 per stored value, the texture's width.
        pub params: [f32; 4],
    }
}

/// One lat-long texture with its mips and the scale its values were stored at.
pub struct MapTexture {
    pub view: wgpu::TextureView,
    pub width: u32,
    /// Stored value × this = the map's value.
    pub scale: f32,
    pub uniform: wgpu::Buffer,
}

pub struct GpuHdri {
    pub map: Arc<HdriMap>,
    pub background: MapTexture,
    /// The map less its light, when it has one.
    pub without_light: Option<MapTexture>,
    /// Wraps in u, clamps in v, trilinear.
    pub sampler: wgpu::Sampler,
    /// Different for every upload, so an environment captured from another map is not reused.
    pub id: u32,
}

/// The widest the map without its light is kept.
const LIGHT_MAP_MAX_WIDTH: u32 = 1024;

static NEXT_ID: AtomicU32 = AtomicU32::new(1);

impl GpuHdri {
    pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue, map: Arc<HdriMap>) -> GpuHdri {
        let full_float = device.features().contains(wgpu::Features::FLOAT32_FILTERABLE);
        let background = upload_map(device, queue, "sky::hdri", map.width, map.height, &map.pixels, full_float, u32::MAX);
        let without_light = map.without_light.as_ref().map(|px| upload_map(device, queue, "environment::hdri", map.width, map.height, px, full_float, LIGHT_MAP_MAX_WIDTH));
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sky::hdri_sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        GpuHdri { map, background, without_light, sampler, id: NEXT_ID.fetch_add(1, Ordering::Relaxed) }
    }

    /// The texture the scene is lit by under `p`: the map without its light when the light is
    /// extracted from it, the whole map otherwise.
    pub fn lighting(&self, p: &HdriParams) -> &MapTexture {
        match (p.light, &self.without_light) {
            (HdriLight::Extract, Some(t)) => t,
            _ => &self.background,
        }
    }

    /// Writes both textures' uniforms for `p`.
    pub fn update(&self, queue: &wgpu::Queue, p: &HdriParams) {
        let (s, c) = p.rotation_deg.to_radians().sin_cos();
        for t in std::iter::once(&self.background).chain(&self.without_light) {
            let u = HdriGpu { params: [c, s, p.intensity * t.scale, t.width as f32] };
            queue.write_buffer(&t.uniform, 0, bytemuck::bytes_of(&u));
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn upload_map(device: &wgpu::Device, queue: &wgpu::Queue, label: &'static str, w: u32, h: u32, px: &[[f32; 3]], full_float: bool, max_width: u32) -> MapTexture {
    let mut level = (w, h, px.to_vec());
    while level.0 > max_width {
        level = downsample(level.0, level.1, &level.2);
    }
    let mut levels = vec![level];
    while levels.last().is_some_and(|l| l.0 > 1 || l.1 > 1) {
        let Some(l) = levels.last() else { break };
        let next = downsample(l.0, l.1, &l.2);
        levels.push(next);
    }
    let max = px.iter().flatten().fold(0.0f32, |m, &x| m.max(x));
    // Half floats end at 65504: a map with a brighter sun is stored scaled down.
    let scale = if full_float || max <= 60000.0 { 1.0 } else { max / 60000.0 };
    let format = if full_float { wgpu::TextureFormat::Rgba32Float } else { wgpu::TextureFormat::Rgba16Float };
    let (tw, th) = (levels[0].0, levels[0].1);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: tw, height: th, depth_or_array_layers: 1 },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, (lw, lh, data)) in levels.iter().enumerate() {
        let bytes: Vec<u8> = match full_float {
            true => bytemuck::cast_slice(&data.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect::<Vec<[f32; 4]>>()).to_vec(),
            false => {
                let halves: Vec<half::f16> = data.iter().flat_map(|c| [c[0] / scale, c[1] / scale, c[2] / scale, 1.0]).map(half::f16::from_f32).collect();
                bytemuck::cast_slice(&halves).to_vec()
            }
        };
        let texel = if full_float { 16 } else { 8 };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: mip as u32, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            &bytes,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(lw * texel), rows_per_image: Some(*lh) },
            wgpu::Extent3d { width: *lw, height: *lh, depth_or_array_layers: 1 },
        );
    }
    MapTexture {
        view: texture.create_view(&Default::default()),
        width: tw,
        scale,
        uniform: crate::render::passes::uniform_buffer::<HdriGpu>(device, "sky::hdri_params"),
    }
}
