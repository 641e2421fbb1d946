//! The summary `trajswarm plan` prints: the run, its front's extremes, knee and spread, and
//! the paper's Table 4 points against their counterparts on the front.

use std::fmt::Write as _;

use crate::mopso::Solution;
use crate::pareto::decision::{Method, select};
use crate::report::paper::counterpart;
use crate::run_files::Outcome;

/// Indices of up to `count` front members spread along the first objective (like the paper's
/// A-D along the travel time): nearest to `count` targets from its minimum to its maximum,
/// geometrically spaced when the objective is positive (linearly otherwise); duplicates removed.
fn spread_along_first(front: &[Vec<f64>], count: usize) -> Vec<usize> {
    let f1: Vec<f64> = front.iter().map(|o| o[0]).collect();
    let (lo, hi) = f1
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut picked: Vec<usize> = Vec::new();
    for j in 0..count {
        let t = j as f64 / (count - 1).max(1) as f64;
        let target = if lo > 0.0 {
            lo * (hi / lo).powf(t)
        } else {
            lo + t * (hi - lo)
        };
        let best = (0..f1.len())
            .min_by(|&a, &b| (f1[a] - target).abs().total_cmp(&(f1[b] - target).abs()));
        if let Some(b) = best {
            if !picked.contains(&b) {
                picked.push(b);
            }
        }
    }
    picked
}

/// Width of the row-label column of the summary table.
const LABEL_WIDTH: usize = 10;

/// One row of the summary table: label, objectives, then `tail` (feasibility and decision
/// variables, or differences).
fn table_row(s: &mut String, label: &str, values: &[f64], tail: &str) {
    let _ = write!(s, "{label:>LABEL_WIDTH$}");
    for v in values {
        let _ = write!(s, " {v:>12.6}");
    }
    let _ = writeln!(s, "{tail}");
}

/// The feasibility and (up to 8) decision variables of a front member, as a row tail.
fn member_tail(sol: &Solution) -> String {
    let x: Vec<String> = sol.x.iter().take(8).map(|v| format!("{v:.4}")).collect();
    let more = if sol.x.len() > 8 { ", …" } else { "" };
    format!(
        "  {:>8}  [{}{more}]",
        if sol.feasible() { "yes" } else { "NO" },
        x.join(", ")
    )
}

/// The summary table: run, front size, extremes, knee point, a few solutions spread along the
/// first objective, and for each reference point (the paper's A-D) the front member that
/// dominates it with the least relative distance, else the nearest one, with the differences
/// in per cent.
pub fn summary(outcome: &Outcome) -> String {
    let mut s = String::new();
    let c = &outcome.front;
    let r = &outcome.result;
    let _ = writeln!(
        s,
        "plan: {} ({} MOPSO, seed {}): {} particles × {} iterations, front {}, archive {} members",
        c.problem,
        outcome.label,
        c.seed,
        c.population,
        c.iterations,
        c.archive,
        r.archive.len()
    );
    if let Ok(serde_json::Value::Object(settings)) = serde_json::to_value(&c.run) {
        for (key, value) in &settings {
            let _ = writeln!(s, "  {key}: {value}");
        }
    }
    let _ = writeln!(
        s,
        "backend {}: {} evaluations in {:.3} s",
        r.backend, r.evaluations, c.timing.optimise_s
    );
    let hv = c.hypervolume.map_or("n/a".into(), |h| format!("{h:.6}"));
    let _ = writeln!(
        s,
        "front: {} solutions, {} feasible; hypervolume {hv} (reference {:?})",
        r.front.len(),
        c.feasible_count,
        r.hv_reference
    );
    if r.front.is_empty() {
        return s;
    }
    let front: Vec<Vec<f64>> = r.front.iter().map(|f| f.objectives.clone()).collect();
    let names = &outcome.objective_names;
    let mut rows: Vec<(String, usize)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let best = (0..front.len()).min_by(|&a, &b| front[a][i].total_cmp(&front[b][i]));
        if let Some(b) = best {
            rows.push((format!("min {name}"), b));
        }
    }
    if let Ok(knee) = select(&front, &Method::Knee) {
        rows.push(("knee".into(), knee.index));
    }
    for (j, idx) in spread_along_first(&front, 4).into_iter().enumerate() {
        rows.push((format!("spread {}", j + 1), idx));
    }
    let _ = write!(s, "{:>LABEL_WIDTH$}", "");
    for name in names {
        let _ = write!(s, " {name:>12}");
    }
    let _ = writeln!(
        s,
        "  feasible  {}",
        outcome.decision_prefix.trim_end_matches('_')
    );
    for (label, idx) in rows {
        let sol = &r.front[idx];
        table_row(&mut s, &label, &sol.objectives, &member_tail(sol));
    }
    let first = names.first().map_or("", String::as_str);
    let not_paper = if outcome.reference_points.is_empty() {
        ""
    } else {
        "; not the paper's A-D, which follow"
    };
    let _ = writeln!(
        s,
        "(spread 1-4: members spread along {first} from its least to its greatest value{not_paper})"
    );
    reference_rows(&mut s, outcome);
    s
}

