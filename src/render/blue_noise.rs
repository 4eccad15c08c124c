//! A 64×64 tileable blue-noise threshold map made by Ulichney's void-and-cluster method
//! (Gaussian energy, sigma 1.5, toroidal), for jittering ray marches: neighbouring pixels get
//! well-separated offsets, so the residual noise is high-frequency and hides from the eye.

use std::sync::OnceLock;

pub const SIZE: usize = 64;

struct Energy {
    kernel: Vec<f32>,
    energy: Vec<f32>,
}

impl Energy {
    fn new() -> Energy {
        let sigma = 1.5f32;
        let mut kernel = vec![0.0; SIZE * SIZE];
        for y in 0..SIZE {
            for x in 0..SIZE {
                let dx = (x as i32).min(SIZE as i32 - x as i32) as f32;
                let dy = (y as i32).min(SIZE as i32 - y as i32) as f32;
                kernel[y * SIZE + x] = (-(dx * dx + dy * dy) / (2.0 * sigma * sigma)).exp();
            }
        }
        Energy { kernel, energy: vec![0.0; SIZE * SIZE] }
    }

    fn splat(&mut self, i: usize, sign: f32) {
        let (px, py) = (i % SIZE, i / SIZE);
        for y in 0..SIZE {
            let ky = (y + SIZE - py) % SIZE;
            for x in 0..SIZE {
                let kx = (x + SIZE - px) % SIZE;
                self.energy[y * SIZE + x] += sign * self.kernel[ky * SIZE + kx];
            }
        }
    }

    /// The tightest cluster among set pixels, or the largest void among unset ones.
    fn extreme(&self, set: &[bool], want_set: bool) -> usize {
        let mut best = usize::MAX;
        for (i, &is_set) in set.iter().enumerate() {
            if is_set != want_set {
                continue;
            }
            let better = best == usize::MAX
                || if want_set { self.energy[i] > self.energy[best] } else { self.energy[i] < self.energy[best] };
            if better {
                best = i;
            }
        }
        best
    }
}

fn generate() -> Vec<f32> {
    let n = SIZE * SIZE;
    // A fixed initial pattern (10 % of pixels from an integer hash), so the map is reproducible.
    let mut set = vec![false; n];
    let mut e = Energy::new();
    let mut state = 0x9E37_79B9u32;
    let initial = n / 10;
    let mut count = 0;
    while count < initial {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        let i = state as usize % n;
        if !set[i] {
            set[i] = true;
            e.splat(i, 1.0);
            count += 1;
        }
    }
    // Relax: move the tightest cluster into the largest void until stable.
    loop {
        let c = e.extreme(&set, true);
        set[c] = false;
        e.splat(c, -1.0);
        let v = e.extreme(&set, false);
        set[v] = true;
        e.splat(v, 1.0);
        if v == c {
            break;
        }
    }
    let mut rank = vec![0usize; n];
    // Phase 1: ranks of the initial points, removing clusters first.
    let (mut work, mut we) = (set.clone(), Energy { kernel: e.kernel.clone(), energy: e.energy.clone() });
    for r in (0..initial).rev() {
        let c = we.extreme(&work, true);
        work[c] = false;
        we.splat(c, -1.0);
        rank[c] = r;
    }
    // Phase 2 and 3: fill the voids in order.
    for r in initial..n {
        let v = e.extreme(&set, false);
        set[v] = true;
        e.splat(v, 1.0);
        rank[v] = r;
    }
    rank.iter().map(|&r| (r as f32 + 0.5) / n as f32).collect()
}

/// Threshold values in (0, 1), row-major, each rank exactly once.
pub fn map() -> &'static [f32] {
    static MAP: OnceLock<Vec<f32>> = OnceLock::new();
    MAP.get_or_init(generate)
}

/// The map as an R32Float texture, shared by the passes that jitter their marches.
pub fn texture(device: &wgpu::Device, queue: &wgpu::Queue) -> wgpu::TextureView {
    let size = SIZE as u32;
    let texture = wgpu::util::DeviceExt::create_texture_with_data(
        device,
        queue,
        &wgpu::TextureDescriptor {
            label: Some("blue_noise"),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(map()),
    );
    texture.create_view(&Default::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rank_once_and_neighbours_differ() {
        let m = map();
        let mut sorted: Vec<f32> = m.to_vec();
        sorted.sort_by(f32::total_cmp);
        for (i, v) in sorted.iter().enumerate() {
            assert!((v - (i as f32 + 0.5) / (SIZE * SIZE) as f32).abs() < 1e-6);
        }
        // Blue noise: horizontally adjacent values are anti-correlated or uncorrelated,
        // unlike a smooth pattern; the mean absolute neighbour difference exceeds white noise's 1/3.
        let mut diff = 0.0;
        for y in 0..SIZE {
            for x in 0..SIZE {
                diff += (m[y * SIZE + x] - m[y * SIZE + (x + 1) % SIZE]).abs();
            }
        }
        let mean = diff / (SIZE * SIZE) as f32;
        assert!(mean > 0.34, "mean neighbour difference {mean}");
    }
}
