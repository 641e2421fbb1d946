//! Everything `trajswarm plan` writes for a person to look at, from its runs: the pictures
//! ([`write_all`]) and the reproduction report `REPORT.md` ([`report_markdown`]).
//!
//! Pictures: `front.png` (the fronts of all variants overlaid, the paper's Table 4 points
//! marked on the paper scenario), `convergence.png` (hypervolume per run), for the knee of the
//! first run `joints_knee.png`, `torques_knee.png`, `arm_knee.png` and `arm_knee.gif`, and
//! `joint2_compare.png` (paper Fig. 7: E before and C after optimisation against our knee on the
//! paper scenario; the fastest solution against the knee elsewhere). SVG copies with `svg`.
//!
//! Comparing variants and seeds: each run's own hypervolume history uses its own reference
//! point, so the report recomputes the final hypervolume of every run on a common scale: the
//! objectives normalised by the ideal and nadir point of all runs' feasible fronts together,
//! reference point `(1.1, 1.1, 1.1)`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::indicators::hypervolume;
use crate::mopso::{RunResult, Solution};
use crate::pareto::decision::{Method, select};
use crate::problem::trajectory::{CATEGORIES, TrajectoryProblem};
use crate::report::figures::{
    extensions, write_convergence, write_front, write_joint_comparison, write_solution_figures,
};
use crate::report::joint_labels::joint_label;
use crate::report::paper::{ERRATA, REACHABLE, TABLE4, TABLE5, TIMES_C, TIMES_E};
use crate::report::plot::{FrontMark, FrontSeries, HvCurve};
use crate::scenario::Scenario;

/// One optimiser run of a planning command.
#[derive(Clone, Copy, Debug)]
pub struct ReportRun<'a> {
    /// Variant name, e.g. `"improved"` or `"traditional"`.
    pub variant: &'a str,
    /// The run's seed.
    pub seed: u64,
    /// What the run found.
    pub result: &'a RunResult,
    /// Wall-clock time of the run \[s\].
    pub seconds: f64,
}

/// What [`write_all`] writes besides the PNG pictures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReportOptions {
    /// Also write every picture as SVG.
    pub svg: bool,
    /// Also write `REPORT.md`.
    pub report: bool,
}

/// Whether `scenario` is the paper's (same robot, via points and limits), so that the paper's
/// points can be marked and compared.
pub fn is_paper_scenario(scenario: &Scenario) -> bool {
    let paper = Scenario::paper();
    scenario.robot == paper.robot && scenario.via == paper.via && scenario.limits == paper.limits
}

/// The front members a report chooses from: the feasible ones (all, if none is).
fn usable(result: &RunResult) -> Vec<&Solution> {
    let feasible: Vec<&Solution> = result.front.iter().filter(|s| s.feasible()).collect();
    if feasible.is_empty() {
        result.front.iter().collect()
    } else {
        feasible
    }
}

/// The knee of a run's front ([`Method::Knee`]).
pub fn knee(result: &RunResult) -> Result<&Solution> {
    let pool = usable(result);
    let rows: Vec<&[f64]> = pool.iter().map(|s| s.objectives.as_slice()).collect();
    Ok(pool[select(&rows, &Method::Knee)?.index])
}

/// What [`write_all`] wrote, and what failed.
#[derive(Debug, Default)]
pub struct Written {
    /// The files written.
    pub paths: Vec<PathBuf>,
    /// One error per picture (or the report) that could not be written; the others were.
    pub failures: Vec<Error>,
}

impl Written {
    /// Keeps the paths of `step`, or records its error.
    fn add(&mut self, step: Result<Vec<PathBuf>>) {
        match step {
            Ok(paths) => self.paths.extend(paths),
            Err(e) => self.failures.push(e),
        }
    }
}

