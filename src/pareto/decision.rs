//! Multi-criteria decision making: choosing one solution from a Pareto front (a matrix of
//! objective vectors, all minimised) with [`select`] and a [`Method`], as pymoo's
//! `pymoo.mcdm` does after an optimisation.
//!
//! All methods except [`Method::Constrained`] work on objectives normalised over the front:
//! `x_i = (f_i - min_i) / (max_i - min_i)` (the front's ideal point maps to 0, its nadir to 1; an
//! objective that is constant on the front maps to 0). Ties go to the lowest index.
//!
//! * [`Method::Knee`]: the point farthest from the hyperplane through the front's extreme
//!   points, on the side of the ideal point (Das 1999, "On characterizing the knee of the Pareto
//!   curve"; the same definition as in Zhang, Tian & Jin 2015, KnEA, doi:10.1109/TEVC.2014.2378512).
//!   The extreme point of objective `i` is the point with the smallest `x_i` (ties: smallest sum
//!   of the others). The hyperplane is `n·x = 1` through all distinct extreme points; when they
//!   are fewer than `k` or affinely dependent (common on trajectory fronts, where the slowest
//!   trajectory minimises both S2 and S3) the plane through them that is closest to
//!   `Σ x_i = 1` is used: `n = 1 + E⁺ (1 - E·1)` with `E⁺` the pseudo-inverse of the extreme
//!   points' matrix. For two objectives the plane is the line through the two end points.
//! * [`Method::Weighted`]: the smallest weighted sum `Σ w_i x_i` (weights `w_i >= 0`, not all 0).
//! * [`Method::Ideal`]: TOPSIS (Hwang & Yoon 1981) on the normalised objectives: with the
//!   weighted distances `d⁺` to the ideal point (0) and `d⁻` to the nadir point (1), the point
//!   with the largest closeness `d⁻ / (d⁺ + d⁻)`.
//! * [`Method::Constrained`]: the smallest first objective (the travel time S1: "fastest")
//!   among the points meeting upper bounds on the others, in raw units.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// How to choose a solution; see the module documentation.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Knee point: farthest from the extreme points' hyperplane.
    Knee,
    /// Smallest weighted sum of normalised objectives, one weight per objective.
    Weighted(Vec<f64>),
    /// TOPSIS closeness to the ideal point, with one weight per objective.
    Ideal(Vec<f64>),
    /// Smallest objective 0 among points with `f_i <= upper[i]` for each `upper[i]` given;
    /// `upper` has one entry per objective (`upper[0]` must be `None`).
    Constrained(Vec<Option<f64>>),
}

/// The selection methods by name (`trajswarm select --method`, the Python binding's
/// `Front.select`), made a [`Method`] with their settings by [`MethodName::method`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum MethodName {
    /// Farthest from the hyperplane through the extreme points (normalised objectives).
    Knee,
    /// Smallest weighted sum of normalised objectives (--weights, default equal).
    Weighted,
    /// TOPSIS: closest to the ideal and farthest from the nadir point (--weights, default equal).
    Ideal,
    /// Fastest (smallest S1) with S2 <= --max-s2 and S3 <= --max-s3.
    Constrained,
}

/// Settings that do not fit the method they were given with ([`MethodName::method`]); each
/// front end words it in its own options.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Misfit {
    /// Bounds on S2/S3 with a method other than `constrained`.
    BoundsWithoutConstrained,
    /// Weights with `knee` or `constrained`.
    WeightsWithoutWeighting,
    /// `constrained` without a bound on S2 or S3.
    ConstrainedWithoutBounds,
}

impl MethodName {
    /// The method for a front of `k` objectives: `weights` (one per objective; default equal)
    /// for `weighted` and `ideal`, upper bounds `max_s2` \[rad/s²\] and `max_s3` \[rad/s³\]
    /// on objectives 1 and 2 for `constrained` (at least one of them). Settings the method
    /// does not use are refused, in the order of [`Misfit`]'s variants.
    pub fn method(
        self,
        k: usize,
        weights: Option<&[f64]>,
        max_s2: Option<f64>,
        max_s3: Option<f64>,
    ) -> std::result::Result<Method, Misfit> {
        let bounds = max_s2.is_some() || max_s3.is_some();
        if self != MethodName::Constrained && bounds {
            return Err(Misfit::BoundsWithoutConstrained);
        }
        if matches!(self, MethodName::Knee | MethodName::Constrained) && weights.is_some() {
            return Err(Misfit::WeightsWithoutWeighting);
        }
        let weights = || weights.map_or_else(|| vec![1.0; k], <[f64]>::to_vec);
        Ok(match self {
            MethodName::Knee => Method::Knee,
            MethodName::Weighted => Method::Weighted(weights()),
            MethodName::Ideal => Method::Ideal(weights()),
            MethodName::Constrained if !bounds => return Err(Misfit::ConstrainedWithoutBounds),
            MethodName::Constrained => {
                let mut upper = vec![None; k.max(3)];
                upper[1] = max_s2;
                upper[2] = max_s3;
                upper.truncate(k);
                Method::Constrained(upper)
            }
        })
    }
}

