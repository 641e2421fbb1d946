//! [`Capped`]: upper bounds on objectives turned into constraints (the ε-constraint method).
//!
//! A user who needs, say, a travel time of at most 5 s (`S1 <= 5`) or a bound on the mean
//! acceleration (`S2`) gives caps; every evaluation then carries one more constraint per cap,
//! `g = f_i / cap_i - 1 <= 0`, normalised like the trajectory's own `ratio - 1` constraints, and
//! the optimiser's constraint domination keeps the front inside the caps. The objectives are not
//! changed, so the optimiser still spreads the front over the capped region.

use super::{Dims, Evaluations, Evaluator};
use crate::error::{Error, Result};

/// Upper bounds on objectives, one optional cap per objective (`None`: free).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectiveCaps {
    caps: Vec<Option<f64>>,
}

impl ObjectiveCaps {
    /// Caps for `k` objectives. A cap that is not a positive finite number (it divides the
    /// objective, see the module docs) is an error naming its key, `keys[i]`.
    pub fn new(caps: Vec<Option<f64>>, keys: &[&str]) -> Result<Self> {
        for (i, c) in caps.iter().enumerate() {
            if let Some(c) = *c
                && !(c.is_finite() && c > 0.0)
            {
                return Err(Error::invalid(
                    keys.get(i).copied().unwrap_or("objective cap"),
                    format!("a cap must be a positive finite number, got {c}"),
                ));
            }
        }
        Ok(Self { caps })
    }

    /// Whether no objective is capped.
    pub fn is_empty(&self) -> bool {
        self.caps.iter().all(Option::is_none)
    }

    /// The cap of each objective.
    pub fn caps(&self) -> &[Option<f64>] {
        &self.caps
    }

    /// The capped objectives as `(index, cap)`.
    fn active(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.caps
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.map(|c| (i, c)))
    }

    /// The cap constraints `f_i / cap_i - 1` of `objectives`, in objective order (one per cap).
    pub fn constraints<'a>(&'a self, objectives: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.active().map(|(i, cap)| objectives[i] / cap - 1.0)
    }

    /// Whether `objectives` meet every cap.
    pub fn admits(&self, objectives: &[f64]) -> bool {
        self.active().all(|(i, c)| objectives[i] <= c)
    }
}

/// An evaluator whose constraints are the inner evaluator's followed by one
/// `f_i / cap_i - 1` per capped objective, in objective order.
pub struct Capped<E> {
    inner: E,
    caps: ObjectiveCaps,
    buffer: Evaluations,
}

impl<E: Evaluator> Capped<E> {
    /// Wraps `inner`. Errors if there are more caps than objectives.
    pub fn new(inner: E, caps: ObjectiveCaps) -> Result<Self> {
        let k = inner.dims().n_objectives;
        if caps.caps.len() > k {
            return Err(Error::invalid(
                "objective caps",
                format!("{} caps for {k} objectives", caps.caps.len()),
            ));
        }
        Ok(Self {
            inner,
            caps,
            buffer: Evaluations::default(),
        })
    }
}

impl<E: Evaluator> Evaluator for Capped<E> {
    fn dims(&self) -> Dims {
        let d = self.inner.dims();
        Dims {
            n_constraints: d.n_constraints + self.caps.active().count(),
            ..d
        }
    }

    fn lower_bounds(&self) -> &[f64] {
        self.inner.lower_bounds()
    }

    fn upper_bounds(&self) -> &[f64] {
        self.inner.upper_bounds()
    }

    fn backend(&self) -> String {
        self.inner.backend()
    }

    fn evaluate(&mut self, x: &[f64], out: &mut Evaluations) -> Result<()> {
        self.inner.evaluate(x, &mut self.buffer)?;
        let (inner, dims) = (self.inner.dims(), self.dims());
        let n = self.buffer.n;
        out.resize(n, dims);
        out.objectives.copy_from_slice(&self.buffer.objectives);
        let (c0, c) = (inner.n_constraints, dims.n_constraints);
        for p in 0..n {
            let row = &mut out.constraints[p * c..(p + 1) * c];
            row[..c0].copy_from_slice(&self.buffer.constraints[p * c0..(p + 1) * c0]);
            let f = &self.buffer.objectives[p * dims.n_objectives..(p + 1) * dims.n_objectives];
            for (g, v) in row[c0..].iter_mut().zip(self.caps.constraints(f)) {
                *g = v;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::CpuEvaluator;
    use crate::problem::zdt::{Zdt, ZdtKind};

    #[test]
    fn appends_one_normalised_constraint_per_cap() {
        let p = Zdt::new(ZdtKind::Zdt1);
        let caps = ObjectiveCaps::new(vec![None, Some(2.0)], &["f1", "f2"]).unwrap();
        let mut e = Capped::new(CpuEvaluator::new(&p), caps.clone()).unwrap();
        assert_eq!(e.dims().n_constraints, 1);
        let mut x = vec![0.0; 2 * 30];
        x[0] = 0.25; // f1 = 0.25, g = 1, f2 = 1 - sqrt(0.25) = 0.5
        x[30..].fill(1.0); // f1 = 1, g = 10, f2 = 10 (1 - sqrt(0.1))
        let mut out = Evaluations::default();
        e.evaluate(&x, &mut out).unwrap();
        let f2 = [out.objectives[1], out.objectives[3]];
        assert!((f2[0] - 0.5).abs() < 1e-15);
        assert_eq!(out.constraints, vec![f2[0] / 2.0 - 1.0, f2[1] / 2.0 - 1.0]);
        assert!(out.constraints[0] < 0.0 && out.constraints[1] > 0.0);
        assert!(caps.admits(&out.objectives[..2]) && !caps.admits(&out.objectives[2..]));
    }

    #[test]
    fn rejects_bad_caps() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = ObjectiveCaps::new(vec![Some(bad)], &["max_s1"]).unwrap_err();
            assert!(e.to_string().contains("max_s1"), "{e}");
        }
        let p = Zdt::new(ZdtKind::Zdt1);
        let three = ObjectiveCaps::new(vec![None, None, Some(1.0)], &[]).unwrap();
        assert!(Capped::new(CpuEvaluator::new(&p), three).is_err());
    }
}
