//! Shared by the GPU tests: one context per test binary, skipped loudly when no adapter exists
//! unless `TRAJSWARM_REQUIRE_GPU=1`, and the reference data.
#![allow(dead_code)]

use std::sync::{Arc, OnceLock};

use trajswarm::eval::gpu::GpuContext;

/// The shared context, or `None` (after a loud SKIPPED line) when no adapter exists. Panics
/// when `TRAJSWARM_REQUIRE_GPU=1` and there is no adapter.
pub fn context(test: &str) -> Option<Arc<GpuContext>> {
    static CTX: OnceLock<Result<Arc<GpuContext>, String>> = OnceLock::new();
    let ctx = CTX.get_or_init(|| GpuContext::new().map(Arc::new).map_err(|e| e.to_string()));
    match ctx {
        Ok(c) => Some(Arc::clone(c)),
        Err(e) => {
            if std::env::var("TRAJSWARM_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("TRAJSWARM_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            eprintln!(
                "SKIPPED {test}: no GPU adapter ({e}); set TRAJSWARM_REQUIRE_GPU=1 to fail instead"
            );
            None
        }
    }
}

/// `tests/data/oracle_public.json`.
pub fn oracle() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/oracle_public.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("oracle file")).expect("oracle JSON")
}

/// A JSON array of numbers as `Vec<f64>`.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Relative error `|a - b| / max(|b|, floor)`.
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// The Puma 560 cut to `n` joints, or extended to `n` with copies of its last link and its
/// limits (robots of 1 to 8 joints for the GPU tests).
pub fn puma_with_joints(n: usize) -> trajswarm::robot::RobotModel {
    let mut r = trajswarm::robot::RobotModel::puma560();
    let last = r.dof() - 1;
    while r.dof() < n {
        r.links.push(r.links[last].clone());
    }
    r.links.truncate(n);
    for l in [
        &mut r.limits.angle,
        &mut r.limits.velocity,
        &mut r.limits.acceleration,
        &mut r.limits.torque,
    ] {
        let v = l[last];
        l.resize(n, v);
    }
    r
}
