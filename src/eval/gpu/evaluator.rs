//! [`GpuEvaluator`]: pipelines and buffers of one trajectory problem, and the per-generation
//! upload → three dispatches → readback, with one wait per submission.

use std::sync::Arc;
use std::sync::mpsc;

use rayon::prelude::*;

use super::context::GpuContext;
use super::layout::GpuProblemData;
use super::shaders::LANES;
use crate::error::{Error, Result};
use crate::eval::{Dims, Evaluations, Evaluator};
use crate::problem::trajectory::TrajectoryProblem;

/// Batches start at multiples of this many particles, so every binding offset is a multiple of
/// `256 × 4` bytes, above any adapter's `min_storage_buffer_offset_alignment` (at most 256).
const PARTICLE_UNIT: usize = 256;

/// Bytes per f32.
const F32: usize = 4;

/// Evaluates a trajectory problem for a whole swarm on the GPU, in float32.
///
/// Built once per problem: the pipelines (specialised to the problem's [`super::Shape`],
/// cached on the context) and the problem buffers (links, limits, via points) are made in
/// [`GpuEvaluator::new`]; the swarm buffers are made on the first [`Evaluator::evaluate`] and
/// kept, grown only when the swarm grows. Each call uploads the decision vectors as f32,
/// submits the three stages, maps the readback buffer right after the submission and waits
/// once; only the objectives and constraint values come back.
///
/// A particle whose intervals are not all positive and finite (in f32) is not a trajectory:
/// its objectives and constraints are `+inf`, as on the CPU.
///
/// Dispatches are split into batches so that no binding exceeds the adapter's
/// `max_storage_buffer_binding_size`, and into submissions so that no buffer exceeds
/// `max_buffer_size` (both read from the adapter); each dispatch is 2-D beyond
/// `max_compute_workgroups_per_dimension` workgroups.
pub struct GpuEvaluator {
    ctx: Arc<GpuContext>,
    data: GpuProblemData,
    pipelines: [wgpu::ComputePipeline; 3],
    params: wgpu::Buffer,
    links: wgpu::Buffer,
    via: wgpu::Buffer,
    limits: wgpu::Buffer,
    /// Most particles per batch (dispatch set) and per submission.
    batch_cap: usize,
    group_cap: usize,
    swarm: Option<SwarmBuffers>,
    upload: Vec<f32>,
    /// Per particle of the current call: whether its intervals form a trajectory.
    valid: Vec<bool>,
    /// Timestamp queries around each submission's compute pass, where the device has them.
    timer: Option<Timer>,
    /// GPU time of the compute passes of the last [`Evaluator::evaluate`] call \[s\].
    gpu_seconds: Option<f64>,
}

/// Two timestamps (start and end of a compute pass) and the buffer they resolve into; they
/// are copied behind the output rows into the readback buffer, so one mapping reads both.
struct Timer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    /// Nanoseconds per timestamp tick.
    period: f64,
}

/// Bytes of the two resolved timestamps.
const TIMESTAMP_BYTES: u64 = 2 * wgpu::QUERY_SIZE as u64;

/// Buffers sized for a swarm, and the bind groups of its batches.
struct SwarmBuffers {
    /// Particles per submission the buffers hold.
    group_capacity: usize,
    /// Particles per batch the scratch buffers hold.
    batch_capacity: usize,
    x: wgpu::Buffer,
    coeffs: wgpu::Buffer,
    peaks: wgpu::Buffer,
    out: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// Swarm size the bind groups below were made for.
    n: usize,
    /// Bind groups for a full submission and for the last (shorter) one.
    full: Vec<Batch>,
    last: Vec<Batch>,
}

