//! Copying textures back to the CPU.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum ReadbackError {
    #[error("texture readback supports Rgba32Float only, got {0:?}")]
    Format(wgpu::TextureFormat),
    #[error("mapping the readback buffer failed: {0}")]
    Map(String),
}

/// Polls the device until `done` holds. Never a blocking wait: that holds the device's locks
/// for its whole length, so another thread's submissions (the window's paint among them) wait
/// behind it; and in wgpu-core 30 a wait that times out trips an assertion when another thread
/// polls or submits meanwhile. A plain poll does neither.
pub fn poll_until(device: &wgpu::Device, mut done: impl FnMut() -> bool) -> Result<(), wgpu::PollError> {
    loop {
        device.poll(wgpu::PollType::Poll)?;
        if done() {
            return Ok(());
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
}

/// Waits until everything submitted to `queue` so far has run (another thread's later
/// submissions may be waited for too).
pub fn wait_for_queue(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), wgpu::PollError> {
    let finished = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = finished.clone();
    queue.on_submitted_work_done(move || flag.store(true, std::sync::atomic::Ordering::Release));
    poll_until(device, || finished.load(std::sync::atomic::Ordering::Acquire))
}

/// Maps `slice` for reading and polls until it is mapped.
fn map_read(device: &wgpu::Device, slice: &wgpu::BufferSlice) -> Result<(), ReadbackError> {
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let mut result = None;
    poll_until(device, || {
        if result.is_none() {
            result = rx.try_recv().ok();
        }
        result.is_some()
    })
    .map_err(|e| ReadbackError::Map(e.to_string()))?;
    result.ok_or_else(|| ReadbackError::Map("no answer".into()))?.map_err(|e| ReadbackError::Map(e.to_string()))
}

/// Copies a buffer (with COPY_SRC) back to the CPU and waits for it.
pub fn read_buffer(device: &wgpu::Device, queue: &wgpu::Queue, buffer: &wgpu::Buffer) -> Result<Vec<u8>, ReadbackError> {
    let size = buffer.size();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::staging"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    enc.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([enc.finish()]);
    let slice = staging.slice(..);
    map_read(device, &slice)?;
    let data = slice.get_mapped_range().map_err(|e| ReadbackError::Map(e.to_string()))?;
    Ok(data.to_vec())
}

/// Reads one layer of an `Rgba32Float` texture as tightly packed RGBA floats, row-major.
pub fn read_texture_rgba32f(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<f32>, ReadbackError> {
    if texture.format() != wgpu::TextureFormat::Rgba32Float {
        return Err(ReadbackError::Format(texture.format()));
    }
    let bytes = read_texture_bytes(device, queue, texture, 16)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

/// Reads an 8-bit RGBA texture (unorm or sRGB: the bytes as stored), row-major.
pub fn read_texture_rgba8(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<Vec<u8>, ReadbackError> {
    if !matches!(texture.format(), wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb) {
        return Err(ReadbackError::Format(texture.format()));
    }
    read_texture_bytes(device, queue, texture, 4)
}

/// Copies layer 0 of `texture` (`bpp` bytes a texel) to the CPU and waits; rows unpadded.
fn read_texture_bytes(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, bpp: u32) -> Result<Vec<u8>, ReadbackError> {
    let (w, h) = (texture.width(), texture.height());
    let unpadded = w * bpp;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded = unpadded.div_ceil(align) * align;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::buffer"),
        size: (padded * h) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(h) },
        },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
    queue.submit([enc.finish()]);
    let slice = buffer.slice(..);
    map_read(device, &slice)?;
    let data = slice.get_mapped_range().map_err(|e| ReadbackError::Map(e.to_string()))?;
    let mut out = Vec::with_capacity((unpadded * h) as usize);
    for row in 0..h as usize {
        let start = row * padded as usize;
        out.extend_from_slice(&data[start..start + unpadded as usize]);
    }
    drop(data);
    buffer.unmap();
    Ok(out)
}
