//! `trajswarm plan [SCENARIO…] [--scenarios DIR] [--problem NAME] [--algorithm improved|traditional] [--seed N]
//! [--population N] [--iterations N] [--archive N] [--backend auto|cpu|gpu] [--out DIR]`:
//! runs the MOPSO on a scenario (default: the paper's) or on a benchmark problem, writes
//! `front.json`, `front.csv` and `history.csv` into DIR (default: the scenario's output folder,
//! `./trajswarm-out`) and prints a summary.
//!
//! For a scenario it also draws the pictures of [`crate::report::run_report`] (unless
//! `--no-plots` or `[output] plots = false`): `--compare` adds the other variant, `--seeds N`
//! runs each variant on N seeds, `--report` writes REPORT.md, `--svg` SVG copies.
//!
//! Options given on the command line override the scenario's `[optimizer]` table. Progress:
//! see [`super::progress`] (a bar on a terminal, else a line every 5 s; `--log FILE.jsonl`).
//!
//! SIGINT or SIGTERM ([`super::interrupt`]) ends the run after the current generation: the
//! outputs of the front so far are written, `front.json` marked `"interrupted": true`, and the
//! exit status is 130. `--checkpoint`, `--resume` and `--init` ([`super::checkpointing`]) save,
//! continue and warm-start the main run.
//!
//! Before optimising, the output folder must be creatable and writable, the sizes within their
//! maxima and the memory estimate within the limit ([`super::plan_checks`]). The outputs are
//! written atomically ([`crate::output_dir`]): the data files first (a picture that
//! fails is a warning and loses nothing), `front.json` listing the run's files, and files of
//! the kinds a run writes that this run did not produce are removed. If the output cannot be
//! written the summary is still printed, the error names the path, and the exit status is
//! non-zero.
//!
//! Several scenarios (`plan A.toml B.toml …`, `--scenarios DIR`) are planned together:
//! [`many`].

use std::io::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use serde_json::{Value, json};

use super::checkpointing::{Continuity, ContinuityArgs};
use super::fail;
use super::interrupt::{EXIT_INTERRUPTED, Interrupt};
use super::plan_checks::{check_memory, check_picture_options, parse_gib};
use super::progress::{Progress, RunLog};
use super::summary::summary;
use crate::error::{Error, Result};
use crate::eval::{
    BackendKind, Capped, CpuEvaluator, Dims, Evaluator, ObjectiveCaps, select_backend,
};
use crate::front_file::Front;
use crate::indicators::igd;
use crate::mopso::{MopsoConfig, RunResult, Variant};
use crate::output_dir::{Staging, check_writable, remove_stale};
use crate::planner::{self, Method, Overrides, PlanConfig, Planned, Start};
use crate::problem::Problem;
use crate::problem::dtlz::Dtlz2;
use crate::problem::trajectory::TrajectoryProblem;
use crate::problem::zdt::{Zdt, ZdtKind};
use crate::report::paper::table4_points;
use crate::report::run_report::{
    ReportOptions, ReportRun, Written, is_paper_scenario, is_picture_or_report, write_all,
};
use crate::run_files::{self, Outcome};
use crate::scenario::Scenario;

mod many;

