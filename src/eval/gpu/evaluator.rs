//! [`GpuEvaluator`]: pipelines and buffers of one trajectory problem, and the per-generation
//! upload → four dispatches (three stages, the first in two kernels) → readback, one
//! submission and one wait per chunk of the swarm, the chunks pipelined so that the host
//! converts one while the device runs the next.

use std::collections::VecDeque;
use std::sync::Arc;

use rayon::prelude::*;

use super::context::{GpuContext, PendingMap};
use super::layout::GpuProblemData;
use super::shaders::{LANES, STAGES};
use crate::error::{Error, Result};
use crate::eval::{Dims, Evaluations, Evaluator};
use crate::problem::trajectory::TrajectoryProblem;

/// Batches start at multiples of this many particles, so every binding offset is a multiple of
/// `256 × 4` bytes, above any adapter's `min_storage_buffer_offset_alignment` (at most 256).
const PARTICLE_UNIT: usize = 256;

/// Bytes per f32.
const F32: usize = 4;

/// How a generation is split into chunks, each one submission with its own upload, dispatches
/// and readback, pipelined: chunk `k + 1` is uploaded and submitted before chunk `k` is waited
/// for, and chunk `k` is converted to f64 while the device runs chunk `k + 1`.
///
/// A swarm of `n` particles is split into `min(most, n / min_particles)` chunks of equal size
/// (at least one), more only where the adapter's `max_buffer_size` caps a submission. Each
/// chunk costs one submission and one wait, so a swarm below `2 × min_particles` is one
/// submission and one wait, as without chunking. Results do not depend on the chunking: every
/// particle is computed by the same kernels on the same inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunking {
    /// Most chunks, and so most submissions in flight (1: no chunking).
    pub most: usize,
    /// Fewest particles per chunk: below it, the cost of a submission and a wait outweighs
    /// the overlap.
    pub min_particles: usize,
}

impl Default for Chunking {
    /// Up to 4 chunks of at least 16,384 particles: a 200,000-particle swarm runs as 4
    /// chunks of 50,000.
    fn default() -> Self {
        Self {
            most: 4,
            min_particles: 16_384,
        }
    }
}

/// Evaluates a trajectory problem for a whole swarm on the GPU, in float32.
///
/// Built once per problem: the pipelines (specialised to the problem's [`super::Shape`],
/// cached on the context) and the problem buffers (links, limits, via points) are made in
/// [`GpuEvaluator::new`]; the swarm buffers are made on the first [`Evaluator::evaluate`] and
/// kept, grown only when the chunks grow. Each chunk ([`Chunking`]) uploads its decision
/// vectors as f32, submits the four kernels, maps its readback buffer right after the
/// submission and waits once; only the objectives and constraint values come back.
///
/// A particle whose intervals are not all positive and finite (in f32) is not a trajectory:
/// its objectives and constraints are `+inf`, as on the CPU.
///
/// Dispatches are split into batches so that no binding exceeds the adapter's
/// `max_storage_buffer_binding_size`, and chunks are capped so that no buffer exceeds
/// `max_buffer_size` (both read from the adapter); each dispatch is 2-D beyond
/// `max_compute_workgroups_per_dimension` workgroups.
///
/// Evaluators on other threads may share the context (see [`GpuContext::wait_mapped`]).
pub struct GpuEvaluator {
    ctx: Arc<GpuContext>,
    data: GpuProblemData,
    pipelines: [wgpu::ComputePipeline; STAGES],
    params: wgpu::Buffer,
    links: wgpu::Buffer,
    via: wgpu::Buffer,
    limits: wgpu::Buffer,
    /// Most particles per batch (dispatch set) and per chunk (submission).
    batch_cap: usize,
    group_cap: usize,
    chunking: Chunking,
    swarm: Option<SwarmBuffers>,
    /// The f32 decision vectors of the chunk being uploaded.
    upload: Vec<f32>,
    /// Per particle of the current call: whether its intervals form a trajectory.
    valid: Vec<bool>,
    /// Nanoseconds per timestamp tick, where the device has timestamp queries.
    timestamp_period: Option<f64>,
    /// GPU time of the compute passes of the last [`Evaluator::evaluate`] call \[s\].
    gpu_seconds: Option<f64>,
}

/// Bytes of the two resolved timestamps of a compute pass.
const TIMESTAMP_BYTES: u64 = 2 * wgpu::QUERY_SIZE as u64;

