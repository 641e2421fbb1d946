//! Wall and CPU time of the large-archive work of `benches/archive.rs`, for a machine shared
//! with other jobs, where wall time overstates the cost: one `Archive::update` with 10⁶ offers
//! to an archive of 4,000 (cap 4,000, crowding truncation), and `select_by_contribution` from
//! 2,000 to 100 and from 4,000 to 200 points (3 objectives). CPU time is this thread's time on
//! a CPU from `/proc/thread-self/schedstat` (Linux), in nanoseconds. Medians of 5.
//!
//! `cargo run --release --example archive_cpu_time -- [OFFERS]` (default 1,000,000; a smaller
//! number for a smoke run).

use std::time::Instant;

use trajswarm::mopso::SwarmRng;
use trajswarm::mopso::archive::Truncation;
use trajswarm::pareto::select_by_contribution;

#[path = "../benches/support/archive_data.rs"]
mod archive_data;
use archive_data::{front, offers, simplex_archive};

/// This thread's CPU time [s].
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux schedstat");
    let ns: f64 = s
        .split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .expect("a number");
    ns * 1e-9
}

/// Median wall and CPU time [ms] of `run` over 5 calls, each on a fresh `setup()` (not timed).
fn time<S>(mut setup: impl FnMut() -> S, mut run: impl FnMut(S)) -> (f64, f64) {
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        let input = setup();
        let (t, c) = (Instant::now(), cpu_seconds());
        run(input);
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        cpu.push((cpu_seconds() - c) * 1e3);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(&mut wall), median(&mut cpu))
}

fn main() {
    let mut rng = SwarmRng::new(3);
    let archive = simplex_archive(&mut rng);
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1_000_000, |s| s.parse().expect("OFFERS: a number"));
    let v = vec![0.0; n];
    println!("| work | wall [ms] | CPU [ms] |\n|---|---|---|");
    for (name, lo, hi) in [("behind", 0.0, 0.1), ("about", -0.01, 0.01)] {
        let (x, f) = offers(n, lo, hi, &mut rng);
        let (wall, cpu) = time(
            || archive.clone(),
            |mut a| a.update(&x, &f, &[], &v, Truncation::Crowding, &mut SwarmRng::new(1)),
        );
        println!("| update, {n} offers {name} the front | {wall:.1} | {cpu:.1} |");
    }
    for (size, keep) in [(2000, 100), (4000, 200)] {
        for simplex in [false, true] {
            let f = front(size, simplex, &mut SwarmRng::new(2));
            let (wall, cpu) = time(
                || (),
                |()| {
                    select_by_contribution(&f, 3, &[1.1; 3], keep).expect("valid front");
                },
            );
            let shape = if simplex { "simplex" } else { "sphere" };
            println!("| select {size} → {keep} ({shape}) | {wall:.1} | {cpu:.1} |");
        }
    }
}
