// Stage 1a, one invocation per particle, LANES particles per workgroup: what the joints of a
// particle share in the fit of the clamped quintic B-spline, written into the particle's rows
// of the fit buffer for spline_solve.wgsl (one invocation per joint):
//   * the knot times t_0 = 0, t_k = t_{k-1} + dt_k (eq. 36-38);
//   * the collocation matrix (row r interpolates via point r + 1 at knot t_{r+1}; unknown c
//     is control point c + 3) and its LU factors without pivoting (collocation matrices of
//     B-splines are totally positive, so this is stable: de Boor & Pinkus 1977), made row by
//     row: each new row is eliminated by the two rows above it in the order a right-looking
//     banded LU applies them, so no more than three rows are held at a time;
//   * per span s the derivatives d^k N_{s+r} / d tau^k (k, r = 0..5) at its left end in the
//     local time tau = (t - t_s) / h (Piegl & Tiller A2.3 on knots shifted and scaled to the
//     span, which keeps float32 well conditioned).
//
// Fit buffer, fit_stride() floats per particle: t_0..t_m [s]; then per collocation row r
// (r = 0..m-2) 5 floats, entry e for column c = r + 1 + e: for an unknown column (3 <= c <=
// m + 1) the LU factor (e = 0, 1 the multipliers of rows r - 2, r - 1; e = 2 the pivot; e = 3,
// 4 the upper factor), for a known control point (c < 3 or c > m + 1) its basis value, which
// moves to the right-hand side; then per span 36 floats, d^k N_{s+r} / d tau^k at 6 k + r.
//
// CPU twin: crate::eval::gpu::twin::spline_factor. f64 reference: crate::trajectory::
// QuinticBSpline (a pivoted banded LU there; the same system).

/// This batch's decision vectors: particles x m time intervals [s].
@group(0) @binding(0) var<storage, read> x: array<f32>;
/// Per particle, the layout above.
@group(0) @binding(1) var<storage, read_write> fit: array<f32>;

/// Knot times of each lane's particle: t_i at i LANES + lane.
var<workgroup> times: array<f32, MAX_VIA * LANES>;
/// Scratch of the derivative tables (ndu of Piegl & Tiller A2.3): ndu[j][r] of `lane` at
/// (6 j + r) LANES + lane.
var<workgroup> ndu: array<f32, 36u * LANES>;

/// Knot i of the clamped knot vector in physical time: [t_0] x 6, t_1 .. t_{m-1}, [t_m] x 6.
fn knot(i: i32, m: i32, lane: u32) -> f32 {
    return times[u32(clamp(i - 5, 0, m)) * LANES + lane];
}

/// Index of ndu[j][r] of `lane`.
fn nd(j: i32, r: i32, lane: u32) -> u32 {
    return u32(6 * j + r) * LANES + lane;
}