/// How one call's swarm is split ([`Chunking`], [`GpuEvaluator::split_caps`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Plan {
    /// Particles per chunk (the last may have fewer).
    chunk: usize,
    /// Chunks.
    chunks: usize,
    /// Chunks in flight at once, each with its own buffers (a ring when `chunks > slots`).
    slots: usize,
}

/// Buffers sized for a plan, and the bind groups of its batches.
struct SwarmBuffers {
    /// Particles per chunk each slot holds.
    chunk_capacity: usize,
    /// Particles per batch the scratch buffers hold.
    batch_capacity: usize,
    /// Scratch of stages 1a → 1b → 2 → 3, one batch; reused by every batch, in queue order.
    fit: wgpu::Buffer,
    coeffs: wgpu::Buffer,
    peaks: wgpu::Buffer,
    slots: Vec<Slot>,
    /// Swarm size and chunk size the bind groups were made for.
    made_for: Option<(usize, usize)>,
    /// Bind groups of the last chunk when it is shorter than the others (its slot's own are
    /// for a full chunk).
    last: Vec<Batch>,
}

/// The buffers of one chunk in flight: its decision vectors, output rows, readback and
/// timestamps.
struct Slot {
    x: wgpu::Buffer,
    out: wgpu::Buffer,
    readback: wgpu::Buffer,
    timer: Option<Timer>,
    /// Bind groups of a full chunk in this slot.
    full: Vec<Batch>,
}

/// Two timestamps (start and end of a chunk's compute pass) and the buffer they resolve into;
/// they are copied behind the output rows into the readback buffer, so one mapping reads both.
struct Timer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
}

/// One batch of a chunk: `count` particles.
struct Batch {
    count: usize,
    binds: [wgpu::BindGroup; STAGES],
}

