//! [`GpuContext`]: adapter selection, device creation with the adapter's own limits, and the
//! conversion of every wgpu failure (no adapter, validation, out-of-memory, device loss,
//! timeout) into [`Error::Gpu`] — never a panic, never an unbounded wait.

use std::collections::HashMap;
use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use super::layout::Shape;
use super::shaders::STAGES;

use crate::error::{Error, Result};

/// Longest wait for one submission before giving up with an error \[s\]. Generous: lavapipe
/// evaluates a million-particle swarm in tens of seconds.
const SUBMIT_TIMEOUT: Duration = Duration::from_secs(600);

/// Fewest storage buffers per shader stage the stages bind (4 at most per stage).
const NEEDED_STORAGE_BUFFERS: u32 = 4;

/// An adapter, its device and queue, and a slot where asynchronous failures (device loss,
/// uncaptured errors) are recorded so that the next call reports them.
pub struct GpuContext {
    /// The adapter the device was created on.
    pub adapter: wgpu::Adapter,
    /// The device, created with the adapter's limits.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    fault: Arc<Mutex<Option<String>>>,
    /// The stages' shader modules, made on first use.
    modules: Mutex<Option<[wgpu::ShaderModule; STAGES]>>,
    /// The pipelines of every problem shape used so far (compilation is the slow part on
    /// lavapipe).
    pipelines: Mutex<HashMap<Shape, [wgpu::ComputePipeline; STAGES]>>,
    submits: AtomicU64,
    waits: AtomicU64,
}

/// How often a wait whose mapping callback has not run yet looks again \[s\]
/// ([`GpuContext::wait_mapped`]).
const CALLBACK_RECHECK: Duration = Duration::from_millis(5);

/// A readback mapping requested right after the submission that fills the buffer
/// ([`GpuContext::map_after`]), to be waited for with [`GpuContext::wait_mapped`].
pub struct PendingMap {
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<std::result::Result<(), wgpu::BufferAsyncError>>,
}

/// Submissions and waits on a context since it was made ([`GpuContext::counts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuCounts {
    /// Command buffers submitted.
    pub submits: u64,
    /// Blocking waits on the device (polls that wait).
    pub waits: u64,
}