/// Whether `name` is the name of a file that [`write_all`] writes (any picture, in any of its
/// formats, and `REPORT.md`): the files a run replaces or removes.
pub fn is_picture_or_report(name: &str) -> bool {
    if name == "REPORT.md" {
        return true;
    }
    let Some((stem, ext)) = name.rsplit_once('.') else {
        return false;
    };
    let joint_compare = stem
        .strip_prefix("joint")
        .and_then(|s| s.strip_suffix("_compare"))
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()));
    let stems = [
        "front",
        "convergence",
        "joints_knee",
        "torques_knee",
        "arm_knee",
    ];
    (stems.contains(&stem) || joint_compare) && ["png", "svg", "gif"].contains(&ext)
}

/// Writes all pictures (and `REPORT.md` with `opts.report`) of `runs` into `dir` (created if
/// missing); the first run is the primary one. A picture that fails does not stop the others:
/// its error is in [`Written::failures`]. Errors only when there is nothing to draw.
pub fn write_all(
    dir: &Path,
    scenario: &Scenario,
    problem: &TrajectoryProblem,
    runs: &[ReportRun],
    opts: ReportOptions,
) -> Result<Written> {
    let primary = runs
        .first()
        .ok_or_else(|| Error::invalid("runs", "nothing to report: no run"))?;
    if primary.result.front.is_empty() {
        return Err(Error::invalid("runs", "the first run's front is empty"));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let exts = extensions(opts.svg);
    let paper = is_paper_scenario(scenario);
    let mut written = Written::default();

    // One front per variant (its first run), overlaid.
    let mut series: Vec<FrontSeries> = Vec::new();
    for run in runs {
        let label = format!("{} MOPSO (seed {})", run.variant, run.seed);
        if series
            .iter()
            .any(|s| s.label.starts_with(&format!("{} ", run.variant)))
        {
            continue;
        }
        let points = usable(run.result)
            .iter()
            .filter_map(|s| <[f64; 3]>::try_from(s.objectives.as_slice()).ok())
            .collect();
        series.push(FrontSeries { label, points });
    }
    let marks = if paper {
        TABLE4
            .iter()
            .map(|(l, p)| FrontMark {
                label: l.to_string(),
                point: *p,
            })
            .collect()
    } else {
        Vec::new()
    };
    let title = format!("Pareto front, scenario \"{}\"", scenario.name);
    written.add(write_front(dir, &title, series, marks, exts));

    let curves: Vec<HvCurve> = runs
        .iter()
        .map(|r| HvCurve {
            label: format!("{} MOPSO", r.variant),
            points: r
                .result
                .history
                .iter()
                .filter_map(|h| h.hypervolume.map(|v| (h.evaluations as f64, v)))
                .collect(),
        })
        .collect();
    let same_ref = runs
        .iter()
        .all(|r| r.result.hv_reference == primary.result.hv_reference);
    let y_label = if same_ref {
        format!(
            "hypervolume, reference {}",
            fmt_vec(&primary.result.hv_reference, 3)
        )
    } else {
        "hypervolume (each run's own reference)".to_string()
    };
    written.add(write_convergence(dir, curves, &y_label, exts));

    let chosen = knee(primary.result)?;
    let knee_times = problem.times_from_dt(&chosen.x)?;
    let limits_source = paper.then_some("Table 2");
    written.add(write_solution_figures(
        dir,
        problem,
        "knee",
        &knee_times,
        limits_source,
        exts,
    ));

    let pair = if paper {
        vec![
            ("E (paper, before)".to_string(), TIMES_E.to_vec()),
            ("C (paper, after)".to_string(), TIMES_C.to_vec()),
            ("knee (ours)".to_string(), knee_times.clone()),
        ]
    } else {
        let fastest = usable(primary.result)[0];
        vec![
            ("fastest".to_string(), problem.times_from_dt(&fastest.x)?),
            ("knee".to_string(), knee_times.clone()),
        ]
    };
    written.add(write_joint_comparison(
        dir,
        problem,
        compared_joint(problem),
        &pair,
        exts,
    ));

    if opts.report {
        let path = dir.join("REPORT.md");
        written.add(report_markdown(scenario, problem, runs).and_then(|text| {
            std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
            Ok(vec![path])
        }));
    }
    Ok(written)
}

/// The joint (0-based) of the comparison picture: the second (paper Fig. 7), the first of a
/// one-joint robot.
fn compared_joint(problem: &TrajectoryProblem) -> usize {
    usize::from(problem.n_joints() > 1)
}

/// `[a, b, c]` with `digits` decimals.
fn fmt_vec(v: &[f64], digits: usize) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.digits$}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Relative difference `(ours - paper) / paper` in percent, signed.
fn pct(ours: f64, paper: f64) -> String {
    format!("{:+.2} %", 100.0 * (ours - paper) / paper)
}