/// Arguments of `trajswarm plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Scenario TOML file; default: the built-in paper scenario. Several files (or
    /// --scenarios) are planned together on the CPU, each into OUT/<scenario name>/, with
    /// OUT/summary.csv; --checkpoint, --resume, --init, --log, --compare, --seeds and
    /// --backend gpu then are refused.
    #[arg(value_name = "SCENARIO")]
    pub(super) scenarios: Vec<PathBuf>,
    /// Plan every *.toml file of DIR together (with any SCENARIO files), as several
    /// SCENARIO files are.
    #[arg(long = "scenarios", value_name = "DIR")]
    pub(super) scenario_dir: Option<PathBuf>,
    /// Run a benchmark problem instead of a scenario: zdt1, zdt2, zdt3, zdt4, zdt6 or dtlz2.
    #[arg(long, conflicts_with_all = ["scenarios", "scenario_dir"])]
    problem: Option<String>,
    /// Improved (the paper's) or traditional MOPSO.
    #[arg(long)]
    algorithm: Option<Variant>,
    /// Seed of the random stream.
    #[arg(long)]
    seed: Option<u64>,
    /// Number of particles.
    #[arg(long)]
    population: Option<usize>,
    /// Number of iterations after the initial swarm.
    #[arg(long)]
    iterations: Option<usize>,
    /// Size of the reported front.
    #[arg(long)]
    archive: Option<usize>,
    /// Total evaluations, swarm plus refinement [default: the scenario's, else 40,000].
    #[arg(long, conflicts_with = "paper")]
    budget: Option<usize>,
    /// Share of the budget the swarm gets before the refinement, in (0, 1] [default: 0.3].
    #[arg(long, conflicts_with = "paper")]
    swarm_share: Option<f64>,
    /// Share of the refinement's evaluations, at its end, that polish the front to be reported
    /// (its members move to raise its hypervolume), in [0, 1] [default: 0.5 up to 8
    /// variables, else 0].
    #[arg(long, conflicts_with = "paper")]
    polish_share: Option<f64>,
    /// Cap of the large archive the front is chosen from [default: 20 × --archive].
    #[arg(long, conflicts_with = "paper")]
    archive_cap: Option<usize>,
    /// The paper's algorithm exactly: the archive capped at --archive by the eq. 53 grid, no
    /// refinement, population × (iterations + 1) evaluations (200 × 201 by default).
    #[arg(long)]
    paper: bool,
    /// Evaluator backend.
    #[arg(long, value_enum, default_value_t = BackendKind::Auto)]
    pub(super) backend: BackendKind,
    /// Output folder [default: the scenario's, ./trajswarm-out].
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Also run the other variant (improved vs traditional) and overlay it in the pictures.
    #[arg(long, conflicts_with = "problem")]
    pub(super) compare: bool,
    /// Runs per variant for the pictures and the report, seeds SEED, SEED+1, …
    #[arg(long, default_value_t = 1, conflicts_with = "problem")]
    pub(super) seeds: u64,
    /// Also write REPORT.md: the paper's tables against ours, variants over seeds, errata.
    #[arg(long, conflicts_with = "problem")]
    report: bool,
    /// Also write every picture as SVG.
    #[arg(long, conflicts_with = "problem")]
    svg: bool,
    /// Write no pictures (overrides the scenario's `[output] plots`; a `--problem` run draws none).
    #[arg(long, conflicts_with_all = ["report", "svg", "compare"])]
    no_plots: bool,
    /// Also write one JSON record per generation to this file (JSON Lines).
    #[arg(long, value_name = "FILE.jsonl")]
    pub(super) log: Option<PathBuf>,
    /// Refuse runs whose memory estimate is above this many GiB [default: 75 % of the
    /// machine's memory].
    #[arg(long, value_name = "GIB", value_parser = parse_gib)]
    max_memory: Option<f64>,
    /// Only trajectories of total time S1 <= this \[s\] count as feasible (overrides the
    /// scenario's `[objectives] max_s1`).
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        conflicts_with = "problem"
    )]
    max_s1: Option<f64>,
    /// Upper bound on S2, the sum of the joints' RMS accelerations [rad/s²].
    #[arg(
        long,
        value_name = "S2",
        allow_negative_numbers = true,
        conflicts_with = "problem"
    )]
    max_s2: Option<f64>,
    /// Upper bound on S3, the sum of the joints' RMS jerks [rad/s³].
    #[arg(
        long,
        value_name = "S3",
        allow_negative_numbers = true,
        conflicts_with = "problem"
    )]
    max_s3: Option<f64>,
    #[command(flatten)]
    pub(super) continuity: ContinuityArgs,
}