impl GpuEvaluator {
    /// Uploads the problem data to `ctx`'s device and gets the pipelines of its shape
    /// ([`GpuContext::pipelines`]).
    pub fn new(ctx: Arc<GpuContext>, data: GpuProblemData) -> Result<Self> {
        let device = &ctx.device;
        let pipelines = ctx.pipelines(data.shape)?;
        let (params, links, via, limits) = ctx.scoped("problem buffers", || {
            use wgpu::util::DeviceExt;
            let make = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
            };
            (
                make(
                    "params",
                    bytemuck::bytes_of(&data.params),
                    wgpu::BufferUsages::UNIFORM,
                ),
                make(
                    "links",
                    bytemuck::cast_slice(&data.links),
                    wgpu::BufferUsages::UNIFORM,
                ),
                make(
                    "via",
                    bytemuck::cast_slice(&data.via),
                    wgpu::BufferUsages::STORAGE,
                ),
                make(
                    "limits",
                    bytemuck::cast_slice(&data.limits),
                    wgpu::BufferUsages::STORAGE,
                ),
            )
        })?;
        let (batch_cap, group_cap) = split_caps(&data, ctx.limits())?;
        let timestamp_period = ctx
            .has_timestamps()
            .then(|| f64::from(ctx.queue.get_timestamp_period()));
        Ok(Self {
            ctx,
            data,
            pipelines,
            params,
            links,
            via,
            limits,
            batch_cap,
            group_cap,
            chunking: Chunking::default(),
            swarm: None,
            upload: Vec::new(),
            valid: Vec::new(),
            timestamp_period,
            gpu_seconds: None,
        })
    }

    /// GPU time \[s\] of the compute work of the last [`Evaluator::evaluate`] call (the sum
    /// over its chunks' compute passes), from timestamp queries; `None` where the device has
    /// none (the end-to-end time then is all there is).
    pub fn gpu_seconds(&self) -> Option<f64> {
        self.gpu_seconds
    }

    /// An evaluator for `problem` on `ctx` ([`GpuProblemData::from_problem`]).
    pub fn for_problem(ctx: Arc<GpuContext>, problem: &TrajectoryProblem) -> Result<Self> {
        Self::new(ctx, GpuProblemData::from_problem(problem)?)
    }

    /// The context this evaluator runs on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The problem data this evaluator uploaded.
    pub fn data(&self) -> &GpuProblemData {
        &self.data
    }

    /// Most particles per batch (one dispatch per stage) and per chunk (one submission), as
    /// derived from the adapter's limits.
    pub fn split_caps(&self) -> (usize, usize) {
        (self.batch_cap, self.group_cap)
    }

    /// Lowers the particles per batch and per chunk below what the adapter allows (rounded
    /// down to multiples of 256; a chunk holds whole batches). Tests use it to exercise the
    /// splitting on small swarms.
    pub fn limit_split(&mut self, batch: usize, group: usize) -> Result<()> {
        let batch = batch.min(self.batch_cap) / PARTICLE_UNIT * PARTICLE_UNIT;
        if batch == 0 {
            return Err(Error::invalid(
                "GPU batch size",
                format!("must be at least {PARTICLE_UNIT} particles"),
            ));
        }
        let group = (group.min(self.group_cap) / batch * batch).max(batch);
        self.batch_cap = batch;
        self.group_cap = group;
        self.swarm = None;
        Ok(())
    }

    /// How generations are split into pipelined chunks ([`Chunking::default`] unless set).
    pub fn chunking(&self) -> Chunking {
        self.chunking
    }

    /// Sets how generations are split into pipelined chunks; `most` and `min_particles` must
    /// be at least 1.
    pub fn set_chunking(&mut self, chunking: Chunking) -> Result<()> {
        if chunking.most == 0 || chunking.min_particles == 0 {
            return Err(Error::invalid(
                "GPU chunking",
                format!("{chunking:?}: most and min_particles must be at least 1"),
            ));
        }
        self.chunking = chunking;
        Ok(())
    }

    /// The split of a swarm of `n > 0` particles: `min(most, n / min_particles)` chunks of
    /// equal size (at least one), each within a submission's cap.
    fn plan(&self, n: usize) -> Plan {
        let wanted = (n / self.chunking.min_particles).clamp(1, self.chunking.most);
        let chunk = n.div_ceil(wanted).min(self.group_cap);
        let chunks = n.div_ceil(chunk);
        Plan {
            chunk,
            chunks,
            slots: chunks.min(self.chunking.most),
        }
    }

    /// Makes sure the swarm buffers and bind groups fit `plan` for `n` particles.
    fn prepare(&mut self, n: usize, plan: Plan) -> Result<()> {
        let batch = plan.chunk.min(self.batch_cap);
        let fits = self.swarm.as_ref().is_some_and(|s| {
            s.chunk_capacity >= plan.chunk
                && s.batch_capacity >= batch
                && s.slots.len() >= plan.slots
        });
        if !fits {
            self.swarm = None; // free before allocating the larger set
            self.swarm = Some(self.make_buffers(plan.chunk, batch, plan.slots)?);
        }
        let swarm = self.swarm.as_ref().expect("swarm buffers were just made");
        if swarm.made_for != Some((n, plan.chunk)) {
            let full = swarm
                .slots
                .iter()
                .map(|slot| self.batches(swarm, slot, plan.chunk))
                .collect::<Result<Vec<_>>>()?;
            let rest = n - (plan.chunks - 1) * plan.chunk;
            let last = if rest == plan.chunk {
                Vec::new()
            } else {
                let slot = &swarm.slots[(plan.chunks - 1) % plan.slots];
                self.batches(swarm, slot, rest)?
            };
            let swarm = self.swarm.as_mut().expect("swarm buffers were just made");
            for (slot, f) in swarm.slots.iter_mut().zip(full) {
                slot.full = f;
            }
            swarm.last = last;
            swarm.made_for = Some((n, plan.chunk));
        }
        Ok(())
    }

    /// Scratch buffers for batches of `batch` particles and `slots` slots of `chunk`.
    fn make_buffers(&self, chunk: usize, batch: usize, slots: usize) -> Result<SwarmBuffers> {
        let d = &self.data;
        let device = &self.ctx.device;
        let bytes = |particles: usize, floats: usize| (particles * floats * F32) as u64;
        let storage = wgpu::BufferUsages::STORAGE;
        let make = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let timed = self.timestamp_period.is_some();
        self.ctx.scoped("swarm buffers", || SwarmBuffers {
            chunk_capacity: chunk,
            batch_capacity: batch,
            // COPY_SRC: `stage_buffers` reads them back for the stage tests.
            fit: make(
                "fit",
                bytes(batch, d.fit_floats()),
                storage | wgpu::BufferUsages::COPY_SRC,
            ),
            coeffs: make(
                "coeffs",
                bytes(batch, d.coeff_floats()),
                storage | wgpu::BufferUsages::COPY_SRC,
            ),
            peaks: make(
                "peaks",
                bytes(batch, d.peak_floats()),
                storage | wgpu::BufferUsages::COPY_SRC,
            ),
            slots: (0..slots)
                .map(|_| Slot {
                    x: make(
                        "x",
                        bytes(chunk, d.n_spans()),
                        storage | wgpu::BufferUsages::COPY_DST,
                    ),
                    out: make(
                        "out",
                        bytes(chunk, d.out_stride()),
                        storage | wgpu::BufferUsages::COPY_SRC,
                    ),
                    readback: make(
                        "readback",
                        bytes(chunk, d.out_stride()) + TIMESTAMP_BYTES,
                        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    ),
                    timer: timed.then(|| Timer {
                        queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                            label: Some("evaluate"),
                            ty: wgpu::QueryType::Timestamp,
                            count: 2,
                        }),
                        resolve: make(
                            "timestamps",
                            TIMESTAMP_BYTES,
                            wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                        ),
                    }),
                    full: Vec::new(),
                })
                .collect(),
            made_for: None,
            last: Vec::new(),
        })
    }

    /// Bind groups for the batches of a chunk of `g` particles in `slot`.
    fn batches(&self, swarm: &SwarmBuffers, slot: &Slot, g: usize) -> Result<Vec<Batch>> {
        let d = &self.data;
        let device = &self.ctx.device;
        fn range(
            buf: &wgpu::Buffer,
            start: usize,
            count: usize,
            floats: usize,
        ) -> wgpu::BindingResource<'_> {
            wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: buf,
                offset: (start * floats * F32) as u64,
                size: wgpu::BufferSize::new((count * floats * F32) as u64),
            })
        }
        let bind = |stage: usize, resources: Vec<wgpu::BindingResource>| {
            let entries: Vec<_> = resources
                .into_iter()
                .enumerate()
                .map(|(i, resource)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource,
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(super::shaders::ALL[stage].0),
                layout: &self.pipelines[stage].get_bind_group_layout(0),
                entries: &entries,
            })
        };
        self.ctx.scoped("bind groups", || {
            (0..g)
                .step_by(self.batch_cap)
                .map(|start| {
                    let count = self.batch_cap.min(g - start);
                    let (m, fs, co, pk, os) = (
                        d.n_spans(),
                        d.fit_floats(),
                        d.coeff_floats(),
                        d.peak_floats(),
                        d.out_stride(),
                    );
                    let fit = || range(&swarm.fit, 0, count, fs);
                    let coeffs = || range(&swarm.coeffs, 0, count, co);
                    let peaks = || range(&swarm.peaks, 0, count, pk);
                    let out = || range(&slot.out, start, count, os);
                    Batch {
                        count,
                        binds: [
                            bind(0, vec![range(&slot.x, start, count, m), fit()]),
                            bind(
                                1,
                                vec![
                                    self.via.as_entire_binding(),
                                    fit(),
                                    coeffs(),
                                    self.limits.as_entire_binding(),
                                    out(),
                                ],
                            ),
                            bind(
                                2,
                                vec![
                                    self.params.as_entire_binding(),
                                    self.links.as_entire_binding(),
                                    coeffs(),
                                    peaks(),
                                ],
                            ),
                            bind(
                                3,
                                vec![
                                    self.params.as_entire_binding(),
                                    self.links.as_entire_binding(),
                                    coeffs(),
                                    peaks(),
                                    self.limits.as_entire_binding(),
                                    out(),
                                ],
                            ),
                        ],
                    }
                })
                .collect()
        })
    }

    /// Workgroups of each stage for `count` particles: stage 1a one invocation per particle,
    /// stages 1b and 3 one invocation per (particle, joint) with whole particles per
    /// workgroup, stage 2 one workgroup per particle.
    fn workgroups(&self, count: usize) -> [usize; STAGES] {
        let lanes = LANES as usize;
        let per_group = lanes / self.data.n_joints();
        [
            count.div_ceil(lanes),
            count.div_ceil(per_group),
            count,
            count.div_ceil(per_group),
        ]
    }

    /// Bytes read back for a chunk of `g` particles: its output rows, then the timestamps
    /// where there are any.
    fn read_bytes(&self, g: usize) -> (u64, u64) {
        let out_bytes = (g * self.data.out_stride() * F32) as u64;
        let stamps = if self.timestamp_period.is_some() {
            TIMESTAMP_BYTES
        } else {
            0
        };
        (out_bytes, out_bytes + stamps)
    }

    /// Converts chunk `k` of `x` (f64 decision vectors, `plan`) to f32 with its particles'
    /// validity in `valid`, uploads it, submits its dispatches and its copy to the readback
    /// buffer, and requests the mapping.
    fn launch(
        &self,
        x: &[f64],
        plan: Plan,
        k: usize,
        upload: &mut Vec<f32>,
        valid: &mut [bool],
    ) -> Result<PendingMap> {
        let swarm = self.swarm.as_ref().expect("prepare() ran");
        let m = self.data.n_spans();
        let start = k * plan.chunk;
        let g = plan.chunk.min(valid.len() - start);
        let slot = &swarm.slots[k % plan.slots];
        let batches = if g < plan.chunk {
            &swarm.last
        } else {
            &slot.full
        };
        // f32 intervals, and whether each particle's are a trajectory (positive and finite in
        // f32: the knot spans are divided by). The others get placeholder intervals of 1 s and
        // +inf results.
        upload.resize(g * m, 0.0);
        upload
            .par_chunks_mut(m)
            .zip(x[start * m..(start + g) * m].par_chunks(m))
            .zip(valid[start..start + g].par_iter_mut())
            .for_each(|((up, xs), ok)| {
                *ok = xs.iter().all(|&v| {
                    let f = v as f32;
                    v.is_finite() && f > 0.0 && f.is_finite()
                });
                for (u, &v) in up.iter_mut().zip(xs) {
                    *u = if *ok { v as f32 } else { 1.0 };
                }
            });
        let (out_bytes, read_bytes) = self.read_bytes(g);
        let max_dim = self.ctx.limits().max_compute_workgroups_per_dimension as usize;
        self.ctx.scoped("dispatch", || {
            self.ctx
                .queue
                .write_buffer(&slot.x, 0, bytemuck::cast_slice(upload));
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("evaluate"),
                });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("evaluate"),
                    timestamp_writes: slot.timer.as_ref().map(|t| {
                        wgpu::ComputePassTimestampWrites {
                            query_set: &t.queries,
                            beginning_of_pass_write_index: Some(0),
                            end_of_pass_write_index: Some(1),
                        }
                    }),
                });
                for b in batches {
                    for (stage, (pipeline, groups)) in self
                        .pipelines
                        .iter()
                        .zip(self.workgroups(b.count))
                        .enumerate()
                    {
                        let [x, y] = grid(groups, max_dim);
                        pass.set_pipeline(pipeline);
                        pass.set_bind_group(0, &b.binds[stage], &[]);
                        pass.dispatch_workgroups(x, y, 1);
                    }
                }
            }
            enc.copy_buffer_to_buffer(&slot.out, 0, &slot.readback, 0, out_bytes);
            if let Some(t) = &slot.timer {
                enc.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
                enc.copy_buffer_to_buffer(
                    &t.resolve,
                    0,
                    &slot.readback,
                    out_bytes,
                    TIMESTAMP_BYTES,
                );
            }
            let submission = self.ctx.submit(enc.finish());
            // Map right away: the one wait for this chunk covers the work and the mapping.
            self.ctx
                .map_after(slot.readback.slice(..read_bytes), submission)
        })
    }

    /// Waits for chunk `k` (`pending`, from [`GpuEvaluator::launch`]) and writes its rows into
    /// `out`. Returns the GPU time of its compute pass \[s\] where there are timestamps.
    fn finish(
        &self,
        plan: Plan,
        k: usize,
        pending: PendingMap,
        out: &mut Evaluations,
    ) -> Result<Option<f64>> {
        self.ctx.wait_mapped(pending, "evaluation")?;
        let swarm = self.swarm.as_ref().expect("prepare() ran");
        let slot = &swarm.slots[k % plan.slots];
        let start = k * plan.chunk;
        let g = plan.chunk.min(out.n - start);
        let os = self.data.out_stride();
        let c = os - 3;
        let (out_bytes, read_bytes) = self.read_bytes(g);
        let slice = slot.readback.slice(..read_bytes);
        let seconds = {
            let view = slice.get_mapped_range().map_err(|e| Error::Gpu {
                reason: format!("readback: {e}"),
            })?;
            let (rows, stamps) = view.split_at(out_bytes as usize);
            let rows: &[f32] = bytemuck::cast_slice(rows);
            rows.par_chunks_exact(os)
                .zip(out.objectives[3 * start..3 * (start + g)].par_chunks_exact_mut(3))
                .zip(out.constraints[c * start..c * (start + g)].par_chunks_exact_mut(c))
                .for_each(|((row, o), k)| {
                    for (d, &v) in o.iter_mut().zip(&row[..3]) {
                        *d = f64::from(v);
                    }
                    for (d, &v) in k.iter_mut().zip(&row[3..]) {
                        *d = f64::from(v);
                    }
                });
            self.timestamp_period.map(|period| {
                let ticks: [u64; 2] = bytemuck::pod_read_unaligned(stamps);
                ticks[1].saturating_sub(ticks[0]) as f64 * period * 1e-9
            })
        };
        slot.readback.unmap();
        Ok(seconds)
    }

    /// Runs every chunk of `plan` ([`GpuEvaluator::pipeline`]) and records the GPU time.
    fn run_chunks(&mut self, x: &[f64], plan: Plan, out: &mut Evaluations) -> Result<()> {
        let mut upload = std::mem::take(&mut self.upload);
        let mut valid = std::mem::take(&mut self.valid);
        let result = self.pipeline(x, plan, out, &mut upload, &mut valid);
        self.upload = upload;
        self.valid = valid;
        self.gpu_seconds = result?;
        Ok(())
    }

    /// Runs every chunk of `plan` through the slots: chunk `k` is launched once the chunk
    /// that used its slot before has been finished, so up to `plan.slots` chunks are in
    /// flight while the host converts the oldest. Returns the summed GPU time \[s\].
    fn pipeline(
        &self,
        x: &[f64],
        plan: Plan,
        out: &mut Evaluations,
        upload: &mut Vec<f32>,
        valid: &mut [bool],
    ) -> Result<Option<f64>> {
        let mut in_flight = VecDeque::with_capacity(plan.slots);
        let mut gpu_seconds = Some(0.0);
        for k in 0..plan.chunks {
            if in_flight.len() == plan.slots {
                let (j, pending) = in_flight.pop_front().expect("a chunk in flight");
                let t = self.finish(plan, j, pending, out)?;
                gpu_seconds = gpu_seconds.zip(t).map(|(a, b)| a + b);
            }
            in_flight.push_back((k, self.launch(x, plan, k, upload, valid)?));
        }
        for (j, pending) in in_flight {
            let t = self.finish(plan, j, pending, out)?;
            gpu_seconds = gpu_seconds.zip(t).map(|(a, b)| a + b);
        }
        Ok(gpu_seconds)
    }
}