/// Whether `a` Pareto-dominates `b` (all objectives minimised).
fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// The final hypervolume of each run on the common normalised scale (module documentation).
fn common_hypervolumes(runs: &[ReportRun]) -> Result<Vec<f64>> {
    let fronts: Vec<Vec<&Solution>> = runs.iter().map(|r| usable(r.result)).collect();
    let k = 3;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for s in fronts.iter().flatten() {
        for i in 0..k.min(s.objectives.len()) {
            lo[i] = lo[i].min(s.objectives[i]);
            hi[i] = hi[i].max(s.objectives[i]);
        }
    }
    fronts
        .iter()
        .map(|front| {
            let flat: Vec<f64> = front
                .iter()
                .flat_map(|s| {
                    (0..k).map(move |i| {
                        let span = hi[i] - lo[i];
                        if span > 0.0 {
                            (s.objectives[i] - lo[i]) / span
                        } else {
                            0.0
                        }
                    })
                })
                .collect();
            hypervolume(&flat, &[1.1; 3])
        })
        .collect()
}

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

/// The reproduction report (Markdown): run settings, the paper's Tables 4 and 5 against ours,
/// improved vs traditional, where our front dominates the paper's points, the errata, pictures.
pub fn report_markdown(
    scenario: &Scenario,
    problem: &TrajectoryProblem,
    runs: &[ReportRun],
) -> Result<String> {
    let primary = runs
        .first()
        .ok_or_else(|| Error::invalid("runs", "nothing to report: no run"))?;
    let paper = is_paper_scenario(scenario);
    let front = usable(primary.result);
    let mut md = String::new();
    let w = &mut md;
    let _ = writeln!(
        w,
        "# trajswarm reproduction report: scenario \"{}\"\n",
        scenario.name
    );
    let _ = writeln!(w, "{}\n", scenario.description);
    let _ = writeln!(
        w,
        "| run | variant | seed | evaluations | time [s] | front size | feasible | backend |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|");
    for (i, r) in runs.iter().enumerate() {
        let feasible = r.result.front.iter().filter(|s| s.feasible()).count();
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {:.2} | {} | {} | {} |",
            i + 1,
            r.variant,
            r.seed,
            r.result.evaluations,
            r.seconds,
            r.result.front.len(),
            feasible,
            r.result.backend
        );
    }
    let chosen = knee(primary.result)?;
    let _ = writeln!(
        w,
        "\nThe first run's knee (farthest from the extreme points' plane, normalised objectives): \
         T = {:.4} s, S2 = {:.4} rad/s², S3 = {:.4} rad/s³, via times {}.\n",
        chosen.objectives[0],
        chosen.objectives[1],
        chosen.objectives[2],
        fmt_vec(&problem.times_from_dt(&chosen.x)?, 4)
    );

    if paper {
        let _ = writeln!(w, "## Table 5: the paper's C and E, re-evaluated\n");
        let _ = writeln!(
            w,
            "Same via times as the paper; our objectives from the corrected equations (see the errata).\n"
        );
        let _ = writeln!(w, "| solution | objective | paper | ours | difference |");
        let _ = writeln!(w, "|---|---|---|---|---|");
        let mut feasibility = Vec::new();
        for ((name, p), times) in TABLE5.iter().zip([TIMES_C, TIMES_E]) {
            let d = problem.evaluate_times(&times)?;
            let ours = d.objectives.as_array();
            for (k, label) in ["S1 [s]", "S2 [rad/s²]", "S3 [rad/s³]"].iter().enumerate() {
                let _ = writeln!(
                    w,
                    "| {name} | {label} | {:.4} | {:.5} | {} |",
                    p[k],
                    ours[k],
                    pct(ours[k], p[k])
                );
            }
            let (c, j, r) = (0..CATEGORIES.len())
                .flat_map(|c| d.ratios[c].iter().enumerate().map(move |(j, r)| (c, j, *r)))
                .fold(
                    (0, 0, f64::NEG_INFINITY),
                    |a, b| if b.2 > a.2 { b } else { a },
                );
            feasibility.push(format!(
                "{name} is {} under Table 2; its tightest constraint is the joint-{} {} (ratio {r:.4}).",
                if d.feasible { "feasible" } else { "**infeasible**" },
                j + 1,
                CATEGORIES[c]
            ));
        }
        let _ = writeln!(w, "\n{}\n", feasibility.join(" "));

        let _ = writeln!(
            w,
            "## Table 4: the paper's front points against our front\n"
        );
        let _ = writeln!(
            w,
            "For each of the paper's points, our front member with the nearest travel time S1, and \
             how many of our members dominate the paper's point.\n"
        );
        let _ = writeln!(
            w,
            "| point | paper S1 / S2 / S3 | ours S1 / S2 / S3 | difference S1 / S2 / S3 | ours dominating it |"
        );
        let _ = writeln!(w, "|---|---|---|---|---|");
        let (lo, hi) = problem_time_range(problem);
        for (name, p) in TABLE4 {
            let near = front.iter().min_by(|a, b| {
                (a.objectives[0] - p[0])
                    .abs()
                    .total_cmp(&(b.objectives[0] - p[0]).abs())
            });
            let count = front
                .iter()
                .filter(|s| dominates(&s.objectives, &p))
                .count();
            let (ours, diff) = match near {
                Some(s) => (
                    format!(
                        "{:.4} / {:.4} / {:.4}",
                        s.objectives[0], s.objectives[1], s.objectives[2]
                    ),
                    format!(
                        "{} / {} / {}",
                        pct(s.objectives[0], p[0]),
                        pct(s.objectives[1], p[1]),
                        pct(s.objectives[2], p[2])
                    ),
                ),
                None => ("-".into(), "-".into()),
            };
            let note = if p[0] > hi || p[0] < lo {
                format!(" (outside T ∈ [{lo:.2}, {hi:.2}] s)")
            } else {
                String::new()
            };
            let _ = writeln!(
                w,
                "| {name}{note} | {:.4} / {:.4} / {:.4} | {ours} | {diff} | {count} |",
                p[0], p[1], p[2]
            );
        }
        let _ = writeln!(w, "\n### Where our front dominates the paper's B and C\n");
        // The paper's published B and C, and C's time series as we evaluate it (our S2 and S3
        // run 0.65 % and 1.8 % above the paper's for the same trajectory, see Table 5 above).
        let c_ours = problem.evaluate_times(&TIMES_C)?.objectives.as_array();
        let targets: Vec<(String, [f64; 3])> = TABLE4
            .iter()
            .filter(|(n, _)| *n == "B" || *n == "C")
            .map(|(n, p)| (n.to_string(), *p))
            .chain([("C re-evaluated by us".to_string(), c_ours)])
            .collect();
        for (name, p) in &targets {
            let dom: Vec<&&Solution> = front
                .iter()
                .filter(|s| dominates(&s.objectives, p))
                .collect();
            match dom
                .iter()
                .min_by(|a, b| a.objectives[2].total_cmp(&b.objectives[2]))
            {
                Some(best) => {
                    let _ = writeln!(
                        w,
                        "* {name} ({:.4} s, {:.4}, {:.4}): dominated by {} of our {} members; the one \
                         with the least jerk has T = {:.4} s, S2 = {:.4}, S3 = {:.4} ({} jerk).",
                        p[0],
                        p[1],
                        p[2],
                        dom.len(),
                        front.len(),
                        best.objectives[0],
                        best.objectives[1],
                        best.objectives[2],
                        pct(best.objectives[2], p[2])
                    );
                }
                None => {
                    // The nearest miss: the least jerk among members at least as fast and as
                    // smooth in acceleration as the paper's point.
                    let within = front
                        .iter()
                        .filter(|s| s.objectives[0] <= p[0] && s.objectives[1] <= p[1])
                        .min_by(|a, b| a.objectives[2].total_cmp(&b.objectives[2]));
                    let miss = match within {
                        Some(s) => format!(
                            "; the least jerk among our members with S1 ≤ {:.4} s and S2 ≤ {:.4} is \
                             S3 = {:.4} ({}), at T = {:.4} s, S2 = {:.4}",
                            p[0],
                            p[1],
                            s.objectives[2],
                            pct(s.objectives[2], p[2]),
                            s.objectives[0],
                            s.objectives[1]
                        ),
                        None => format!(
                            "; none of our members has both S1 ≤ {:.4} s and S2 ≤ {:.4}",
                            p[0], p[1]
                        ),
                    };
                    let _ = writeln!(
                        w,
                        "* {name} ({:.4} s, {:.4}, {:.4}): no member of our front dominates it{miss}.",
                        p[0], p[1], p[2]
                    );
                }
            }
        }
        let [(_, b), (_, c)] = REACHABLE;
        let _ = writeln!(
            w,
            "\n(The reference implementation shows that at the same T and S2, S3 ≈ {} (B) and \
             ≈ {} (C) are reachable with all constraints met; `plan --max-s1 T --max-s2 S2` \
             searches there.)\n",
            b[2], c[2]
        );
    }

    let variants: Vec<&str> = runs.iter().fold(Vec::new(), |mut v, r| {
        if !v.contains(&r.variant) {
            v.push(r.variant);
        }
        v
    });
    let hv = common_hypervolumes(runs)?;
    let _ = writeln!(w, "## Variants over seeds\n");
    let _ = writeln!(
        w,
        "Final hypervolume of each run's feasible front on a common scale (objectives normalised by \
         the ideal and nadir point of all runs together, reference point (1.1, 1.1, 1.1); larger is \
         better).\n"
    );
    let _ = writeln!(
        w,
        "| variant | runs | seeds | hypervolume mean ± sd | fastest T [s] (best) | time [s] (mean) |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|");
    for v in &variants {
        let idx: Vec<usize> = (0..runs.len()).filter(|&i| runs[i].variant == *v).collect();
        let vals: Vec<f64> = idx.iter().map(|&i| hv[i]).collect();
        let (m, sd) = mean_sd(&vals);
        let seeds: Vec<String> = idx.iter().map(|&i| runs[i].seed.to_string()).collect();
        let fastest = idx
            .iter()
            .flat_map(|&i| usable(runs[i].result).into_iter().map(|s| s.objectives[0]))
            .fold(f64::INFINITY, f64::min);
        let time = idx.iter().map(|&i| runs[i].seconds).sum::<f64>() / idx.len() as f64;
        let _ = writeln!(
            w,
            "| {v} | {} | {} | {m:.4} ± {sd:.4} | {fastest:.4} | {time:.2} |",
            idx.len(),
            seeds.join(", ")
        );
    }

    if paper {
        let _ = writeln!(w, "\n## Errata in the paper\n");
        for e in ERRATA {
            let _ = writeln!(w, "* {e}");
        }
    }
    let _ = writeln!(w, "\n## Pictures\n");
    let joint = compared_joint(problem);
    let compare_file = format!("joint{}_compare.png", joint + 1);
    let compare = format!(
        "{} before and after (paper Fig. 7)",
        joint_label(joint, &problem.robot().links[joint].joint_name)
    );
    for (file, caption) in [
        ("front.png", "Pareto front (paper Fig. 5)"),
        ("convergence.png", "hypervolume against evaluations"),
        (
            "joints_knee.png",
            "joint curves of the knee solution (paper Fig. 6)",
        ),
        ("torques_knee.png", "joint torques of the knee solution"),
        (compare_file.as_str(), compare.as_str()),
        (
            "arm_knee.png",
            "the arm at start, middle and end (paper Fig. 8)",
        ),
    ] {
        let _ = writeln!(w, "![{caption}]({file})\n");
    }
    let _ = writeln!(w, "The motion: [arm_knee.gif](arm_knee.gif).");
    Ok(md)
}