/// The chosen point: its index in the front and the method's score (knee: distance to the
/// plane in normalised units; weighted: the weighted sum; ideal: the closeness in \[0, 1\];
/// constrained: objective 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice {
    /// Row of the front.
    pub index: usize,
    /// Score of that row under the method.
    pub score: f64,
}

/// Chooses one row of `front` (rows = objective vectors of equal length `k >= 1`, all finite).
pub fn select<R: AsRef<[f64]>>(front: &[R], method: &Method) -> Result<Choice> {
    let k = check_front(front)?;
    match method {
        Method::Knee => Ok(knee(&normalise(front, k), k)),
        Method::Weighted(w) => {
            let w = check_weights(w, k)?;
            let x = normalise(front, k);
            Ok(best(x.iter().map(|row| -dot(&w, row))).map_score(|s| -s))
        }
        Method::Ideal(w) => {
            let w = check_weights(w, k)?;
            let x = normalise(front, k);
            Ok(best(x.iter().map(|row| closeness(&w, row))))
        }
        Method::Constrained(upper) => constrained(front, k, upper),
    }
}

impl Choice {
    fn map_score(self, f: impl Fn(f64) -> f64) -> Choice {
        Choice {
            index: self.index,
            score: f(self.score),
        }
    }
}

/// Checks shape and values; returns `k`.
fn check_front<R: AsRef<[f64]>>(front: &[R]) -> Result<usize> {
    let first = front
        .first()
        .ok_or_else(|| Error::invalid("front", "is empty: nothing to choose from"))?;
    let k = first.as_ref().len();
    if k == 0 {
        return Err(Error::invalid("front", "objective vectors are empty"));
    }
    for (i, row) in front.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != k {
            return Err(Error::invalid(
                "front",
                format!("row {i} has {} objectives, row 0 has {k}", row.len()),
            ));
        }
        if let Some(v) = row.iter().find(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "front",
                format!("row {i} has a non-finite objective {v}"),
            ));
        }
    }
    Ok(k)
}

/// Weights normalised to sum 1; errors on wrong length, negative, non-finite or all-zero.
fn check_weights(w: &[f64], k: usize) -> Result<Vec<f64>> {
    if w.len() != k {
        return Err(Error::invalid(
            "weights",
            format!("{} given, the front has {k} objectives", w.len()),
        ));
    }
    if let Some(v) = w.iter().find(|v| !v.is_finite() || **v < 0.0) {
        return Err(Error::invalid(
            "weights",
            format!("{v} is not a finite number >= 0"),
        ));
    }
    let sum: f64 = w.iter().sum();
    if sum <= 0.0 {
        return Err(Error::invalid("weights", "all weights are zero"));
    }
    Ok(w.iter().map(|v| v / sum).collect())
}

