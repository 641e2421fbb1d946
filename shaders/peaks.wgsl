// The CPU's rule for torque peaks (crate::trajectory::torque_maxima): a sampled peak is scored by
// the vertex of the parabola through it and its two neighbours, and the best-scoring one is
// refined by parabolic steps on a bracket. Shared by sample_rne.wgsl (scores) and refine.wgsl
// (steps). Abscissae are relative to the peak's sample [s], which keeps float32 precise.

/// Whether the middle one of three consecutive samples fa, fb, fc of |tau_j| is a sampled
/// peak: not below either neighbour and above at least one.
fn is_peak(fa: f32, fb: f32, fc: f32) -> bool {
    return fb >= fa && fb >= fc && (fb > fa || fb > fc);
}

/// Abscissa of the vertex of the parabola through three points (x0 < x1 < x2), clamped into
/// [x0, x2], in .x; .y is 0 when the points are collinear (no vertex), else 1.
fn parabola_vertex(x: vec3<f32>, f: vec3<f32>) -> vec2<f32> {
    let d0 = x.y - x.x;
    let d2 = x.y - x.z;
    let num = d0 * d0 * (f.y - f.z) - d2 * d2 * (f.y - f.x);
    let den = d0 * (f.y - f.z) - d2 * (f.y - f.x);
    // den == 0 or not finite: no vertex (abs(den) <= max finite is false for inf and NaN).
    if (den == 0.0 || !(abs(den) <= 3.4028235e38)) {
        return vec2<f32>(x.y, 0.0);
    }
    return vec2<f32>(clamp(x.y - 0.5 * num / den, x.x, x.z), 1.0);
}

/// Value at the vertex of the parabola through three points, at least f1: the score of a
/// sampled peak.
fn parabola_peak(x: vec3<f32>, f: vec3<f32>) -> f32 {
    let v = parabola_vertex(x, f);
    if (v.y == 0.0) {
        return f.y;
    }
    let xv = v.x;
    let l0 = (xv - x.y) * (xv - x.z) / ((x.x - x.y) * (x.x - x.z));
    let l1 = (xv - x.x) * (xv - x.z) / ((x.y - x.x) * (x.y - x.z));
    let l2 = (xv - x.x) * (xv - x.y) / ((x.z - x.x) * (x.z - x.y));
    return max(f.x * l0 + f.y * l1 + f.z * l2, f.y);
}

// The error bound of the torque maxima (crate::trajectory::torque_bound, which states what is
// certified and what is assumed): a sample interval of width w [s] with signed end values fa,
// fb [N m] and a curvature bound m >= |tau_j''| [N m/s^2] holds no |tau_j| above its bound.

/// Upper bound [N m] on |f| over the interval (torque_bound::interval_bound).
fn interval_bound(w: f32, fa: f32, fb: f32, m: f32) -> f32 {
    let a = 0.125 * m * w * w;
    let d = fb - fa;
    let ends = max(abs(fa), abs(fb));
    let inner = 0.5 * abs(fa + fb) + a + d * d / (16.0 * a);
    return select(ends, inner, abs(d) < 4.0 * a);
}

/// Offset [s] from the left end where a candidate interval is split: the maximiser of its
/// bound, clamped into [w/4, 3w/4] (torque_bound::split_offset).
fn split_offset(w: f32, fa: f32, fb: f32, m: f32) -> f32 {
    let shift = (fb - fa) / (w * m);
    let u = select(0.5 * w - shift, 0.5 * w + shift, fa + fb >= 0.0);
    return clamp(u, 0.25 * w, 0.75 * w);
}