impl GpuContext {
    /// Finds an adapter (honouring `WGPU_BACKEND`, preferring a high-performance one) that
    /// offers what the shaders need. Errors clearly when there is none.
    pub fn request_adapter() -> Result<wgpu::Adapter> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu {
            reason: format!(
                "no GPU adapter found ({e}); install a Vulkan driver (for a software one: Mesa \
                 lavapipe, package mesa-vulkan-drivers) or use the CPU backend"
            ),
        })?;
        check_capabilities(&adapter)?;
        Ok(adapter)
    }

    /// Creates the device and queue on `adapter`, requesting the adapter's own limits (so
    /// large buffers are available) and, where the adapter has it, timestamp queries (the
    /// shaders are plain f32 and need no optional feature).
    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Self> {
        check_capabilities(&adapter)?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = block_on_result(
            adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("trajswarm"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            }),
            "device creation",
        )?;
        let fault = Arc::new(Mutex::new(None));
        let lost = Arc::clone(&fault);
        device.set_device_lost_callback(move |reason, message| {
            record(&lost, format!("device lost ({reason:?}): {message}"));
        });
        let uncaptured = Arc::clone(&fault);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            record(&uncaptured, e.to_string());
        }));
        Ok(Self {
            adapter,
            device,
            queue,
            info,
            limits,
            fault,
            modules: Mutex::new(None),
            pipelines: Mutex::new(HashMap::new()),
            submits: AtomicU64::new(0),
            waits: AtomicU64::new(0),
        })
    }

    /// [`GpuContext::request_adapter`] then [`GpuContext::from_adapter`].
    pub fn new() -> Result<Self> {
        Self::from_adapter(Self::request_adapter()?)
    }

    /// The adapter's description (name, driver, backend, device type).
    pub fn info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// The device's limits (those of the adapter).
    pub fn limits(&self) -> &wgpu::Limits {
        &self.limits
    }

    /// Whether the device was created with timestamp queries (GPU-only timings).
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Whether the adapter is a software rasteriser on the CPU (e.g. lavapipe, llvmpipe):
    /// correct, but its timings say nothing about a GPU.
    pub fn is_software(&self) -> bool {
        is_software(&self.info)
    }

    /// One line for summaries, e.g. `"llvmpipe (LLVM 19.1.7, 256 bits) (Vulkan, software)"`.
    pub fn describe(&self) -> String {
        describe(&self.info)
    }

    /// The stages of `shaders::ALL` specialised to `shape` (its values of the
    /// `override` constants), made on the first call for that shape and shared by every
    /// evaluator on this context.
    pub fn pipelines(&self, shape: Shape) -> Result<[wgpu::ComputePipeline; STAGES]> {
        let poisoned = |_| Error::Gpu {
            reason: "pipeline cache poisoned".into(),
        };
        let mut cache = self.pipelines.lock().map_err(poisoned)?;
        if let Some(p) = cache.get(&shape) {
            return Ok(p.clone());
        }
        let modules = self.modules()?;
        let device = &self.device;
        let constants = shape.constants();
        let made = self.scoped("pipeline creation", || {
            std::array::from_fn(|stage| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(super::shaders::ALL[stage].0),
                    layout: None,
                    module: &modules[stage],
                    entry_point: Some("main"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        // Every workgroup variable is written before it is read.
                        zero_initialize_workgroup_memory: false,
                    },
                    cache: None,
                })
            })
        })?;
        cache.insert(shape, made.clone());
        Ok(made)
    }

    /// The shader modules of `shaders::ALL`, made once.
    fn modules(&self) -> Result<[wgpu::ShaderModule; STAGES]> {
        let mut slot = self.modules.lock().map_err(|_| Error::Gpu {
            reason: "shader module cache poisoned".into(),
        })?;
        if let Some(m) = slot.as_ref() {
            return Ok(m.clone());
        }
        let device = &self.device;
        let checks = wgpu::ShaderRuntimeChecks {
            force_loop_bounding: false,
            ..wgpu::ShaderRuntimeChecks::checked()
        };
        let made = self.scoped("shader compilation", || {
            super::shaders::ALL.map(|(name, src)| {
                let desc = wgpu::ShaderModuleDescriptor {
                    label: Some(name),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                };
                // SAFETY: the only check turned off is naga's forced loop bounding. Every loop
                // of the shaders ends: each runs a counter up to a bound fixed by the override
                // constants or a constant (`for (var i = a; i < b; i += c)` with c > 0, the
                // back substitution's `for (var r = m - 2; r >= 0; r--)`, or halving a power
                // of two down to 0), or, for the sample chunks of
                // sample_rne.wgsl, a count of samples capped by MAX_RESOLVED_PER_SPAN per span;
                // none waits on memory. Bounds checks stay.
                unsafe { device.create_shader_module_trusted(desc, checks) }
            })
        })?;
        *slot = Some(made.clone());
        Ok(made)
    }

    /// Submits `commands` (counted in [`GpuContext::counts`]).
    pub fn submit(&self, commands: wgpu::CommandBuffer) -> wgpu::SubmissionIndex {
        self.submits.fetch_add(1, Ordering::Relaxed);
        self.queue.submit([commands])
    }

    /// Requests the mapping of `slice` for reading, to happen when `submission` (which fills
    /// it) is done. Called right after the submit, so that one wait covers both.
    pub fn map_after(
        &self,
        slice: wgpu::BufferSlice<'_>,
        submission: wgpu::SubmissionIndex,
    ) -> PendingMap {
        let (tx, mapped) = mpsc::sync_channel(1);
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        PendingMap { submission, mapped }
    }

    /// Waits (once, bounded) for the submission of `pending` and then for its mapping's
    /// callback; errors if the mapping failed.
    ///
    /// The callback need not have run when the wait returns. wgpu-core collects the callbacks
    /// of buffers found ready inside a poll or a submit, under the device's locks, and runs
    /// them on that thread after releasing the locks (`Device::maintain`, `Queue::submit`).
    /// With evaluators on other threads sharing the device, their submit or poll can collect
    /// this mapping: the buffer is mapped by the time this wait returns, but the callback runs
    /// a moment later on their thread. So the callback is awaited on its channel, with a
    /// non-blocking poll between looks in case no other thread is left to run it.
    pub fn wait_mapped(&self, pending: PendingMap, what: &str) -> Result<()> {
        self.wait(pending.submission, what)?;
        let deadline = Instant::now() + SUBMIT_TIMEOUT;
        loop {
            match pending.mapped.recv_timeout(CALLBACK_RECHECK) {
                Ok(Ok(())) => return Ok(()),
                Ok(Err(e)) => {
                    return Err(Error::Gpu {
                        reason: format!("{what}: readback: {e}"),
                    });
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Gpu {
                        reason: format!("{what}: readback: the mapping was dropped"),
                    });
                }
                Err(mpsc::RecvTimeoutError::Timeout) if Instant::now() >= deadline => {
                    return Err(Error::Gpu {
                        reason: format!(
                            "{what}: readback: the buffer was not mapped within {} s",
                            SUBMIT_TIMEOUT.as_secs()
                        ),
                    });
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    self.device
                        .poll(wgpu::PollType::Poll)
                        .map_err(|e| Error::Gpu {
                            reason: format!("{what}: {e}"),
                        })?;
                }
            }
        }
    }

    /// Submissions and waits so far.
    pub fn counts(&self) -> GpuCounts {
        GpuCounts {
            submits: self.submits.load(Ordering::Relaxed),
            waits: self.waits.load(Ordering::Relaxed),
        }
    }

    /// Runs `f` inside validation, out-of-memory and internal error scopes and turns any error
    /// captured there, or recorded asynchronously before, into [`Error::Gpu`] naming `what`.
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check_fault(what)?;
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let value = f();
        let errors = [
            pollster::block_on(internal.pop()),
            pollster::block_on(validation.pop()),
            pollster::block_on(oom.pop()),
        ];
        if let Some(e) = errors.into_iter().flatten().next() {
            return Err(Error::Gpu {
                reason: format!("{what}: {e}"),
            });
        }
        self.check_fault(what)?;
        Ok(value)
    }

    /// Waits (bounded) for `submission` to finish; errors on timeout or device loss.
    pub fn wait(&self, submission: wgpu::SubmissionIndex, what: &str) -> Result<()> {
        self.waits.fetch_add(1, Ordering::Relaxed);
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: Some(SUBMIT_TIMEOUT),
            })
            .map_err(|e| Error::Gpu {
                reason: format!("{what}: {e}"),
            })?;
        self.check_fault(what)
    }

    /// Errors if a device loss or an uncaptured error has been recorded.
    pub fn check_fault(&self, what: &str) -> Result<()> {
        match self.fault.lock() {
            Ok(slot) => match slot.as_ref() {
                Some(reason) => Err(Error::Gpu {
                    reason: format!("{what}: {reason}"),
                }),
                None => Ok(()),
            },
            Err(_) => Err(Error::Gpu {
                reason: format!("{what}: error slot poisoned"),
            }),
        }
    }
}