/// Min-max normalisation over the front (constant objectives map to 0).
fn normalise<R: AsRef<[f64]>>(front: &[R], k: usize) -> Vec<Vec<f64>> {
    let mut lo = vec![f64::INFINITY; k];
    let mut hi = vec![f64::NEG_INFINITY; k];
    for row in front {
        for (i, &v) in row.as_ref().iter().enumerate() {
            lo[i] = lo[i].min(v);
            hi[i] = hi[i].max(v);
        }
    }
    front
        .iter()
        .map(|row| {
            row.as_ref()
                .iter()
                .enumerate()
                .map(|(i, &v)| {
                    if hi[i] > lo[i] {
                        (v - lo[i]) / (hi[i] - lo[i])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The index of the largest score (first on ties).
fn best(scores: impl Iterator<Item = f64>) -> Choice {
    scores.enumerate().fold(
        Choice {
            index: 0,
            score: f64::NEG_INFINITY,
        },
        |acc, (index, score)| {
            if score > acc.score {
                Choice { index, score }
            } else {
                acc
            }
        },
    )
}

/// TOPSIS closeness `d⁻ / (d⁺ + d⁻)` of a normalised row (ideal 0, nadir 1).
fn closeness(w: &[f64], x: &[f64]) -> f64 {
    let d_plus = x.iter().zip(w).map(|(v, w)| w * v * v).sum::<f64>().sqrt();
    let d_minus = x
        .iter()
        .zip(w)
        .map(|(v, w)| w * (1.0 - v) * (1.0 - v))
        .sum::<f64>()
        .sqrt();
    if d_plus + d_minus > 0.0 {
        d_minus / (d_plus + d_minus)
    } else {
        0.0
    }
}

/// Knee on normalised rows `x`; see the module documentation.
fn knee(x: &[Vec<f64>], k: usize) -> Choice {
    // Extreme point of objective i: smallest x_i, ties broken by the smallest sum of the rest.
    let mut extremes: Vec<usize> = Vec::with_capacity(k);
    for i in 0..k {
        let key = |r: &Vec<f64>| (r[i], r.iter().sum::<f64>() - r[i]);
        let e = (0..x.len())
            .min_by(|&a, &b| {
                key(&x[a])
                    .partial_cmp(&key(&x[b]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        if !extremes.contains(&e) {
            extremes.push(e);
        }
    }
    let e = DMatrix::from_fn(extremes.len(), k, |r, c| x[extremes[r]][c]);
    let ones_k = DVector::from_element(k, 1.0);
    let residual = DVector::from_element(extremes.len(), 1.0) - &e * &ones_k;
    let normal = match e.pseudo_inverse(1e-12) {
        Ok(pinv) => &ones_k + pinv * residual,
        Err(_) => ones_k,
    };
    let norm = normal.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Choice {
            index: 0,
            score: 0.0,
        };
    }
    best(
        x.iter()
            .map(|row| (1.0 - dot(normal.as_slice(), row)) / norm),
    )
}

fn constrained<R: AsRef<[f64]>>(front: &[R], k: usize, upper: &[Option<f64>]) -> Result<Choice> {
    if upper.len() != k {
        return Err(Error::invalid(
            "bounds",
            format!("{} given, the front has {k} objectives", upper.len()),
        ));
    }
    if upper[0].is_some() {
        return Err(Error::invalid(
            "bounds",
            "objective 1 is the one minimised; it takes no bound",
        ));
    }
    if let Some(v) = upper.iter().flatten().find(|v| v.is_nan()) {
        return Err(Error::invalid(
            "bounds",
            format!("bound {v} is not a number"),
        ));
    }
    let meets = |row: &[f64]| {
        row.iter()
            .zip(upper)
            .all(|(v, u)| u.is_none_or(|u| *v <= u))
    };
    let chosen = front
        .iter()
        .enumerate()
        .filter(|(_, r)| meets(r.as_ref()))
        .fold(None::<Choice>, |acc, (index, r)| {
            let score = r.as_ref()[0];
            match acc {
                Some(a) if a.score <= score => Some(a),
                _ => Some(Choice { index, score }),
            }
        });
    chosen.ok_or_else(|| {
        let wanted: Vec<String> = upper
            .iter()
            .enumerate()
            .filter_map(|(i, u)| u.map(|u| format!("S{} <= {u}", i + 1)))
            .collect();
        let smallest: Vec<String> = (1..k)
            .filter(|&i| upper[i].is_some())
            .map(|i| {
                let m = front
                    .iter()
                    .map(|r| r.as_ref()[i])
                    .fold(f64::INFINITY, f64::min);
                format!("smallest S{} on the front is {m}", i + 1)
            })
            .collect();
        Error::invalid(
            "bounds",
            format!(
                "no solution on the front has {} ({})",
                wanted.join(" and "),
                smallest.join(", ")
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A convex 2-objective front with a pronounced knee at (0.2, 0.2) (index 2).
    fn front2() -> Vec<[f64; 2]> {
        vec![[0.0, 1.0], [0.05, 0.5], [0.2, 0.2], [0.5, 0.05], [1.0, 0.0]]
    }

    #[test]
    fn knee_of_a_convex_two_objective_front() {
        let c = select(&front2(), &Method::Knee).unwrap();
        assert_eq!(c.index, 2);
        // Distance of (0.2, 0.2) from the line x + y = 1: 0.6 / sqrt(2).
        assert!((c.score - 0.6 / 2f64.sqrt()).abs() < 1e-12);
        // Shifted and scaled objectives choose the same point (normalisation).
        let scaled: Vec<[f64; 2]> = front2()
            .iter()
            .map(|p| [3.0 + 10.0 * p[0], 0.01 * p[1]])
            .collect();
        assert_eq!(select(&scaled, &Method::Knee).unwrap().index, 2);
    }

    #[test]
    fn knee_uses_the_plane_through_three_distinct_extremes() {
        // Extremes (0,1,1), (1,0,0.5), (1,0.5,0): the plane n·x = 1 through them has
        // n = (0.75, 0.5, 0.5) (solved by hand).
        let front = vec![
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 0.5],
            [1.0, 0.5, 0.0],
            [0.4, 0.3, 0.3], // n·x = 0.3 + 0.15 + 0.15 = 0.6 -> farthest
            [0.3, 0.5, 0.5], // n·x = 0.225 + 0.25 + 0.25 = 0.725
        ];
        let c = select(&front, &Method::Knee).unwrap();
        assert_eq!(c.index, 3);
        let norm = (0.75f64 * 0.75 + 0.25 + 0.25).sqrt();
        assert!((c.score - 0.4 / norm).abs() < 1e-12, "{}", c.score);
    }

    #[test]
    fn knee_with_a_shared_extreme_uses_the_closest_plane() {
        // S2 and S3 are both minimised by the slowest point (1,0,0): the distinct extremes are
        // (0,1,1) and (1,0,0), and the plane through them nearest to Σx = 1 has n = (1, ½, ½).
        let front = vec![
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.1, 0.4, 0.4],  // n·x = 0.5 -> the knee; sum 0.9
            [0.45, 0.1, 0.1], // n·x = 0.55; sum 0.65 -> the equal-weight choice
        ];
        let c = select(&front, &Method::Knee).unwrap();
        assert_eq!(c.index, 2);
        assert!((c.score - 0.5 / 1.5f64.sqrt()).abs() < 1e-12, "{}", c.score);
        let w = select(&front, &Method::Weighted(vec![1.0, 1.0, 1.0])).unwrap();
        assert_eq!(w.index, 3);
        let w = select(&front, &Method::Weighted(vec![0.0, 1.0, 1.0])).unwrap();
        assert_eq!(w.index, 1);
    }

    #[test]
    fn weighted_follows_the_weights() {
        let f = front2();
        assert_eq!(
            select(&f, &Method::Weighted(vec![1.0, 0.0])).unwrap().index,
            0
        );
        assert_eq!(
            select(&f, &Method::Weighted(vec![0.0, 1.0])).unwrap().index,
            4
        );
        // Weights 0.8/0.2: sums 0.2, 0.14, 0.2, 0.41, 0.8 -> index 1.
        let c = select(&f, &Method::Weighted(vec![4.0, 1.0])).unwrap();
        assert_eq!(c.index, 1);
        assert!((c.score - 0.14).abs() < 1e-12);
    }

    #[test]
    fn ideal_is_topsis_closeness() {
        let f = front2();
        let c = select(&f, &Method::Ideal(vec![1.0, 1.0])).unwrap();
        assert_eq!(c.index, 2);
        // d+ = sqrt(0.5·0.04·2) = 0.2, d- = sqrt(0.5·0.64·2) = 0.8 -> 0.8.
        assert!((c.score - 0.8).abs() < 1e-12);
        // A heavy weight on objective 2 moves the choice to the low-f2 end.
        assert_eq!(
            select(&f, &Method::Ideal(vec![0.05, 0.95])).unwrap().index,
            3
        );
    }

    #[test]
    fn constrained_is_the_fastest_within_bounds() {
        let front = vec![
            [3.8, 3.2, 8.3],
            [4.9, 1.7, 3.0],
            [9.1, 0.49, 0.47],
            [20.0, 0.1, 0.05],
        ];
        let m = Method::Constrained(vec![None, Some(2.0), Some(4.0)]);
        let c = select(&front, &m).unwrap();
        assert_eq!((c.index, c.score), (1, 4.9));
        let m = Method::Constrained(vec![None, Some(0.5), None]);
        assert_eq!(select(&front, &m).unwrap().index, 2);
        let m = Method::Constrained(vec![None, Some(0.05), Some(0.01)]);
        let err = select(&front, &m).unwrap_err().to_string();
        assert!(
            err.contains("no solution")
                && err.contains("S2 <= 0.05")
                && err.contains("smallest S3 on the front is 0.05"),
            "{err}"
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let empty: Vec<[f64; 2]> = vec![];
        assert!(select(&empty, &Method::Knee).is_err());
        let ragged = vec![vec![1.0, 2.0], vec![1.0]];
        assert!(
            select(&ragged, &Method::Knee)
                .unwrap_err()
                .to_string()
                .contains("row 1")
        );
        let nan = vec![[1.0, f64::NAN]];
        assert!(select(&nan, &Method::Knee).is_err());
        let f = front2();
        assert!(select(&f, &Method::Weighted(vec![1.0])).is_err());
        assert!(select(&f, &Method::Weighted(vec![-1.0, 2.0])).is_err());
        assert!(select(&f, &Method::Weighted(vec![0.0, 0.0])).is_err());
        assert!(select(&f, &Method::Ideal(vec![f64::NAN, 1.0])).is_err());
        assert!(select(&f, &Method::Constrained(vec![Some(1.0), None])).is_err());
        assert!(select(&f, &Method::Constrained(vec![None, Some(f64::NAN)])).is_err());
        // One point: every method returns it.
        for m in [
            Method::Knee,
            Method::Weighted(vec![1.0, 1.0]),
            Method::Ideal(vec![1.0, 1.0]),
        ] {
            assert_eq!(select(&[[2.0, 3.0]], &m).unwrap().index, 0);
        }
    }
}
