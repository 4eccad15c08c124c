//! Per-pass GPU timings from timestamp queries, with a CPU-side fallback label list when the
//! adapter has no timestamp support.

/// One pass's measured time in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTiming {
    /// The pass name (`shadows`, `gbuffer`, ...), also the timer label.
    pub name: &'static str,
    /// GPU time in milliseconds, `None` without timestamp queries.
    pub gpu_ms: Option<f64>,
}

/// Hands out begin/end timestamp slots for passes, resolves them after submission.
pub struct GpuTimer {
    set: Option<wgpu::QuerySet>,
    resolve: Option<wgpu::Buffer>,
    capacity: u32,
    labels: Vec<&'static str>,
}

impl GpuTimer {
    pub const MAX_PASSES: u32 = 64;

    pub fn new(device: &wgpu::Device, enabled: bool) -> Self {
        let capacity = Self::MAX_PASSES * 2;
        let (set, resolve) = if enabled {
            let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("timer::queries"),
                ty: wgpu::QueryType::Timestamp,
                count: capacity,
            });
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timer::resolve"),
                size: capacity as u64 * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (Some(set), Some(resolve))
        } else {
            (None, None)
        };
        GpuTimer { set, resolve, capacity, labels: Vec::new() }
    }

    pub fn begin_frame(&mut self) {
        self.labels.clear();
    }

    /// Registers a pass and returns the timestamp writes for its render pass.
    pub fn render_pass(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let i = self.slot(name)?;
        self.set.as_ref().map(|set| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Registers a pass and returns the timestamp writes for its compute pass.
    pub fn compute_pass(&mut self, name: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let i = self.slot(name)?;
        self.set.as_ref().map(|set| wgpu::ComputePassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// A pass that spans several wgpu passes (e.g. one per cascade) is timed from the first
    /// pass's start to the last one's end: call this for each, with `first`/`last` flags.
    pub fn span_pass(
        &mut self,
        name: &'static str,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        if !first && !last {
            return None;
        }
        let i = if first {
            self.slot(name)?
        } else {
            (self.labels.len() as u32).checked_sub(1)?
        };
        self.set.as_ref().map(|set| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: first.then_some(2 * i),
            end_of_pass_write_index: last.then_some(2 * i + 1),
        })
    }

    fn slot(&mut self, name: &'static str) -> Option<u32> {
        let i = self.labels.len() as u32;
        self.labels.push(name);
        (self.set.is_some() && 2 * i + 1 < self.capacity).then_some(i)
    }

    /// The passes registered this frame, in order.
    pub fn labels(&self) -> &[&'static str] {
        &self.labels
    }

    /// Encodes the resolve; call once after all passes and before `finish`.
    pub fn resolve(&self, device: &wgpu::Device, enc: &mut wgpu::CommandEncoder) -> Option<wgpu::Buffer> {
        let (set, resolve) = (self.set.as_ref()?, self.resolve.as_ref()?);
        let n = (self.labels.len() as u32 * 2).min(self.capacity);
        if n == 0 {
            return None;
        }
        enc.resolve_query_set(set, 0..n, resolve, 0);
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timer::readback"),
            size: n as u64 * 8,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        enc.copy_buffer_to_buffer(resolve, 0, &read, 0, n as u64 * 8);
        Some(read)
    }

    /// Reads resolved timestamps (after the submission completed) into per-pass timings.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue, buf: Option<wgpu::Buffer>) -> Vec<PassTiming> {
        let mut out: Vec<PassTiming> = self.labels.iter().map(|&name| PassTiming { name, gpu_ms: None }).collect();
        let Some(buf) = buf else { return out };
        let slice = buf.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let mut mapped = None;
        let polled = super::poll_until(device, || {
            mapped = mapped.take().or_else(|| rx.try_recv().ok());
            mapped.is_some()
        });
        if polled.is_err() || !matches!(mapped, Some(Ok(()))) {
            return out;
        }
        let period_ns = queue.get_timestamp_period() as f64;
        if let Ok(data) = slice.get_mapped_range() {
            let ts: &[u64] = bytemuck::cast_slice(&data);
            for (i, t) in out.iter_mut().enumerate() {
                if let (Some(&a), Some(&b)) = (ts.get(2 * i), ts.get(2 * i + 1)) {
                    t.gpu_ms = Some(b.saturating_sub(a) as f64 * period_ns / 1e6);
                }
            }
        }
        buf.unmap();
        out
    }
}
