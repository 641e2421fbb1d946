//! A constant-time screen for points strictly dominated by a fixed reference set, 2 or 3
//! objectives: it answers "dominated" only when a reference point strictly dominates the point,
//! and may answer "not dominated" for a dominated point close to the reference front. Used to
//! discard most of a large batch before the exact filter ([`super::NonDominated`]).
//!
//! The first objective (and, with 3 objectives, the second) is cut into `D` equal cells over the
//! reference set's range. A table holds, for every candidate cell `(a, b)`, the least last
//! objective over the reference points in cells `a' < a` and `b' < b` (a 2-D prefix minimum,
//! built in `O(D²)`; one dimension with 2 objectives). A reference point in such a cell is
//! strictly better in the cut objectives: with `x ↦ (x − lo) / w` monotone, `⌊q_m⌋ < ⌊q_c⌋`
//! implies `q_m < q_c`, so `m < c` in floating point too. So a table value `≤` the point's last
//! objective proves strict domination. A point costs two cell computations and one table read.
//! Points within about one cell of the reference front pass the screen; `D` is 256 for 3
//! objectives (a 0.5 MiB table) and 4096 for 2.

/// The screen's table over one reference set.
#[derive(Clone, Debug, Default)]
pub struct DominanceScreen {
    k: usize,
    /// Cells per cut objective.
    divisions: usize,
    lower: [f64; 2],
    scale: [f64; 2],
    /// Table columns: `divisions + 2` with 3 objectives, 2 with 2.
    columns: usize,
    /// `(divisions + 2) × columns` prefix minima of the last objective (`+∞`: none).
    table: Vec<f64>,
}

impl DominanceScreen {
    /// Builds the screen over the finite points of `reference` (`n × k`, row-major,
    /// `k` = 2 or 3; other `k` give a screen that passes every point).
    pub fn build(&mut self, reference: &[f64], k: usize) {
        self.k = k;
        self.table.clear();
        if !(2..=3).contains(&k) {
            return;
        }
        let cut = k - 1;
        self.divisions = if k == 3 { 256 } else { 4096 };
        let d = self.divisions;
        let rows = || {
            reference
                .chunks_exact(k)
                .filter(|p| p.iter().all(|v| v.is_finite()))
        };
        for a in 0..cut {
            let (lo, hi) = rows().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[a]), hi.max(p[a]))
            });
            self.lower[a] = lo;
            // a zero (or empty) range: any positive cell width keeps the test valid
            let width = if hi > lo { (hi - lo) / d as f64 } else { 1.0 };
            self.scale[a] = 1.0 / width;
        }
        self.columns = if k == 3 { d + 2 } else { 2 };
        let cols = self.columns;
        self.table.resize((d + 2) * cols, f64::INFINITY);
        // least last objective per reference cell, stored at (a' + 1, b' + 1)
        for p in rows() {
            let a = self.cell(0, p[0]).min(d);
            let b = if k == 3 { self.cell(1, p[1]).min(d) } else { 0 };
            let slot = &mut self.table[(a + 1) * cols + b + 1];
            *slot = slot.min(p[k - 1]);
        }
        // prefix minima: table[a][b] = min over cells a' < a, b' < b
        for a in 1..d + 2 {
            for b in 1..cols {
                let m = self.table[(a - 1) * cols + b]
                    .min(self.table[a * cols + b - 1])
                    .min(self.table[a * cols + b]);
                self.table[a * cols + b] = m;
            }
        }
    }

    /// Cell of value `x` along cut objective `axis`, in `0..=divisions + 1` (`0` below the
    /// range and for NaN).
    fn cell(&self, axis: usize, x: f64) -> usize {
        let q = (x - self.lower[axis]) * self.scale[axis];
        if q >= (self.divisions + 1) as f64 {
            self.divisions + 1
        } else if q >= 0.0 {
            q as usize
        } else {
            0
        }
    }

    /// Whether a reference point strictly dominates `f` (length `k`) by the table; `false`
    /// means "not known to be dominated".
    pub fn dominated(&self, f: &[f64]) -> bool {
        if self.table.is_empty() {
            return false;
        }
        let a = self.cell(0, f[0]);
        let b = if self.k == 3 { self.cell(1, f[1]) } else { 1 };
        let least = self.table[a * self.columns + b];
        least <= f[self.k - 1] && least < f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mopso::SwarmRng;
    use crate::pareto::dominates;

    #[test]
    fn dominated_only_when_a_reference_point_strictly_dominates() {
        let mut rng = SwarmRng::new(8);
        let mut screen = DominanceScreen::default();
        for case in 0..60 {
            let k = 2 + case % 2;
            // a reference front on the simplex, candidates around it; coarse values in some
            // cases so that ties with the reference are common
            let n = 1 + rng.index(300);
            let coarse = case % 3 == 0;
            let point = |rng: &mut SwarmRng, lift: f64| -> Vec<f64> {
                let p: Vec<f64> = (0..k).map(|_| rng.unit()).collect();
                let s: f64 = p.iter().sum::<f64>() / (1.0 + lift);
                p.iter()
                    .map(|v| {
                        let x = v / s;
                        if coarse { (x * 8.0).round() / 8.0 } else { x }
                    })
                    .collect()
            };
            let reference: Vec<f64> = (0..n).flat_map(|_| point(&mut rng, 0.0)).collect();
            screen.build(&reference, k);
            let mut caught = 0;
            for _ in 0..2000 {
                let lift = 0.3 * rng.unit() - 0.05;
                let c = point(&mut rng, lift);
                let truth = reference.chunks_exact(k).any(|m| dominates(m, &c));
                let strict = reference
                    .chunks_exact(k)
                    .any(|m| m.iter().zip(&c).all(|(a, b)| a < b));
                if screen.dominated(&c) {
                    assert!(truth, "case {case}: {c:?} screened without a dominator");
                    caught += 1;
                } else if strict && !coarse && n > 100 {
                    // far inside the dominated region, the screen must see it
                    let margin = reference
                        .chunks_exact(k)
                        .map(|m| m.iter().zip(&c).map(|(a, b)| b - a).fold(1.0, f64::min))
                        .fold(0.0, f64::max);
                    assert!(margin < 0.05, "case {case}: {c:?} missed, margin {margin}");
                }
            }
            if !coarse && n > 100 {
                assert!(caught > 500, "case {case}: only {caught} screened");
            }
        }
    }

    #[test]
    fn edge_cases() {
        let mut screen = DominanceScreen::default();
        assert!(!screen.dominated(&[1.0, 1.0]));
        screen.build(&[], 3);
        assert!(!screen.dominated(&[1.0, 1.0, 1.0]));
        // one reference point: equal is not strictly dominated, worse in all is
        screen.build(&[0.5, 0.5, 0.5], 3);
        assert!(!screen.dominated(&[0.5, 0.5, 0.5]));
        assert!(screen.dominated(&[2.0, 2.0, 2.0]));
        assert!(!screen.dominated(&[2.0, 2.0, f64::NAN]));
        assert!(!screen.dominated(&[f64::NAN, 2.0, 2.0]));
        screen.build(&[0.0, 1.0, 1.0, 0.0], 2);
        assert!(screen.dominated(&[1.0, 1.0]));
        assert!(!screen.dominated(&[0.0, 2.0]));
        screen.build(&[0.0; 4], 4);
        assert!(!screen.dominated(&[1.0; 4]));
    }
}