/// What stages 1a, 1b and 2 left in their buffers for one swarm
/// ([`GpuEvaluator::stage_buffers`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageBuffers {
    /// Stage 1a's fit rows, [`GpuProblemData::fit_floats`] per particle.
    pub fit: Vec<f32>,
    /// Stage 1b's coefficients, [`GpuProblemData::coeff_floats`] per particle.
    pub coeffs: Vec<f32>,
    /// Stage 2's peak buffer, [`GpuProblemData::peak_floats`] per particle.
    pub peaks: Vec<f32>,
}

impl GpuEvaluator {
    /// Evaluates `x` (a swarm that fits one batch) into `out`, then reads back the buffers
    /// stages 1a, 1b and 2 wrote, so that each stage can be checked against its CPU twin
    /// ([`super::twin`]). A second submission and wait: for tests, not for the optimiser.
    pub fn stage_buffers(&mut self, x: &[f64], out: &mut Evaluations) -> Result<StageBuffers> {
        self.evaluate(x, out)?;
        if out.n > self.batch_cap || self.plan(out.n.max(1)).chunks > 1 {
            return Err(Error::invalid(
                "stage buffers",
                format!(
                    "{} particles; at most one batch of {} in one chunk",
                    out.n, self.batch_cap
                ),
            ));
        }
        let swarm = self
            .swarm
            .as_ref()
            .expect("evaluate() prepared the buffers");
        let sizes = [
            self.data.fit_floats(),
            self.data.coeff_floats(),
            self.data.peak_floats(),
        ]
        .map(|floats| (out.n * floats * F32) as u64);
        let device = &self.ctx.device;
        let (staging, pending) = self.ctx.scoped("stage readback", || {
            let staging = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("stage readback"),
                size: sizes.iter().sum(),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut enc = device.create_command_encoder(&Default::default());
            let mut at = 0;
            for (buffer, size) in [&swarm.fit, &swarm.coeffs, &swarm.peaks].iter().zip(sizes) {
                enc.copy_buffer_to_buffer(buffer, 0, &staging, at, size);
                at += size;
            }
            let submission = self.ctx.submit(enc.finish());
            let pending = self.ctx.map_after(staging.slice(..), submission);
            (staging, pending)
        })?;
        self.ctx.wait_mapped(pending, "stage readback")?;
        let view = staging
            .slice(..)
            .get_mapped_range()
            .map_err(|e| Error::Gpu {
                reason: format!("stage readback: {e}"),
            })?;
        let floats: &[f32] = bytemuck::cast_slice(&view);
        let (fit, rest) = floats.split_at(sizes[0] as usize / F32);
        let (coeffs, peaks) = rest.split_at(sizes[1] as usize / F32);
        Ok(StageBuffers {
            fit: fit.to_vec(),
            coeffs: coeffs.to_vec(),
            peaks: peaks.to_vec(),
        })
    }
}