/// The travel times the decision bounds allow, `[m · dt_min, m · dt_max]` \[s\].
fn problem_time_range(problem: &TrajectoryProblem) -> (f64, f64) {
    use crate::problem::Problem;
    let lo: f64 = problem.lower_bounds().iter().sum();
    let hi: f64 = problem.upper_bounds().iter().sum();
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::{Mopso, MopsoConfig, Variant};

    /// A tiny improved and traditional run of the paper scenario: every picture and the report
    /// are written and non-empty, and the report holds Tables 4 and 5 and the errata.
    #[test]
    fn writes_every_picture_and_the_report() {
        let dir = std::env::var_os("TRAJSWARM_PLOT_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                std::env::temp_dir().join(format!("trajswarm-report-{}", std::process::id()))
            });
        std::fs::create_dir_all(&dir).unwrap();
        let scenario = Scenario::paper();
        let problem = scenario.problem().unwrap();
        let run = |variant, seed| {
            let config = MopsoConfig {
                algorithm: variant,
                population: 30,
                iterations: 15,
                seed,
                ..MopsoConfig::default()
            };
            Mopso::new(config).unwrap().run_problem(&problem).unwrap()
        };
        let (a, b, c) = (
            run(Variant::Improved, 1),
            run(Variant::Improved, 2),
            run(Variant::Traditional, 1),
        );
        let runs = [
            ReportRun {
                variant: "improved",
                seed: 1,
                result: &a,
                seconds: 0.1,
            },
            ReportRun {
                variant: "improved",
                seed: 2,
                result: &b,
                seconds: 0.1,
            },
            ReportRun {
                variant: "traditional",
                seed: 1,
                result: &c,
                seconds: 0.1,
            },
        ];
        let opts = ReportOptions {
            svg: false,
            report: true,
        };
        let written = write_all(&dir, &scenario, &problem, &runs, opts).unwrap();
        assert!(written.failures.is_empty(), "{:?}", written.failures);
        let written = written.paths;
        let names: Vec<String> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        for want in [
            "front.png",
            "convergence.png",
            "joints_knee.png",
            "torques_knee.png",
            "arm_knee.png",
            "arm_knee.gif",
            "joint2_compare.png",
            "REPORT.md",
        ] {
            assert!(
                names.iter().any(|n| n == want),
                "{want} missing from {names:?}"
            );
            assert!(is_picture_or_report(want), "{want}");
        }
        for other in [
            "front.json",
            "front.csv",
            "history.csv",
            "joint_compare.png",
            "x.png",
        ] {
            assert!(!is_picture_or_report(other), "{other}");
        }
        for p in &written {
            assert!(std::fs::metadata(p).unwrap().len() > 500, "{}", p.display());
        }
        let md = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
        for want in [
            "## Table 5",
            "| C | S2 [rad/s²] | 0.4932 | 0.49643 | +0.65 % |",
            "E is **infeasible**",
            "## Table 4",
            "| D (outside",
            "## Variants over seeds",
            "| improved | 2 | 1, 2 |",
            "## Errata",
            "a_e2 = -(a_e1 + a_e3)",
            "its jerk S3 75.15 % lower, not \"increased\"",
        ] {
            assert!(md.contains(want), "REPORT.md lacks {want:?}:\n{md}");
        }
        assert!(write_all(&dir, &scenario, &problem, &[], opts).is_err());
        if std::env::var_os("TRAJSWARM_PLOT_DIR").is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    #[test]
    fn dominance_and_statistics() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[0.0, 4.0], &[1.0, 3.0]));
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-15 && (sd - 1.0).abs() < 1e-15);
        assert_eq!(mean_sd(&[5.0]), (5.0, 0.0));
    }
}