/// The summary's comparison with [`Outcome::reference_points`]: per point, the point, its
/// [`counterpart`] among the feasible members (all members when none is feasible) and the
/// differences `(ours - point) / point` in per cent.
fn reference_rows(s: &mut String, outcome: &Outcome) {
    let front = &outcome.result.front;
    let mut pool: Vec<&Solution> = front.iter().filter(|m| m.feasible()).collect();
    if pool.is_empty() {
        pool = front.iter().collect();
    }
    let objectives: Vec<&[f64]> = pool.iter().map(|m| m.objectives.as_slice()).collect();
    if outcome.reference_points.is_empty() || objectives.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "the paper's Table 4 points, each followed by the feasible member that dominates it with \
         the least relative distance (else the nearest) and (ours - paper) / paper:"
    );
    for (name, point) in &outcome.reference_points {
        let Some(c) = counterpart(&objectives, point) else {
            continue;
        };
        let sol = pool[c.index];
        table_row(s, &format!("paper {name}"), point, "");
        table_row(s, "ours", &sol.objectives, &member_tail(sol));
        let _ = write!(s, "{:>LABEL_WIDTH$}", "");
        for (v, p) in sol.objectives.iter().zip(point) {
            let _ = write!(s, " {:>12}", format!("{:+.2} %", 100.0 * (v - p) / p));
        }
        let verdict = if c.dominates {
            format!("dominates {name}")
        } else {
            format!("nearest; does not dominate {name}")
        };
        let _ = writeln!(s, "  {verdict}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Front;
    use crate::mopso::RunResult;

    #[test]
    fn spread_picks_ends_and_geometric_middle() {
        let front: Vec<Vec<f64>> = [1.0, 2.0, 4.0, 8.0, 9.0]
            .iter()
            .map(|&t| vec![t, 1.0 / t])
            .collect();
        // targets 1, 2.08, 4.33, 9
        assert_eq!(spread_along_first(&front, 4), vec![0, 1, 2, 4]);
        let lin: Vec<Vec<f64>> = [-1.0, 0.0, 1.0].iter().map(|&t| vec![t, -t]).collect();
        assert_eq!(spread_along_first(&lin, 3), vec![0, 1, 2]);
        assert_eq!(spread_along_first(&lin[..1], 4), vec![0]);
    }

    /// The summary sets each reference point against the member that dominates it (or the
    /// nearest), with the differences in per cent, and names its own spread rows otherwise.
    #[test]
    fn summary_matches_reference_points_with_front_members() {
        let member = |o: [f64; 3], violation: f64| Solution {
            x: vec![o[0] / 2.0; 2],
            objectives: o.to_vec(),
            constraints: vec![],
            violation,
        };
        let front = vec![
            member([4.0, 3.0, 8.0], 0.0),
            member([9.0, 0.45, 0.44], 0.0),
            member([9.1, 0.40, 0.4], 0.5),
            member([20.0, 0.1, 0.05], 0.0),
        ];
        let result = RunResult {
            archive: front.clone(),
            front,
            history: vec![],
            evaluations: 4,
            hv_reference: vec![35.0, 3.5, 9.0],
            backend: "test".into(),
        };
        let front = Front {
            problem: "trajectory".into(),
            ..Front::default()
        };
        let names = vec!["S1".into(), "S2".into(), "S3".into()];
        let mut outcome = Outcome::new(names, front, result, 0.0);
        outcome.reference_points = vec![
            ("C".into(), vec![9.0883, 0.4932, 0.4656]),
            ("D".into(), vec![39.5825, 0.0286, 0.0069]),
        ];
        let text = summary(&outcome);
        let lines: Vec<&str> = text.lines().collect();
        let at = |label: &str| {
            lines
                .iter()
                .position(|l| l.trim_start().starts_with(label))
                .unwrap_or_else(|| panic!("no {label:?} row in\n{text}"))
        };
        // C: member 1 dominates it (member 2 is nearer but infeasible).
        let c = at("paper C");
        assert!(lines[c + 1].contains("9.000000") && lines[c + 1].contains("0.450000"));
        let diff = format!("{:+.2} %", 100.0 * (0.45 - 0.4932) / 0.4932);
        assert!(lines[c + 2].contains(&diff), "{diff} in {}", lines[c + 2]);
        assert!(lines[c + 2].ends_with("dominates C"), "{}", lines[c + 2]);
        // D: nobody dominates it; the nearest in relative distance is the slowest member.
        let d = at("paper D");
        assert!(lines[d + 1].contains("20.000000"), "{}", lines[d + 1]);
        assert!(lines[d + 2].ends_with("does not dominate D"));
        assert!(lines[d + 2].contains(&format!("{:+.2} %", 100.0 * (20.0 - 39.5825) / 39.5825)));
        for k in 1..=4 {
            at(&format!("spread {k}"));
        }
        assert!(
            !lines.iter().any(|l| l.trim_start().starts_with("A ")),
            "{text}"
        );
    }
}
