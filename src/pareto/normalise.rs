//! Objective vectors mapped onto `[0, 1]` per objective by a set's least and greatest values:
//! the space in which the planner compares hypervolume contributions, whatever the objectives'
//! units.

/// The affine map `f_j ↦ (f_j − lo_j) / (hi_j − lo_j)` of a set of objective vectors (`lo`, `hi`:
/// the set's least and greatest value of each objective); an objective constant over the set
/// maps to 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Normalisation {
    lo: Vec<f64>,
    span: Vec<f64>,
}

impl Normalisation {
    /// The map of the set `points` of `k`-objective vectors (each of length `k`); an empty set
    /// maps every objective to 0.
    pub fn of<'a>(points: impl IntoIterator<Item = &'a [f64]>, k: usize) -> Self {
        let (mut lo, mut hi) = (vec![f64::INFINITY; k], vec![f64::NEG_INFINITY; k]);
        for f in points {
            for j in 0..k {
                lo[j] = lo[j].min(f[j]);
                hi[j] = hi[j].max(f[j]);
            }
        }
        let span = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| if h > l { h - l } else { 0.0 })
            .collect();
        Self { lo, span }
    }

    /// Appends the image of `f` to `out`.
    pub fn push(&self, f: &[f64], out: &mut Vec<f64>) {
        out.extend(
            f.iter()
                .zip(self.lo.iter().zip(&self.span))
                .map(|(v, (l, s))| if *s > 0.0 { (v - l) / s } else { 0.0 }),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_the_extremes_to_0_and_1() {
        let set = [[2.0, 5.0, 1.0], [4.0, 1.0, 1.0], [3.0, 3.0, 1.0]];
        let n = Normalisation::of(set.iter().map(|f| f.as_slice()), 3);
        let mut out = Vec::new();
        for f in &set {
            n.push(f, &mut out);
        }
        assert_eq!(out, [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0]);
        // outside the set: beyond [0, 1], the constant objective still 0
        out.clear();
        n.push(&[5.0, 0.0, 7.0], &mut out);
        assert_eq!(out, [1.5, -0.25, 0.0]);
    }
}