/// Whether an adapter is a software rasteriser on the CPU.
pub fn is_software(info: &wgpu::AdapterInfo) -> bool {
    info.device_type == wgpu::DeviceType::Cpu
}

/// One line describing an adapter.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => "discrete GPU",
        wgpu::DeviceType::IntegratedGpu => "integrated GPU",
        wgpu::DeviceType::VirtualGpu => "virtual GPU",
        wgpu::DeviceType::Cpu => "software, on the CPU",
        wgpu::DeviceType::Other => "unknown device type",
    };
    let driver = if info.driver_info.is_empty() {
        String::new()
    } else {
        format!(", {}", info.driver_info)
    };
    format!("{} ({:?}{driver}, {kind})", info.name, info.backend)
}

/// Errors unless `adapter` runs compute shaders with the bindings and workgroup size the
/// stages use.
fn check_capabilities(adapter: &wgpu::Adapter) -> Result<()> {
    let info = adapter.get_info();
    let name = describe(&info);
    if !adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
    {
        return Err(Error::Gpu {
            reason: format!("adapter {name} cannot run compute shaders"),
        });
    }
    let l = adapter.limits();
    let wg = super::shaders::LANES;
    if l.max_storage_buffers_per_shader_stage < NEEDED_STORAGE_BUFFERS
        || l.max_compute_invocations_per_workgroup < wg
        || l.max_compute_workgroup_size_x < wg
    {
        return Err(Error::Gpu {
            reason: format!(
                "adapter {name} offers {} storage buffers per stage and {} invocations per \
                 workgroup; the shaders need {NEEDED_STORAGE_BUFFERS} and {wg}",
                l.max_storage_buffers_per_shader_stage, l.max_compute_invocations_per_workgroup
            ),
        });
    }
    Ok(())
}

fn record(slot: &Mutex<Option<String>>, reason: String) {
    if let Ok(mut s) = slot.lock()
        && s.is_none()
    {
        *s = Some(reason);
    }
}

fn block_on_result<T, E: std::fmt::Display>(
    f: impl Future<Output = std::result::Result<T, E>>,
    what: &str,
) -> Result<T> {
    pollster::block_on(f).map_err(|e| Error::Gpu {
        reason: format!("{what}: {e}"),
    })
}
