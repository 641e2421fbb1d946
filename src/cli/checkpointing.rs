//! Where the main run of `trajswarm plan` starts, and what it saves on the way: `--init
//! FRONT.json` (a warm start, [`super::warm_start`]), `--resume FILE` (a checkpoint, checked to be
//! of this run) and `--checkpoint FILE` (written every `--checkpoint-every` generations and when
//! the run is interrupted; [`crate::checkpoint`]).
//!
//! A checkpoint records the run's identity: the problem (a scenario's via points, bounds,
//! boundary conditions, limits, torque samples, objective caps and robot name), every setting of
//! the configuration ([`crate::planner::PlanConfig::identity`]) and a hash of the evaluator's
//! answers at the box's corners and centre (another robot model, backend or program version
//! answers differently). `--resume` refuses a checkpoint whose identity differs, naming the
//! first difference.

use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::{Value, json};

use super::warm_start::initial_positions;
use crate::checkpoint::{self, Checkpoint, check_identity};
use crate::error::{Error, Result};
use crate::eval::{Evaluations, Evaluator};
use crate::output_dir::check_writable;
use crate::planner::{PlanConfig, PlanSnapshot, PlanState, Start};

/// The options of `plan` that start, save and continue a run.
#[derive(Args, Clone, Debug, Default)]
pub struct ContinuityArgs {
    /// Save the run's state to FILE (atomically) every --checkpoint-every generations and when
    /// it is interrupted, for --resume.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Generations (swarm iterations and refinement rounds) between two checkpoints
    /// [default: 10].
    #[arg(long, value_name = "N", requires = "checkpoint")]
    checkpoint_every: Option<NonZeroUsize>,
    /// Continue the run saved in FILE by --checkpoint; give the scenario and options of the
    /// run that wrote it. The result is bit-identical to that of the run never stopped.
    #[arg(long, value_name = "FILE", conflicts_with = "init")]
    resume: Option<PathBuf>,
    /// Start the swarm from the members of an earlier front.json (their dt, clamped into the
    /// bounds; feasible ones first), the other particles random: re-planning after a via point
    /// moved a little.
    #[arg(long, value_name = "FRONT.json")]
    init: Option<PathBuf>,
}

/// The identity's key of the evaluator's answers (named for what differs when they do).
const ANSWERS_KEY: &str = "evaluator answers (robot model, backend, program version)";

/// Generations between two checkpoints unless `--checkpoint-every` says otherwise.
pub const DEFAULT_CHECKPOINT_EVERY: usize = 10;

impl ContinuityArgs {
    /// Whether a checkpoint is written or read (runs that cannot be saved as one refuse them).
    pub fn uses_checkpoints(&self) -> bool {
        self.checkpoint.is_some() || self.resume.is_some()
    }

    /// The `--checkpoint` file.
    pub fn checkpoint(&self) -> Option<&Path> {
        self.checkpoint.as_deref()
    }

    /// The `--init` front file.
    pub fn init(&self) -> Option<&Path> {
        self.init.as_deref()
    }
}

/// Where the checkpoints go.
struct Target {
    path: PathBuf,
    every: usize,
    identity: Value,
    /// Whether writing one has failed (warned once).
    warned: bool,
}

/// The main run's start and checkpoints, read and checked before anything is optimised.
pub struct Continuity {
    start: Option<Start>,
    resumed_from: Option<(PathBuf, f64)>,
    target: Option<Target>,
}

impl Continuity {
    /// Reads `--init` (positions for a swarm of `config`'s population over `[lower, upper]`)
    /// or `--resume` (a checkpoint of this run: `problem` with `config` on `evaluator`), and
    /// checks that the `--checkpoint` file can be written.
    pub fn new(
        args: &ContinuityArgs,
        problem: Value,
        config: &PlanConfig,
        evaluator: &mut dyn Evaluator,
        lower: &[f64],
        upper: &[f64],
    ) -> Result<Self> {
        let identity = if args.uses_checkpoints() {
            Some(json!({
                "problem": problem,
                "plan": config.identity(),
                ANSWERS_KEY: answers_hash(evaluator, lower, upper)?,
            }))
        } else {
            None
        };
        let mut continuity = Self {
            start: None,
            resumed_from: None,
            target: None,
        };
        if let (Some(path), Some(now)) = (&args.resume, &identity) {
            let saved = checkpoint::read(path)?;
            check_identity(path, &saved.identity, now)?;
            continuity.resumed_from = Some((path.clone(), saved.elapsed_s));
            continuity.start = Some(Start::Resume(Box::new(saved.state)));
        }
        if let Some(path) = &args.init {
            let positions = initial_positions(path, lower, upper, config.swarm.population)?;
            continuity.start = Some(Start::Fresh(positions));
        }
        if let (Some(path), Some(identity)) = (&args.checkpoint, identity) {
            check_checkpoint_path(path)?;
            continuity.target = Some(Target {
                path: path.clone(),
                every: args
                    .checkpoint_every
                    .map_or(DEFAULT_CHECKPOINT_EVERY, NonZeroUsize::get),
                identity,
                warned: false,
            });
        }
        Ok(continuity)
    }

    /// The checkpoint's state when the run resumes (until [`Continuity::take_start`]).
    pub fn resumed_state(&self) -> Option<&PlanSnapshot> {
        match &self.start {
            Some(Start::Resume(snap)) => Some(snap),
            _ => None,
        }
    }

    /// How the run starts (taken once: later calls start a fresh random swarm).
    pub fn take_start(&mut self) -> Start {
        self.start.take().unwrap_or(Start::Fresh(Vec::new()))
    }

    /// The checkpoint resumed from and its optimisation time \[s\].
    pub fn resumed_from(&self) -> Option<(&Path, f64)> {
        self.resumed_from.as_ref().map(|(p, s)| (p.as_path(), *s))
    }

    /// After a generation: writes the checkpoint when it is due (every `--checkpoint-every`
    /// generations, and when the run stops here), with the optimisation time `elapsed_s` so
    /// far. A failed write is a warning (once); the run goes on.
    pub fn after_generation(&mut self, state: &PlanState, stopping: bool, elapsed_s: f64) {
        let Some(t) = &mut self.target else {
            return;
        };
        if !(stopping || state.swarm().iteration() % t.every == 0) {
            return;
        }
        let c = Checkpoint {
            identity: t.identity.clone(),
            elapsed_s,
            state: state.snapshot(),
        };
        if let Err(e) = checkpoint::write(&t.path, &c) {
            if !t.warned {
                eprintln!("trajswarm: warning: checkpoint not written ({e}); the run goes on");
                t.warned = true;
            }
        }
    }
}

/// The checkpoint's folder must be writable and the path not a folder, before the run starts.
fn check_checkpoint_path(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::other("--checkpoint names a folder, not a file"),
        ));
    }
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_writable(folder)
}

/// A hash of the evaluator's objectives and constraints at the box's lower corner, upper
/// corner and centre (bit patterns, FNV-1a), in hex.
fn answers_hash(evaluator: &mut dyn Evaluator, lower: &[f64], upper: &[f64]) -> Result<String> {
    let centre = lower.iter().zip(upper).map(|(l, u)| 0.5 * (l + u));
    let x: Vec<f64> = lower.iter().chain(upper).copied().chain(centre).collect();
    let mut out = Evaluations::default();
    evaluator.evaluate(&x, &mut out)?;
    let bytes: Vec<u8> = out
        .objectives
        .iter()
        .chain(&out.constraints)
        .flat_map(|v| v.to_bits().to_le_bytes())
        .collect();
    Ok(format!("{:016x}", checkpoint::fnv1a64(&[&bytes])))
}