/// What a trajectory run draws after its front files ([`crate::report::run_report`]).
pub(super) struct Pictures {
    scenario: Scenario,
    problem: TrajectoryProblem,
    /// Runs besides the main one: (label, seed, result, seconds).
    extra: Vec<(String, u64, RunResult, f64)>,
    opts: ReportOptions,
}

impl Pictures {
    /// Writes the pictures (and REPORT.md) of the main run `outcome` and the extra runs.
    fn write(&self, dir: &Path, outcome: &Outcome) -> Result<Written> {
        let runs: Vec<ReportRun> = std::iter::once(ReportRun {
            variant: &outcome.label,
            seed: outcome.front.seed,
            result: &outcome.result,
            seconds: outcome.front.timing.optimise_s,
        })
        .chain(self.extra.iter().map(|(name, seed, r, t)| ReportRun {
            variant: name,
            seed: *seed,
            result: r,
            seconds: *t,
        }))
        .collect();
        write_all(dir, &self.scenario, &self.problem, &runs, self.opts)
    }
}

/// Runs `trajswarm plan`.
pub fn run(args: &PlanArgs) -> ExitCode {
    let interrupt = match Interrupt::install() {
        Ok(i) => i,
        Err(e) => return fail(&e),
    };
    if args.scenarios.len() > 1 || args.scenario_dir.is_some() {
        return many::run(args, &interrupt);
    }
    let outcome = match &args.problem {
        Some(name) => benchmark(name, args, &interrupt).map(|(o, d)| (o, d, None)),
        None => trajectory(args, &interrupt),
    };
    match outcome {
        Err(e) => fail(&e),
        Ok((outcome, dir, pictures)) => {
            let written = save(&dir, &outcome, pictures.as_ref());
            // a closed stdout (`plan | head`) must not panic: the files are what matters
            let mut stdout = std::io::stdout().lock();
            let _ = write!(stdout, "{}", summary(&outcome));
            match written {
                Ok(paths) => {
                    let names: Vec<String> =
                        paths.iter().map(|p| p.display().to_string()).collect();
                    let _ = writeln!(stdout, "wrote {}", names.join(", "));
                    if interrupt.received() {
                        let _ = stdout.flush();
                        let held = if outcome.front.run.interrupted == Some(true) {
                            "the front so far"
                        } else {
                            "the whole run's front (the signal came after its end)"
                        };
                        eprintln!(
                            "trajswarm: interrupted after {} evaluations; the outputs hold \
                             {held}{}",
                            outcome.result.evaluations,
                            args.continuity
                                .checkpoint()
                                .map_or(String::new(), |c| format!(
                                    "; continue with --resume {}",
                                    c.display()
                                ))
                        );
                        return ExitCode::from(EXIT_INTERRUPTED);
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("trajswarm: the front above was computed but not saved");
                    fail(&e)
                }
            }
        }
    }
}

/// Writes the run's files into `dir` atomically: the data files first, then the pictures (a
/// picture that fails is a warning on stderr), then `front.json` again listing them all; then
/// removes the files of the kinds a run writes that this run did not produce. Returns the
/// paths written.
pub(super) fn save(
    dir: &Path,
    outcome: &Outcome,
    pictures: Option<&Pictures>,
) -> Result<Vec<PathBuf>> {
    let staging = Staging::new(dir)?;
    let mut paths = run_files::write(&staging, outcome, &[])?;
    if let Some(p) = pictures {
        let written = p
            .write(staging.path(), outcome)
            .unwrap_or_else(|e| Written {
                paths: Vec::new(),
                failures: vec![e],
            });
        for e in &written.failures {
            eprintln!("trajswarm: warning: not written: {e}");
        }
        let mut names = Vec::new();
        for path in &written.paths {
            if let Some(name) = path.file_name().and_then(|n| n.to_str()) {
                paths.push(staging.commit(name)?);
                names.push(name.to_string());
            }
        }
        run_files::write(&staging, outcome, &names)?;
    }
    let own_kind = |name: &str| run_files::is_data_file(name) || is_picture_or_report(name);
    remove_stale(dir, own_kind, &paths)?;
    Ok(paths)
}

/// The output folder: `--out`, else `default`; checked to be creatable and writable before
/// anything is computed.
fn output_folder(args: &PlanArgs, default: &Path) -> Result<PathBuf> {
    let dir = args.out.clone().unwrap_or_else(|| default.to_path_buf());
    check_writable(&dir)?;
    Ok(dir)
}

/// The main run's `--init`/`--resume`/`--checkpoint` ([`Continuity::new`] for the run
/// `identity`), and its `--log` file, opened before anything is computed: afresh, or for a
/// resumed run with the records of the generations up to its checkpoint kept
/// ([`RunLog::open`]).
fn continuity_and_log(
    args: &PlanArgs,
    identity: Value,
    config: &PlanConfig,
    evaluator: &mut dyn Evaluator,
    (lower, upper): (&[f64], &[f64]),
) -> Result<(Continuity, Option<RunLog>)> {
    let continuity = Continuity::new(&args.continuity, identity, config, evaluator, lower, upper)?;
    let kept = continuity.resumed_state().map(|s| s.generation());
    let log = args
        .log
        .as_deref()
        .map(|path| RunLog::open(path, kept))
        .transpose()?;
    Ok((continuity, log))
}

/// The command line's settings over the configuration.
fn overrides(args: &PlanArgs) -> Overrides {
    Overrides {
        algorithm: args.algorithm,
        seed: args.seed,
        population: args.population,
        iterations: args.iterations,
        archive: args.archive,
        archive_cap: args.archive_cap,
        budget: args.budget,
        swarm_share: args.swarm_share,
        polish_share: args.polish_share,
        paper: args.paper,
    }
}

/// Runs the search with progress ([`Progress`], in evaluations), stopping after the generation
/// in which `interrupt` is asked for; with `continuity` (the main run) from its start and with
/// its checkpoints. Returns the result and its optimisation time \[s\] (a resumed run's
/// includes the time before its checkpoint).
fn optimise(
    config: &PlanConfig,
    evaluator: &mut dyn Evaluator,
    log: Option<&mut RunLog>,
    interrupt: &Interrupt,
    mut continuity: Option<&mut Continuity>,
) -> Result<(Planned, f64)> {
    let swarm = config.resolved_swarm()?;
    let total = match config.method {
        Method::Paper => swarm.population * (swarm.iterations + 1),
        Method::Refined => config.budget(),
    };
    let done_before = continuity
        .as_deref()
        .and_then(Continuity::resumed_state)
        .map_or(0, |s| s.evaluations());
    let mut progress = Progress::new(&swarm, total, done_before, log);
    let started = Instant::now();
    let before = continuity
        .as_deref()
        .and_then(Continuity::resumed_from)
        .map_or(0.0, |(_, s)| s);
    let start = continuity
        .as_deref_mut()
        .map_or(Start::Fresh(Vec::new()), Continuity::take_start);
    let result = planner::plan_with(config, evaluator, start, |state| {
        let record = state.last_record();
        progress.update(record);
        let stop = interrupt.requested(record.iteration);
        if let Some(c) = continuity.as_deref_mut() {
            c.after_generation(state, stop, before + started.elapsed().as_secs_f64());
        }
        if stop {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    progress.finish()?;
    Ok((result?, before + started.elapsed().as_secs_f64()))
}

/// What a checkpoint records of the problem besides the evaluator's answers: a scenario's
/// via points, bounds, boundary conditions, limits, torque samples, objective caps and robot.
fn scenario_identity(scenario: &Scenario, caps: &ObjectiveCaps) -> Value {
    let (b, l) = (&scenario.boundary, &scenario.limits);
    json!({
        "name": "trajectory",
        "robot": scenario.robot.name,
        "via": scenario.via,
        "dt_bounds": [scenario.dt_bounds.0, scenario.dt_bounds.1],
        "boundary": [b.start_velocity, b.start_acceleration, b.end_velocity, b.end_acceleration],
        "limits": [l.angle_lower, l.angle_upper, l.velocity, l.acceleration, l.jerk, l.torque],
        "torque_samples": scenario.torque_samples,
        "caps": caps.caps(),
    })
}

/// Records in the outcome's settings how the main run started.
fn note_continuity(outcome: &mut Outcome, args: &PlanArgs, continuity: &Continuity) {
    let s = &mut outcome.front.run;
    s.resumed_from = continuity
        .resumed_from()
        .map(|(p, _)| p.display().to_string());
    s.initial_front = args.continuity.init().map(|p| p.display().to_string());
}

/// A scenario ready to plan: its problem, its run's configuration with the command line's
/// overrides, its objective caps, and whether its pictures are drawn.
pub(super) struct Prepared {
    pub(super) scenario: Scenario,
    pub(super) problem: TrajectoryProblem,
    pub(super) config: PlanConfig,
    pub(super) caps: ObjectiveCaps,
    pub(super) drawing: bool,
}

impl Prepared {
    /// `scenario` with the command line's settings, checked before anything is computed: the
    /// options, the sizes against their maxima, the memory estimate against the limit.
    pub(super) fn new(scenario: Scenario, args: &PlanArgs) -> Result<Self> {
        let problem = scenario.problem()?;
        let config = scenario.plan_config(&problem, &overrides(args))?;
        let drawing = !args.no_plots && (scenario.output.plots || args.report || args.svg);
        let why_not = if args.no_plots {
            "--no-plots is given"
        } else {
            "the scenario sets [output] plots = false (add --report or --svg)"
        };
        check_picture_options(args.compare, args.seeds, drawing, why_not)?;
        check_checkpoint_options(args, drawing)?;
        let caps = caps(&scenario, args)?;
        let dims = Dims {
            n_vars: problem.n_vars(),
            n_objectives: problem.n_objectives(),
            n_constraints: problem.n_constraints() + caps.caps().iter().flatten().count(),
        };
        check_memory(&config.swarm, dims, args.max_memory)?;
        Ok(Self {
            scenario,
            problem,
            config,
            caps,
            drawing,
        })
    }

    /// The outcome of `planned`, this scenario's run, which took `seconds` \[s\] on the
    /// backend `backend_choice` says: its front evaluated in float64 ([`Front::of_trajectory`]),
    /// the scenario named, the paper's Table 4 points for the paper scenario.
    pub(super) fn outcome(
        &self,
        mut planned: Planned,
        seconds: f64,
        backend_choice: String,
    ) -> Result<Outcome> {
        let front = Front::of_trajectory(&self.config, &mut planned, &self.problem, &self.caps)?;
        let names = vec!["S1".into(), "S2".into(), "S3".into()];
        let mut outcome = planned_outcome(names, front, &self.config, planned, seconds);
        outcome.decision_prefix = "dt_";
        outcome.front.run.scenario = Some(self.scenario.name.clone());
        if is_paper_scenario(&self.scenario) {
            outcome.reference_points = table4_points();
        }
        outcome.front.run.backend_choice = Some(backend_choice);
        Ok(outcome)
    }

    /// The pictures of this scenario's run, with the `extra` runs beside it.
    pub(super) fn pictures(
        self,
        extra: Vec<(String, u64, RunResult, f64)>,
        args: &PlanArgs,
    ) -> Pictures {
        Pictures {
            scenario: self.scenario,
            problem: self.problem,
            extra,
            opts: ReportOptions {
                svg: args.svg,
                report: args.report,
            },
        }
    }
}

fn trajectory(
    args: &PlanArgs,
    interrupt: &Interrupt,
) -> Result<(Outcome, PathBuf, Option<Pictures>)> {
    let scenario = Scenario::load(args.scenarios.first().map(PathBuf::as_path))?;
    let prepared = Prepared::new(scenario, args)?;
    let (problem, config, caps) = (&prepared.problem, &prepared.config, &prepared.caps);
    let dir = output_folder(args, &prepared.scenario.output.dir)?;
    let mut selected = select_backend(args.backend, problem)?;
    let mut evaluator = Capped::new(selected.evaluator.as_mut(), caps.clone())?;
    let (lower, upper) = (problem.lower_bounds(), problem.upper_bounds());
    let (mut continuity, mut log) = continuity_and_log(
        args,
        scenario_identity(&prepared.scenario, caps),
        config,
        &mut evaluator,
        (lower, upper),
    )?;
    let (planned, seconds) = optimise(
        config,
        &mut evaluator,
        log.as_mut(),
        interrupt,
        Some(&mut continuity),
    )?;
    let mut outcome = prepared.outcome(planned, seconds, selected.reason.clone())?;
    note_continuity(&mut outcome, args, &continuity);
    if !prepared.drawing {
        return Ok((outcome, dir, None));
    }
    // The other runs of the pictures and the report, each on `--seeds` seeds: the main one's
    // method and variant; with --compare also the paper's improved and traditional MOPSO (for a
    // paper run: the other variant).
    let seeds: Vec<u64> = (0..args.seeds)
        .map(|k| config.swarm.seed.wrapping_add(k))
        .collect();
    let main = (run_label(config), config.swarm.seed);
    let mut runs = vec![config.clone()];
    if args.compare {
        for variant in [Variant::Improved, Variant::Traditional] {
            let mut paper = PlanConfig::paper(MopsoConfig {
                algorithm: variant,
                archive_cap: None,
                ..config.swarm.clone()
            });
            paper.iterations = None;
            if paper != *config {
                runs.push(paper);
            }
        }
    }
    // an interrupt skips the runs not done yet, and drops the one it stopped
    let mut extra = Vec::new();
    for run in &runs {
        for &seed in &seeds {
            let mut cfg = run.clone();
            cfg.swarm.seed = seed;
            let label = run_label(&cfg);
            if (label.clone(), seed) != main && !interrupt.received() {
                let (planned, seconds) =
                    optimise(&cfg, &mut evaluator, log.as_mut(), interrupt, None)?;
                if !planned.interrupted {
                    extra.push((label, seed, planned.result, seconds));
                }
            }
        }
    }
    drop(evaluator);
    drop(selected); // its evaluator borrows the problem, which moves into the pictures
    Ok((outcome, dir, Some(prepared.pictures(extra, args))))
}

/// `--checkpoint` and `--resume` save and continue one run: not with `--compare` or
/// `--seeds` (the pictures' other runs), which would go unsaved.
fn check_checkpoint_options(args: &PlanArgs, drawing: bool) -> Result<()> {
    let others = drawing && (args.compare || args.seeds > 1);
    if args.continuity.uses_checkpoints() && others {
        return Err(Error::invalid(
            "--checkpoint/--resume",
            "save and continue one run, not the other runs of --compare or --seeds; run those \
             without a checkpoint",
        ));
    }
    Ok(())
}

/// The name of a run in the pictures and the report: the variant, and ", refined" for the
/// refined method.
fn run_label(config: &PlanConfig) -> String {
    match config.method {
        Method::Paper => config.swarm.algorithm.to_string(),
        Method::Refined => format!("{}, refined", config.swarm.algorithm),
    }
}

/// The outcome of `planned`, a run of `config` whose front is `front`, labelled by its method.
fn planned_outcome(
    objective_names: Vec<String>,
    front: Front,
    config: &PlanConfig,
    planned: Planned,
    seconds: f64,
) -> Outcome {
    let mut outcome = Outcome::new(objective_names, front, planned.result, seconds);
    outcome.label = run_label(config);
    outcome
}

/// The scenario's objective caps with the command line's `--max-s1` … over them.
fn caps(scenario: &Scenario, args: &PlanArgs) -> Result<ObjectiveCaps> {
    let caps = [args.max_s1, args.max_s2, args.max_s3]
        .iter()
        .zip(scenario.caps.caps())
        .map(|(cli, file)| cli.or(*file))
        .collect();
    ObjectiveCaps::new(caps, &["--max-s1", "--max-s2", "--max-s3"])
}

fn benchmark(name: &str, args: &PlanArgs, interrupt: &Interrupt) -> Result<(Outcome, PathBuf)> {
    let zdt = |kind| Zdt::new(kind);
    match name {
        "zdt1" => run_benchmark(
            &zdt(ZdtKind::Zdt1),
            zdt(ZdtKind::Zdt1).true_front(1000),
            args,
            interrupt,
        ),
        "zdt2" => run_benchmark(
            &zdt(ZdtKind::Zdt2),
            zdt(ZdtKind::Zdt2).true_front(1000),
            args,
            interrupt,
        ),
        "zdt3" => run_benchmark(
            &zdt(ZdtKind::Zdt3),
            zdt(ZdtKind::Zdt3).true_front(1000),
            args,
            interrupt,
        ),
        "zdt4" => run_benchmark(
            &zdt(ZdtKind::Zdt4),
            zdt(ZdtKind::Zdt4).true_front(1000),
            args,
            interrupt,
        ),
        "zdt6" => run_benchmark(
            &zdt(ZdtKind::Zdt6),
            zdt(ZdtKind::Zdt6).true_front(1000),
            args,
            interrupt,
        ),
        "dtlz2" => {
            let p = Dtlz2::three();
            let truth = p.true_front(44);
            run_benchmark(&p, truth, args, interrupt)
        }
        _ => Err(Error::invalid(
            "--problem",
            format!("{name:?} (expected zdt1, zdt2, zdt3, zdt4, zdt6 or dtlz2)"),
        )),
    }
}

fn run_benchmark<P: Problem>(
    problem: &P,
    truth: Vec<f64>,
    args: &PlanArgs,
    interrupt: &Interrupt,
) -> Result<(Outcome, PathBuf)> {
    let config = PlanConfig::default().overridden(&overrides(args))?;
    check_checkpoint_options(args, false)?;
    let dims = Dims {
        n_vars: problem.n_vars(),
        n_objectives: problem.n_objectives(),
        n_constraints: problem.n_constraints(),
    };
    check_memory(&config.swarm, dims, args.max_memory)?;
    if args.backend == BackendKind::Gpu {
        return Err(Error::invalid(
            "--backend",
            format!(
                "gpu evaluates trajectory problems only, not {}",
                problem.name()
            ),
        ));
    }
    let dir = output_folder(args, Path::new("trajswarm-out"))?;
    let mut evaluator = CpuEvaluator::new(problem);
    let (lower, upper) = (problem.lower_bounds(), problem.upper_bounds());
    let identity = json!({ "name": problem.name() });
    let (mut continuity, mut log) =
        continuity_and_log(args, identity, &config, &mut evaluator, (lower, upper))?;
    let (planned, seconds) = optimise(
        &config,
        &mut evaluator,
        log.as_mut(),
        interrupt,
        Some(&mut continuity),
    )?;
    let k = problem.n_objectives();
    let names = (1..=k).map(|i| format!("f{i}")).collect();
    let front = Front::of_run(problem.name(), &config, &planned);
    let mut outcome = planned_outcome(names, front, &config, planned, seconds);
    note_continuity(&mut outcome, args, &continuity);
    let f: Vec<f64> = outcome
        .result
        .front
        .iter()
        .flat_map(|s| s.objectives.iter().copied())
        .collect();
    outcome.front.run.igd = Some(igd(&f, &truth, k)?);
    outcome.front.run.true_front_points = Some(truth.len() / k);
    Ok((outcome, dir))
}
