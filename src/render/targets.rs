//! The frame's render targets at the output size.

/// Formats of the G-buffer and frame targets (see shaders/lib/gbuffer.wgsl).
pub const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const MATERIAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub const EMISSIVE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const LDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A texture with its default view.
pub struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    pub fn new(device: &wgpu::Device, label: &str, w: u32, h: u32, layers: u32, format: wgpu::TextureFormat) -> Target {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: w.max(1), height: h.max(1), depth_or_array_layers: layers.max(1) },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let dim = if layers > 1 { wgpu::TextureViewDimension::D2Array } else { wgpu::TextureViewDimension::D2 };
        let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(dim), ..Default::default() });
        Target { texture, view }
    }

    /// A view of all layers as a 2D array (also for single-layer textures).
    pub fn array_view(&self) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    }

    /// A 2D view of one layer (for rendering into it).
    pub fn layer_view(&self, layer: u32) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: layer,
            array_layer_count: Some(1),
            ..Default::default()
        })
    }
}

/// Screen-sized targets.
pub struct Targets {
    pub width: u32,
    pub height: u32,
    pub albedo: Target,
    pub normal: Target,
    pub material: Target,
    pub emissive: Target,
    pub depth: Target,
    pub hdr: Target,
    pub ldr: Target,
}

impl Targets {
    /// A zero width or height is raised to 1, so a minimised window never breaks the frame.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Targets {
        let (w, h) = (width.max(1), height.max(1));
        Targets {
            width: w,
            height: h,
            albedo: Target::new(device, "gbuffer::albedo", w, h, 1, ALBEDO_FORMAT),
            normal: Target::new(device, "gbuffer::normal", w, h, 1, NORMAL_FORMAT),
            material: Target::new(device, "gbuffer::material", w, h, 1, MATERIAL_FORMAT),
            emissive: Target::new(device, "gbuffer::emissive", w, h, 1, EMISSIVE_FORMAT),
            depth: Target::new(device, "gbuffer::depth", w, h, 1, DEPTH_FORMAT),
            hdr: Target::new(device, "lighting::hdr", w, h, 1, HDR_FORMAT),
            ldr: Target::new(device, "tonemap::ldr", w, h, 1, LDR_FORMAT),
        }
    }

    /// Bytes of GPU memory the targets occupy.
    pub fn bytes(&self) -> u64 {
        let px = self.width as u64 * self.height as u64;
        px * (4 + 8 + 4 + 8 + 4 + 8 + 4)
    }
}
