//! CPU time per call of the scalar robot kernels (BENCHMARKS.md, "Robot kernels"), measured
//! with the thread's own CPU clock (`/proc/thread-self/schedstat`, Linux): unlike criterion's
//! wall clock it leaves out the time the thread waits while other processes run, which on a
//! shared machine is most of the noise. Best of 5 runs of `CALLS` calls each, at the first
//! Table 3 via point (the arguments of `benches/robot.rs`).
//!
//! Run: `cargo run --release --example kernel_cpu_time -- [CALLS]` (default 2,000,000; IK
//! runs a tenth as many).

use std::hint::black_box;

use trajswarm::robot::{RneWorkspace, RobotModel, fk_end, ik_all, rne};

const Q: [f64; 6] = [0.5821, -0.3805, -0.8168, 0.6283, -0.939, 0.2531];
const RUNS: usize = 5;

/// Nanoseconds this thread has run on a CPU (first field of schedstat).
fn thread_cpu_ns() -> u64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat")
        .expect("/proc/thread-self/schedstat (Linux only)");
    text.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .expect("schedstat's first field")
}

/// Best CPU time per call [ns] of `calls` calls of `f`, over [`RUNS`] runs.
fn best_ns(calls: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..RUNS)
        .map(|_| {
            let start = thread_cpu_ns();
            for _ in 0..calls {
                black_box(f());
            }
            (thread_cpu_ns() - start) as f64 / calls as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let calls: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("CALLS: a number"))
        .unwrap_or(2_000_000);
    let model = RobotModel::puma560();
    let mut ws = RneWorkspace::new(&model);
    let qd = [0.3, -0.5, 0.8, -0.2, 0.6, 0.4];
    let qdd = [0.2, 0.1, -0.7, 0.5, -0.3, 0.9];
    let mut tau = [0.0; 6];
    let t = fk_end(&model, &Q);
    println!("CPU time per call, best of {RUNS} runs (thread CPU clock):");
    let fk = best_ns(calls, || fk_end(&model, black_box(&Q))[(0, 3)]);
    println!("  fk_end      {fk:8.1} ns  ({calls} calls)");
    let ik = best_ns(calls / 10, || {
        ik_all(&model, black_box(&t)).map_or(0.0, |s| s.len() as f64)
    });
    println!(
        "  ik_all      {ik:8.1} ns  ({} calls, 8 solutions)",
        calls / 10
    );
    let rn = best_ns(calls, || {
        rne(
            &model,
            &mut ws,
            black_box(&Q),
            black_box(&qd),
            black_box(&qdd),
            &mut tau,
        );
        tau[1]
    });
    println!("  rne         {rn:8.1} ns  ({calls} calls)");
    let trig = best_ns(calls, || {
        Q.iter()
            .map(|&q| {
                let (s, c) = black_box(q).sin_cos();
                s + c
            })
            .sum()
    });
    println!("  6 sin_cos   {trig:8.1} ns  ({calls} calls of six f64::sin_cos, for scale)");
}
