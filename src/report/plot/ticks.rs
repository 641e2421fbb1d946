//! Where the axes of the pictures get their labelled ticks, and what the labels say.
//!
//! * Linear axes: "nice" steps `{1, 2, 2.5, 5} · 10^e`, labelled with as many decimals as the step
//!   needs (trailing zeros dropped), so that neighbouring labels never read the same.
//! * Logarithmic axes: `1, 2, 5` per decade, or a sparser (`1`) or denser (`1, 2, 3, 5`, then
//!   `1 … 9`) set: the sparsest that gives the asked-for number of ticks. A range narrower than
//!   that gets linear ticks.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// Tick positions and their labels, one label per position.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Ticks {
    /// Positions, increasing, all inside the axis range.
    pub values: Vec<f64>,
    /// The label of each position.
    pub labels: Vec<String>,
}

impl Ticks {
    /// The label of tick `v` (a value of [`Ticks::values`]); any other value is labelled by
    /// [`super::tick`].
    pub fn label(&self, v: &f64) -> String {
        match self.values.iter().position(|t| t == v) {
            Some(i) => self.labels[i].clone(),
            None => super::tick(v),
        }
    }

    /// The same ticks at `f(value)` (e.g. `log10` for an axis drawn in log units), same labels.
    pub fn mapped(&self, f: impl Fn(f64) -> f64) -> Ticks {
        Ticks {
            values: self.values.iter().map(|&v| f(v)).collect(),
            labels: self.labels.clone(),
        }
    }
}

/// A linear axis with the given tick positions and light grid lines (plotters'
/// `WithKeyPoints` on a linear `f64` range lacks the value formatter that its axes ask for).
pub(crate) struct TickedAxis {
    range: RangedCoordf64,
    ticks: Vec<f64>,
    light: Vec<f64>,
}

impl TickedAxis {
    /// The axis over `range` with labelled ticks at `ticks` and no light lines.
    pub fn new(range: Range<f64>, ticks: &Ticks) -> Self {
        Self {
            range: range.into(),
            ticks: ticks.values.clone(),
            light: Vec::new(),
        }
    }

    /// Light grid lines at `light` besides the ticks.
    pub fn with_light(mut self, light: Vec<f64>) -> Self {
        self.light = light;
        self
    }
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.range.map(value, limit)
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.range()
    }
}

/// A linear axis over `range` with at most `max` labelled ticks ([`linear_ticks`]) and light
/// lines at a finer step; returns the axis and its ticks (for the label formatter).
pub(crate) fn linear_axis(range: Range<f64>, max: usize) -> (TickedAxis, Ticks) {
    let ticks = linear_ticks(&range, max);
    let light = linear_ticks(&range, 4 * max).values;
    (TickedAxis::new(range, &ticks).with_light(light), ticks)
}

/// `v` rounded to `decimals` decimals, trailing zeros dropped (values that differ at that
/// precision keep differing); `-0` prints as `0`.
fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" { "0".into() } else { s.into() }
}

/// Linear ticks over `range`: the step `{1, 2, 2.5, 5} · 10^e` that gives at most `max >= 2`
/// ticks, as many as possible; labels with as many decimals as the step has. An empty or non-finite range
/// gets no ticks.
pub(crate) fn linear_ticks(range: &Range<f64>, max: usize) -> Ticks {
    let (lo, hi) = (range.start, range.end);
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Ticks {
            values: vec![],
            labels: vec![],
        };
    }
    let max = max.max(2);
    let mut e = (span / max as f64).log10().floor() as i32 - 1;
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * 10f64.powi(e);
            let (first, last) = ((lo / step).ceil(), (hi / step).floor());
            if last - first + 1.0 <= max as f64 {
                let values: Vec<f64> = (first as i64..=last as i64)
                    .map(|k| k as f64 * step)
                    .filter(|v| (lo..=hi).contains(v))
                    .collect();
                let decimals = (-e + i32::from(m == 2.5)).max(0) as usize;
                let labels = values.iter().map(|&v| fixed(v, decimals)).collect();
                return Ticks { values, labels };
            }
        }
        e += 1;
    }
}

/// Mantissa sets per decade of [`log_ticks`], sparsest first.
const LOG_MANTISSAS: [&[f64]; 4] = [
    &[1.0],
    &[1.0, 2.0, 5.0],
    &[1.0, 2.0, 3.0, 5.0],
    &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
];