/// One batch of a submission: `count` particles.
struct Batch {
    count: usize,
    binds: [wgpu::BindGroup; 3],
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
        let timer = if ctx.has_timestamps() {
            Some(ctx.scoped("timestamp queries", || Timer {
                queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("evaluate"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                }),
                resolve: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamps"),
                    size: TIMESTAMP_BYTES,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                period: f64::from(ctx.queue.get_timestamp_period()),
            })?)
        } else {
            None
        };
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
            swarm: None,
            upload: Vec::new(),
            valid: Vec::new(),
            timer,
            gpu_seconds: None,
        })
    }

    /// GPU time \[s\] of the compute work of the last [`Evaluator::evaluate`] call, from
    /// timestamp queries; `None` where the device has none (the end-to-end time then is all
    /// there is).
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

    /// Most particles per batch (one dispatch per stage) and per submission, as derived from
    /// the adapter's limits.
    pub fn split_caps(&self) -> (usize, usize) {
        (self.batch_cap, self.group_cap)
    }

    /// Lowers the particles per batch and per submission below what the adapter allows
    /// (rounded down to multiples of 256; a submission holds whole batches). Tests use it to
    /// exercise the splitting on small swarms.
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

    /// Makes sure the swarm buffers and bind groups fit `n` particles.
    fn prepare(&mut self, n: usize) -> Result<()> {
        let group = n.min(self.group_cap);
        let batch = n.min(self.batch_cap);
        let fits = self
            .swarm
            .as_ref()
            .is_some_and(|s| s.group_capacity >= group && s.batch_capacity >= batch);
        if !fits {
            self.swarm = None; // free before allocating the larger set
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
            let (x, coeffs, peaks, out, readback) = self.ctx.scoped("swarm buffers", || {
                (
                    make(
                        "x",
                        bytes(group, d.n_spans()),
                        storage | wgpu::BufferUsages::COPY_DST,
                    ),
                    // COPY_SRC: `stage_buffers` reads them back for the stage tests.
                    make(
                        "coeffs",
                        bytes(batch, d.coeff_floats()),
                        storage | wgpu::BufferUsages::COPY_SRC,
                    ),
                    make(
                        "peaks",
                        bytes(batch, d.peak_floats()),
                        storage | wgpu::BufferUsages::COPY_SRC,
                    ),
                    make(
                        "out",
                        bytes(group, d.out_stride()),
                        storage | wgpu::BufferUsages::COPY_SRC,
                    ),
                    make(
                        "readback",
                        bytes(group, d.out_stride()) + TIMESTAMP_BYTES,
                        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    ),
                )
            })?;
            self.swarm = Some(SwarmBuffers {
                group_capacity: group,
                batch_capacity: batch,
                x,
                coeffs,
                peaks,
                out,
                readback,
                n: 0,
                full: Vec::new(),
                last: Vec::new(),
            });
        }
        let swarm = self.swarm.as_ref().expect("swarm buffers were just made");
        if swarm.n != n {
            let full = self.batches(swarm, group)?;
            let rest = n % group;
            let last = if rest == 0 {
                Vec::new()
            } else {
                self.batches(swarm, rest)?
            };
            let swarm = self.swarm.as_mut().expect("swarm buffers were just made");
            swarm.full = full;
            swarm.last = last;
            swarm.n = n;
        }
        Ok(())
    }

    /// Bind groups for the batches of a submission of `g` particles.
    fn batches(&self, swarm: &SwarmBuffers, g: usize) -> Result<Vec<Batch>> {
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
                    let (m, co, pk, os) = (
                        d.n_spans(),
                        d.coeff_floats(),
                        d.peak_floats(),
                        d.out_stride(),
                    );
                    let coeffs = || range(&swarm.coeffs, 0, count, co);
                    let peaks = || range(&swarm.peaks, 0, count, pk);
                    let out = || range(&swarm.out, start, count, os);
                    Batch {
                        count,
                        binds: [
                            bind(
                                0,
                                vec![
                                    self.via.as_entire_binding(),
                                    range(&swarm.x, start, count, m),
                                    coeffs(),
                                    out(),
                                ],
                            ),
                            bind(
                                1,
                                vec![
                                    self.params.as_entire_binding(),
                                    self.links.as_entire_binding(),
                                    coeffs(),
                                    peaks(),
                                ],
                            ),
                            bind(
                                2,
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

    /// Workgroups of each stage for `count` particles: stages 1 and 2 one workgroup per
    /// particle, stage 3 one invocation per (particle, joint) with whole particles per
    /// workgroup.
    fn workgroups(&self, count: usize) -> [usize; 3] {
        let per_group = LANES as usize / self.data.n_joints();
        [count, count, count.div_ceil(per_group)]
    }

    /// Runs one submission of `g` particles whose f32 decision vectors are `xs`, and writes
    /// their rows into `objectives` and `constraints`. Returns the GPU time of its compute
    /// pass \[s\] where there are timestamp queries.
    fn run_group(
        &self,
        xs: &[f32],
        last: bool,
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<Option<f64>> {
        let swarm = self.swarm.as_ref().expect("prepare() ran");
        let batches = if last { &swarm.last } else { &swarm.full };
        let m = self.data.n_spans();
        let os = self.data.out_stride();
        let g = xs.len() / m;
        let out_bytes = (g * os * F32) as u64;
        let read_bytes = out_bytes
            + if self.timer.is_some() {
                TIMESTAMP_BYTES
            } else {
                0
            };
        let max_dim = self.ctx.limits().max_compute_workgroups_per_dimension as usize;
        let slice = swarm.readback.slice(..read_bytes);
        let (tx, rx) = mpsc::channel();
        let submission = self.ctx.scoped("dispatch", || {
            self.ctx
                .queue
                .write_buffer(&swarm.x, 0, bytemuck::cast_slice(xs));
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("evaluate"),
                });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("evaluate"),
                    timestamp_writes: self.timer.as_ref().map(|t| {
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
            enc.copy_buffer_to_buffer(&swarm.out, 0, &swarm.readback, 0, out_bytes);
            if let Some(t) = &self.timer {
                enc.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
                enc.copy_buffer_to_buffer(
                    &t.resolve,
                    0,
                    &swarm.readback,
                    out_bytes,
                    TIMESTAMP_BYTES,
                );
            }
            let submission = self.ctx.submit(enc.finish());
            // Map right away: the one wait below covers the work and the mapping.
            slice.map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
            submission
        })?;
        self.ctx.wait(submission, "evaluation")?;
        match rx.try_recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                return Err(Error::Gpu {
                    reason: format!("readback: {e}"),
                });
            }
            Err(_) => {
                return Err(Error::Gpu {
                    reason: "readback: the buffer was not mapped".into(),
                });
            }
        }
        let seconds = {
            let view = slice.get_mapped_range().map_err(|e| Error::Gpu {
                reason: format!("readback: {e}"),
            })?;
            let (rows, stamps) = view.split_at(out_bytes as usize);
            let rows: &[f32] = bytemuck::cast_slice(rows);
            let c = os - 3;
            rows.par_chunks_exact(os)
                .zip(objectives.par_chunks_exact_mut(3))
                .zip(constraints.par_chunks_exact_mut(c))
                .for_each(|((row, o), k)| {
                    for (d, &v) in o.iter_mut().zip(&row[..3]) {
                        *d = f64::from(v);
                    }
                    for (d, &v) in k.iter_mut().zip(&row[3..]) {
                        *d = f64::from(v);
                    }
                });
            self.timer.as_ref().map(|t| {
                let ticks: [u64; 2] = bytemuck::pod_read_unaligned(stamps);
                ticks[1].saturating_sub(ticks[0]) as f64 * t.period * 1e-9
            })
        };
        swarm.readback.unmap();
        Ok(seconds)
    }
}

/// What stages 1 and 2 left in their buffers for one swarm ([`GpuEvaluator::stage_buffers`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageBuffers {
    /// Stage 1's coefficient rows, [`GpuProblemData::coeff_floats`] per particle.
    pub coeffs: Vec<f32>,
    /// Stage 2's peak buffer, [`GpuProblemData::peak_floats`] per particle.
    pub peaks: Vec<f32>,
}

impl GpuEvaluator {
    /// Evaluates `x` (a swarm that fits one batch) into `out`, then reads back the buffers
    /// stages 1 and 2 wrote, so that each stage can be checked against its CPU twin
    /// ([`super::twin`]). A second submission and wait: for tests, not for the optimiser.
    pub fn stage_buffers(&mut self, x: &[f64], out: &mut Evaluations) -> Result<StageBuffers> {
        self.evaluate(x, out)?;
        if out.n > self.batch_cap {
            return Err(Error::invalid(
                "stage buffers",
                format!(
                    "{} particles; at most one batch of {}",
                    out.n, self.batch_cap
                ),
            ));
        }
        let swarm = self
            .swarm
            .as_ref()
            .expect("evaluate() prepared the buffers");
        let sizes = [
            (out.n * self.data.coeff_floats() * F32) as u64,
            (out.n * self.data.peak_floats() * F32) as u64,
        ];
        let device = &self.ctx.device;
        let staging = self.ctx.scoped("stage readback", || {
            let staging = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("stage readback"),
                size: sizes[0] + sizes[1],
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut enc = device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(&swarm.coeffs, 0, &staging, 0, sizes[0]);
            enc.copy_buffer_to_buffer(&swarm.peaks, 0, &staging, sizes[0], sizes[1]);
            let submission = self.ctx.submit(enc.finish());
            staging.slice(..).map_async(wgpu::MapMode::Read, |_| {});
            (staging, submission)
        })?;
        let (staging, submission) = staging;
        self.ctx.wait(submission, "stage readback")?;
        let view = staging
            .slice(..)
            .get_mapped_range()
            .map_err(|e| Error::Gpu {
                reason: format!("stage readback: {e}"),
            })?;
        let floats: &[f32] = bytemuck::cast_slice(&view);
        let (coeffs, peaks) = floats.split_at(sizes[0] as usize / F32);
        Ok(StageBuffers {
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
            n_constraints: 4 * self.data.n_joints(),
        }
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
        if n == 0 {
            return Ok(());
        }
        // f32 intervals, and whether each particle's are a trajectory (positive and finite in
        // f32: the knot spans are divided by). The others get placeholder intervals of 1 s and
        // +inf results.
        self.upload.resize(x.len(), 0.0);
        self.valid.resize(n, false);
        self.upload
            .par_chunks_mut(m)
            .zip(x.par_chunks(m))
            .zip(self.valid.par_iter_mut())
            .for_each(|((up, xs), ok)| {
                *ok = xs.iter().all(|&v| {
                    let f = v as f32;
                    v.is_finite() && f > 0.0 && f.is_finite()
                });
                for (u, &v) in up.iter_mut().zip(xs) {
                    *u = if *ok { v as f32 } else { 1.0 };
                }
            });
        self.prepare(n)?;
        let upload = std::mem::take(&mut self.upload);
        let group = n.min(self.group_cap);
        let c = dims.n_constraints;
        let mut gpu_seconds = Some(0.0);
        let result = (0..n).step_by(group).try_for_each(|start| {
            let g = group.min(n - start);
            let t = self.run_group(
                &upload[start * m..(start + g) * m],
                g < group,
                &mut out.objectives[3 * start..3 * (start + g)],
                &mut out.constraints[c * start..c * (start + g)],
            )?;
            gpu_seconds = gpu_seconds.zip(t).map(|(a, b)| a + b);
            Ok::<(), Error>(())
        });
        self.upload = upload;
        self.gpu_seconds = None;
        result?;
        self.gpu_seconds = gpu_seconds;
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
