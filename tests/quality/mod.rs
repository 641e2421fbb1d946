//! The project's one measure of trajectory-front quality, for the tests that compare runs:
//! hypervolume of the feasible members after normalising raw (S1, S2, S3) with the fixed ideal
//! [3.75, 0, 0] and nadir [35, 3.5, 9], against the reference 1.1 per normalised objective
//! (so at most 1.1³ = 1.331).
#![allow(dead_code)]

use trajswarm::indicators::hypervolume;

/// Ideal point (raw S1 \[s\], S2 \[rad/s²\], S3 \[rad/s³\]) of the normalisation.
pub const IDEAL: [f64; 3] = [3.75, 0.0, 0.0];
/// Nadir point of the normalisation.
pub const NADIR: [f64; 3] = [35.0, 3.5, 9.0];
/// Reference point per normalised objective.
pub const REFERENCE: f64 = 1.1;

/// Normalised hypervolume of the feasible points among `(objectives, feasible)` pairs.
pub fn normalised_hypervolume<'a>(points: impl IntoIterator<Item = (&'a [f64], bool)>) -> f64 {
    let flat: Vec<f64> = points
        .into_iter()
        .filter(|&(_, feasible)| feasible)
        .flat_map(|(f, _)| (0..3).map(move |i| (f[i] - IDEAL[i]) / (NADIR[i] - IDEAL[i])))
        .collect();
    hypervolume(&flat, &[REFERENCE; 3]).expect("finite 3-objective front")
}

/// [`normalised_hypervolume`] of a `front.json`'s members.
pub fn front_file_hypervolume(front_json: &serde_json::Value) -> f64 {
    let members: Vec<(Vec<f64>, bool)> = front_json["front"]
        .as_array()
        .expect("front array")
        .iter()
        .map(|e| {
            let f = serde_json::from_value(e["objectives"].clone()).expect("objectives");
            (f, e["feasible"].as_bool().expect("feasible flag"))
        })
        .collect();
    normalised_hypervolume(members.iter().map(|(f, ok)| (f.as_slice(), *ok)))
}