/// Ticks of a logarithmic axis over `range` (`0 < start < end`): `m · 10^e` strictly inside
/// the range (a tick on the border is not drawn)
/// for the sparsest mantissa set of [`LOG_MANTISSAS`] that gives at least `min` ticks, the
/// densest when none does; when even that gives fewer than 3 (a range within about a factor
/// 1.3), linear ticks (at most 5). Labels: `m · 10^e` with `max(0, -e)` decimals.
pub(crate) fn log_ticks(range: &Range<f64>, min: usize) -> Ticks {
    let (lo, hi) = (range.start, range.end);
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return linear_ticks(range, 5);
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let ticks_for = |set: &[f64]| -> Vec<(f64, i32)> {
        (e0..=e1)
            .flat_map(|e| set.iter().map(move |m| (m * 10f64.powi(e), e)))
            .filter(|(v, _)| *v > lo * (1.0 + 1e-9) && *v < hi * (1.0 - 1e-9))
            .collect()
    };
    let chosen = LOG_MANTISSAS
        .iter()
        .map(|set| ticks_for(set))
        .find(|t| t.len() >= min)
        .unwrap_or_else(|| ticks_for(LOG_MANTISSAS[LOG_MANTISSAS.len() - 1]));
    if chosen.len() < 3 {
        return linear_ticks(range, 5);
    }
    Ticks {
        values: chosen.iter().map(|t| t.0).collect(),
        labels: chosen
            .iter()
            .map(|&(v, e)| fixed(v, (-e).max(0) as usize))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distinct(labels: &[String]) -> bool {
        labels.windows(2).all(|w| w[0] != w[1])
    }

    #[test]
    fn linear_ticks_use_nice_steps_and_never_repeat_a_label() {
        let t = linear_ticks(&(-0.055..0.055), 11);
        assert_eq!(
            t.labels,
            ["-0.05", "-0.04", "-0.03", "-0.02", "-0.01", "0"]
                .iter()
                .chain(&["0.01", "0.02", "0.03", "0.04", "0.05"])
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
        );
        let t = linear_ticks(&(0.0..8.68), 10);
        assert_eq!(t.values, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        // Small, large, offset and tiny spans: 2..max ticks inside, all labels distinct.
        for (lo, hi) in [
            (-0.0117, 0.0131),
            (0.00012, 0.00019),
            (1234.5, 1236.1),
            (-46.7, 46.7),
            (12_000.0, 14_500.0),
            (0.4931, 0.4934),
            (918.0, 951.3),
        ] {
            for max in [4, 6, 9] {
                let t = linear_ticks(&(lo..hi), max);
                assert!(
                    (2..=max).contains(&t.values.len()),
                    "{lo}..{hi}, max {max}: {:?}",
                    t.labels
                );
                assert!(t.values.iter().all(|v| (lo..=hi).contains(v)));
                assert!(distinct(&t.labels), "{lo}..{hi}: {:?}", t.labels);
                for (v, l) in t.values.iter().zip(&t.labels) {
                    let back: f64 = l.parse().unwrap();
                    assert!((back - v).abs() <= 1e-9 * v.abs().max(1.0), "{l} for {v}");
                }
            }
        }
        assert!(linear_ticks(&(1.0..1.0), 5).values.is_empty());
        assert!(linear_ticks(&(0.0..f64::NAN), 5).values.is_empty());
    }

    /// The front picture's ranges, the paper's and a custom scenario's (S1 4.3-9.4 s, S3
    /// 0.06-0.9): at least `min` labelled ticks where a mantissa set gives them, never fewer
    /// than 3, labels distinct and equal to their value.
    #[test]
    fn log_ticks_label_at_least_three_per_axis() {
        let cases = [
            (3.75 / 1.25, 39.58 * 1.25, 4, vec!["5", "10", "20", "30"]),
            (
                0.0286 / 1.25,
                3.2251 * 1.25,
                4,
                vec!["0.05", "0.1", "0.2", "0.5", "1", "2"],
            ),
            (
                0.0069 / 1.25,
                8.2585 * 1.25,
                4,
                vec!["0.01", "0.1", "1", "10"],
            ),
            (
                4.3 / 1.25,
                9.4 * 1.25,
                4,
                vec!["4", "5", "6", "7", "8", "9", "10"],
            ),
            (
                0.06 / 1.25,
                0.9 * 1.25,
                4,
                vec!["0.05", "0.1", "0.2", "0.5", "1"],
            ),
            (3.75 / 1.25, 39.58 * 1.25, 3, vec!["5", "10", "20"]),
        ];
        for (lo, hi, min, want) in cases {
            let t = log_ticks(&(lo..hi), min);
            assert_eq!(t.labels, want, "{lo}..{hi}");
            for (v, l) in t.values.iter().zip(&t.labels) {
                assert!((l.parse::<f64>().unwrap() - v).abs() < 1e-12 * v, "{l} {v}");
            }
        }
        // Narrow ranges fall back to linear ticks, still at least 3.
        for (lo, hi) in [(4.1, 4.9), (0.47, 0.52), (101.0, 109.0), (2.05, 2.4)] {
            let t = log_ticks(&(lo..hi), 4);
            assert!(t.values.len() >= 3, "{lo}..{hi}: {:?}", t.labels);
            assert!(distinct(&t.labels), "{:?}", t.labels);
        }
    }

    #[test]
    fn labels_are_looked_up_and_mapped() {
        let t = log_ticks(&(0.5..30.0), 4);
        assert_eq!(t.label(&2.0), "2");
        assert_eq!(t.label(&2.5), "2.5");
        let l = t.mapped(f64::log10);
        assert_eq!(l.label(&0.0), "1");
        assert_eq!(l.values.len(), t.values.len());
        assert_eq!(fixed(-0.0001, 2), "0");
    }
}