/// A dispatch of `groups` workgroups as `[x, y]` with `x <= max_dim` (the shaders flatten it
/// with `flat_workgroup`).
fn grid(groups: usize, max_dim: usize) -> [u32; 2] {
    let x = groups.clamp(1, max_dim.max(1));
    [x as u32, groups.div_ceil(x) as u32]
}

impl Evaluator for GpuEvaluator {
    fn dims(&self) -> Dims {
        Dims {
            n_vars: self.data.n_spans(),
            n_objectives: 3,
            n_constraints: 5 * self.data.n_joints(),
        }
    }

    fn lower_bounds(&self) -> &[f64] {
        &self.data.lower
    }

    fn upper_bounds(&self) -> &[f64] {
        &self.data.upper
    }

    fn backend(&self) -> String {
        format!("gpu: {} (f32)", self.ctx.describe())
    }

    fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> Result<()> {
        let dims = self.dims();
        let m = dims.n_vars;
        if x.len() % m != 0 {
            return Err(Error::invalid(
                "decision vectors",
                format!("length {} is not a multiple of n_vars = {m}", x.len()),
            ));
        }
        let n = x.len() / m;
        out.resize(n, dims);
        self.gpu_seconds = None;
        if n == 0 {
            return Ok(());
        }
        let plan = self.plan(n);
        self.prepare(n, plan)?;
        self.valid.resize(n, false);
        if let Err(e) = self.run_chunks(x, plan, out) {
            // Mappings still pending die with their buffers; the next call makes new ones.
            self.swarm = None;
            return Err(e);
        }
        let c = dims.n_constraints;
        for (i, _) in self.valid.iter().enumerate().filter(|(_, ok)| !**ok) {
            out.objectives[3 * i..3 * (i + 1)].fill(f64::INFINITY);
            out.constraints[c * i..c * (i + 1)].fill(f64::INFINITY);
        }
        Ok(())
    }
}

/// Most particles per batch and per submission allowed by the adapter's limits for `data`.
fn split_caps(data: &GpuProblemData, limits: &wgpu::Limits) -> Result<(usize, usize)> {
    let per_particle = [
        data.n_spans(),
        data.fit_floats(),
        data.coeff_floats(),
        data.peak_floats(),
        data.out_stride(),
    ]
    .map(|f| (f * F32) as u64);
    let widest = per_particle.into_iter().max().unwrap_or(1);
    let binding = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    let batch = (binding / widest).min(u64::from(u32::MAX) / 4);
    let batch = (batch as usize) / PARTICLE_UNIT * PARTICLE_UNIT;
    if batch == 0 {
        return Err(Error::Gpu {
            reason: format!(
                "one particle needs {widest} bytes per binding; the adapter allows \
                 {binding} bytes per storage binding, too few for {PARTICLE_UNIT} particles"
            ),
        });
    }
    let io = (data.n_spans().max(data.out_stride()) * F32) as u64;
    let group = ((limits.max_buffer_size / io) as usize / batch * batch).max(batch);
    Ok((batch, group))
}