/// Values of the six B-splines N_{s}..N_{s+5} that can be nonzero at the left end of span s
/// (Cox-de Boor, Piegl & Tiller A2.2). N_{s+5} is 0 there.
fn basis_at_span_start(s: i32, m: i32, lane: u32) -> array<f32, 6> {
    let i = s + 5;
    let u = knot(i, m, lane);
    var n: array<f32, 6>;
    var left: array<f32, 6>;
    var right: array<f32, 6>;
    n[0] = 1.0;
    for (var j = 1; j <= 5; j++) {
        left[j] = u - knot(i + 1 - j, m, lane);
        right[j] = knot(i + j, m, lane) - u;
        var saved = 0.0;
        for (var r = 0; r < j; r++) {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    return n;
}

/// Derivatives d^k N_{s+r} / d tau^k (k, r = 0..5) at the left end of span s into the fit
/// buffer from `dst` (6 k + r).
fn ders_at_span_start(s: i32, m: i32, lane: u32, dst: u32) {
    let i = s + 5;
    let t0 = knot(i, m, lane);
    let inv_h = 1.0 / (knot(i + 1, m, lane) - t0);
    // ndu: basis values (upper triangle incl. diagonal) and knot differences (lower).
    var left: array<f32, 6>;
    var right: array<f32, 6>;
    ndu[nd(0, 0, lane)] = 1.0;
    for (var j = 1; j <= 5; j++) {
        // Local knots (knot - t_s) / h: i + 1 - j to the left, i + j to the right.
        left[j] = 0.0 - (knot(i + 1 - j, m, lane) - t0) * inv_h;
        right[j] = (knot(i + j, m, lane) - t0) * inv_h;
        var saved = 0.0;
        for (var r = 0; r < j; r++) {
            ndu[nd(j, r, lane)] = right[r + 1] + left[j - r];
            let temp = ndu[nd(r, j - 1, lane)] / ndu[nd(j, r, lane)];
            ndu[nd(r, j, lane)] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[nd(j, j, lane)] = saved;
    }
    for (var j = 0; j <= 5; j++) {
        fit[dst + u32(j)] = ndu[nd(j, 5, lane)];
    }
    var a: array<array<f32, 6>, 2>;
    for (var r = 0; r <= 5; r++) {
        var s1 = 0;
        var s2 = 1;
        a[0][0] = 1.0;
        // The factor 5! / (5 - k)! of the k-th derivative.
        var f = 1.0;
        for (var k = 1; k <= 5; k++) {
            f *= f32(6 - k);
            var d = 0.0;
            let rk = r - k;
            let pk = 5 - k;
            if (r >= k) {
                a[s2][0] = a[s1][0] / ndu[nd(pk + 1, rk, lane)];
                d = a[s2][0] * ndu[nd(rk, pk, lane)];
            }
            var j1 = 1;
            if (rk < -1) {
                j1 = -rk;
            }
            var j2 = 5 - r;
            if (r - 1 <= pk) {
                j2 = k - 1;
            }
            for (var j = j1; j <= j2; j++) {
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[nd(pk + 1, rk + j, lane)];
                d += a[s2][j] * ndu[nd(rk + j, pk, lane)];
            }
            if (r <= pk) {
                a[s2][k] = -a[s1][k - 1] / ndu[nd(pk + 1, r, lane)];
                d += a[s2][k] * ndu[nd(r, pk, lane)];
            }
            fit[dst + u32(6 * k + r)] = d * f;
            let tmp = s1;
            s1 = s2;
            s2 = tmp;
        }
    }
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let m = i32(N_SPANS);
    let p = flat_workgroup(wg, nwg) * LANES + lane;
    // No barriers below: lanes past the batch's end may leave.
    if (p >= arrayLength(&x) / N_SPANS) {
        return;
    }
    let f0 = p * fit_stride();

    // Knot times (eq. 36-38).
    times[lane] = 0.0;
    fit[f0] = 0.0;
    for (var k = 0u; k < N_SPANS; k++) {
        let t = times[k * LANES + lane] + x[p * N_SPANS + k];
        times[(k + 1u) * LANES + lane] = t;
        fit[f0 + k + 1u] = t;
    }

    // Collocation rows and their LU factors, row by row. Row r - 1's and r - 2's pivot and
    // upper factor (entries 2, 3, 4) eliminate row r, in that order (the steps of rows r - 2
    // and r - 1 of a right-looking LU); multipliers overwrite the sub-diagonals.
    let rows = f0 + fit_rows();
    var up1 = vec3<f32>(0.0);
    var up2 = vec3<f32>(0.0);
    for (var r = 0; r < m - 1; r++) {
        let nb = basis_at_span_start(r + 1, m, lane);
        var band = array<f32, 5>(0.0, 0.0, 0.0, 0.0, 0.0);
        for (var e = 0; e < 5; e++) {
            let c = r + 1 + e;
            if (c >= 3 && c <= m + 1) {
                band[e] = nb[e];
            }
        }
        if (r >= 2) {
            let lm = band[0] / up2.x;
            band[0] = lm;
            band[1] -= lm * up2.y;
            band[2] -= lm * up2.z;
        }
        if (r >= 1) {
            let lm = band[1] / up1.x;
            band[1] = lm;
            band[2] -= lm * up1.y;
            band[3] -= lm * up1.z;
        }
        for (var e = 0; e < 5; e++) {
            let c = r + 1 + e;
            fit[rows + u32(5 * r + e)] = select(nb[e], band[e], c >= 3 && c <= m + 1);
        }
        up2 = up1;
        up1 = vec3<f32>(band[2], band[3], band[4]);
    }

    // Derivative tables of the spans.
    let ders = f0 + fit_ders();
    for (var s = 0; s < m; s++) {
        ders_at_span_start(s, m, lane, ders + u32(36 * s));
    }
}
