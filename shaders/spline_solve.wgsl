// Stage 1, one workgroup per particle: knot vector from the time intervals (eq. 36-38), the
// collocation solve of the clamped quintic B-spline per joint (interpolation of the via points,
// given qd and qdd at both ends, zero in the paper; one banded factorisation shared by all
// joints), conversion to per-span Taylor coefficients, and the objectives S1 = T, S2, S3
// (eq. 46-47) by 4-point Gauss-Legendre quadrature per span (exact: qdd^2 has degree 6,
// qddd^2 degree 4).
//
// The particle's tables live in workgroup memory and its lanes share the work: one lane per
// collocation row and per span's derivative table, one per joint for the solve, one per
// (span, joint) for the Taylor form and the quadrature, whose sums over spans and joints are
// then taken by lane 0.
//
// CPU twin: crate::trajectory::QuinticBSpline + the objectives of
// crate::problem::trajectory::TrajectoryProblem.

/// Via points, (m + 1) x n, row-major [rad], then per joint the boundary conditions
/// (qd(0) [rad/s], qdd(0) [rad/s^2], qd(T), qdd(T)).
@group(0) @binding(0) var<storage, read> via: array<f32>;
/// This batch's decision vectors: particles x m time intervals [s].
@group(0) @binding(1) var<storage, read> x: array<f32>;
/// Per (particle, span): h [s], then n x 6 Taylor coefficients a_k of q(tau) = sum a_k tau^k,
/// tau = (t - t_s) / h in [0, 1].
@group(0) @binding(2) var<storage, read_write> coeffs: array<f32>;
/// This batch's output rows (objectives written here, constraints by refine.wgsl).
@group(0) @binding(3) var<storage, read_write> out_rows: array<f32>;

/// Time of the via points t_0 = 0 .. t_m = T [s].
var<workgroup> times: array<f32, MAX_VIA>;
/// Collocation matrix in band storage (band[5 r + e] is column r - 2 + e of row r; LU factors
/// after the factorisation) and the basis values of the known control points.
var<workgroup> band: array<f32, 5u * MAX_UNKNOWNS>;
var<workgroup> known: array<f32, 5u * MAX_UNKNOWNS>;
/// Control points, index c * n + j.
var<workgroup> ctrl: array<f32, MAX_CTRL * MAX_JOINTS>;
/// Per span s: d^k N_{s+r} / d tau^k at its left end, index 36 s + 6 k + r.
var<workgroup> ders: array<f32, 36u * (MAX_VIA - 1u)>;
/// Scratch of the derivative tables, 36 floats per lane (ndu of Piegl & Tiller A2.3).
var<workgroup> ndu: array<f32, 36u * LANES>;
/// Per (span, joint): the span's integrals of qdd^2 and qddd^2.
var<workgroup> quad: array<vec2<f32>, (MAX_VIA - 1u) * MAX_JOINTS>;

/// Knot i of the clamped knot vector in physical time: [t_0] x 6, t_1 .. t_{m-1}, [t_m] x 6.
fn knot(i: i32, m: i32) -> f32 {
    return times[clamp(i - 5, 0, m)];
}

/// Values of the six B-splines N_{s}..N_{s+5} that can be nonzero at the left end of span s
/// (Cox-de Boor, Piegl & Tiller A2.2). N_{s+5} is 0 there.
fn basis_at_span_start(s: i32, m: i32) -> array<f32, 6> {
    let i = s + 5;
    let u = times[s];
    var n: array<f32, 6>;
    var left: array<f32, 6>;
    var right: array<f32, 6>;
    n[0] = 1.0;
    for (var j = 1; j <= 5; j++) {
        left[j] = u - knot(i + 1 - j, m);
        right[j] = knot(i + j, m) - u;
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

/// Derivatives d^k N_{s+r} / d tau^k (k, r = 0..5) at the left end of span s, in the local
/// coordinate tau = (t - t_s) / h (Piegl & Tiller A2.3 on knots shifted and scaled to the span,
/// which keeps float32 well conditioned), into `ders`; `lane` picks the scratch.
fn ders_at_span_start(s: i32, m: i32, lane: u32) {
    let i = s + 5;
    let t0 = times[s];
    let inv_h = 1.0 / (times[s + 1] - t0);
    let o = 36 * i32(lane); // ndu[j][r] is ndu[o + 6 j + r]
    let dt = 36 * s; // ders[k][r] is ders[dt + 6 k + r]
    // ndu: basis values (upper triangle incl. diagonal) and knot differences (lower).
    var left: array<f32, 6>;
    var right: array<f32, 6>;
    ndu[o] = 1.0;
    for (var j = 1; j <= 5; j++) {
        // Local knots (knot - t_s) / h: i + 1 - j to the left, i + j to the right.
        left[j] = 0.0 - (knot(i + 1 - j, m) - t0) * inv_h;
        right[j] = (knot(i + j, m) - t0) * inv_h;
        var saved = 0.0;
        for (var r = 0; r < j; r++) {
            ndu[o + 6 * j + r] = right[r + 1] + left[j - r];
            let temp = ndu[o + 6 * r + j - 1] / ndu[o + 6 * j + r];
            ndu[o + 6 * r + j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[o + 6 * j + j] = saved;
    }
    for (var j = 0; j <= 5; j++) {
        ders[dt + j] = ndu[o + 6 * j + 5];
    }
    var a: array<array<f32, 6>, 2>;
    for (var r = 0; r <= 5; r++) {
        var s1 = 0;
        var s2 = 1;
        a[0][0] = 1.0;
        for (var k = 1; k <= 5; k++) {
            var d = 0.0;
            let rk = r - k;
            let pk = 5 - k;
            if (r >= k) {
                a[s2][0] = a[s1][0] / ndu[o + 6 * (pk + 1) + rk];
                d = a[s2][0] * ndu[o + 6 * rk + pk];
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
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[o + 6 * (pk + 1) + rk + j];
                d += a[s2][j] * ndu[o + 6 * (rk + j) + pk];
            }
            if (r <= pk) {
                a[s2][k] = -a[s1][k - 1] / ndu[o + 6 * (pk + 1) + r];
                d += a[s2][k] * ndu[o + 6 * r + pk];
            }
            ders[dt + 6 * k + r] = d;
            let tmp = s1;
            s1 = s2;
            s2 = tmp;
        }
    }
    var f = 5.0;
    for (var k = 1; k <= 5; k++) {
        for (var j = 0; j <= 5; j++) {
            ders[dt + 6 * k + j] *= f;
        }
        f *= f32(5 - k);
    }
}

/// Solves joint j's collocation system (LU factors in `band`) in place in `ctrl`, after its
/// end control points from the via points and the boundary conditions.
fn solve_joint(j: u32, m: i32) {
    let nj = N_JOINTS;
    let nu = m - 1;
    // End control points from the boundary conditions (derivative control points
    // d1_i = 5 (c_{i+1} - c_i) / (u_{i+6} - u_{i+1}), d2_i = 4 (d1_{i+1} - d1_i) / (u_{i+6} - u_{i+2});
    // eq. 41 with its missing factor k - l + 1, see the errata).
    let h_start1 = knot(6, m) - knot(1, m);
    let h_start2 = knot(7, m) - knot(2, m);
    let h_end1 = knot(m + 9, m) - knot(m + 4, m);
    let h_end2 = knot(m + 8, m) - knot(m + 3, m);
    let bc0 = (u32(m) + 1u) * nj;
    let v0 = via[j];
    let vm = via[u32(m) * nj + j];
    let bc = vec4<f32>(via[bc0 + 4u * j], via[bc0 + 4u * j + 1u], via[bc0 + 4u * j + 2u], via[bc0 + 4u * j + 3u]);
    let c1 = v0 + bc.x * h_start1 / 5.0;
    let c2 = c1 + (bc.x + bc.y * h_start1 / 4.0) * h_start2 / 5.0;
    let c3_end = vm - bc.z * h_end1 / 5.0; // control point m + 3
    let c2_end = c3_end - (bc.z - bc.w * h_end1 / 4.0) * h_end2 / 5.0; // m + 2
    ctrl[j] = v0;
    ctrl[nj + j] = c1;
    ctrl[2u * nj + j] = c2;
    ctrl[u32(m + 2) * nj + j] = c2_end;
    ctrl[u32(m + 3) * nj + j] = c3_end;
    ctrl[u32(m + 4) * nj + j] = vm;
    // Unknown r is control point r + 3: forward then back substitution in place.
    for (var r = 0; r < nu; r++) {
        var acc = via[u32(r + 1) * nj + j];
        for (var e = 0; e < 5; e++) {
            let c = r + 1 + e;
            if (c < 3 || c > m + 1) {
                acc -= known[5 * r + e] * ctrl[u32(c) * nj + j];
            }
        }
        for (var d = 1; d <= 2; d++) {
            if (r - d >= 0) {
                acc -= band[5 * r + 2 - d] * ctrl[u32(r - d + 3) * nj + j];
            }
        }
        ctrl[u32(r + 3) * nj + j] = acc;
    }
    for (var r = nu - 1; r >= 0; r--) {
        var acc = ctrl[u32(r + 3) * nj + j];
        for (var e = 1; e <= 2; e++) {
            if (r + e < nu) {
                acc -= band[5 * r + 2 + e] * ctrl[u32(r + e + 3) * nj + j];
            }
        }
        ctrl[u32(r + 3) * nj + j] = acc / band[5 * r + 2];
    }
}

/// Taylor coefficients a_k = (d^k q / d tau^k)(0) / k! of joint j on span s into `coeffs` (row
/// `base`), and the span's integrals of qdd^2 and qddd^2 (4-point Gauss-Legendre on [0, 1]).
fn span_joint(s: i32, j: u32, base: u32) -> vec2<f32> {
    let nj = N_JOINTS;
    let h = times[s + 1] - times[s];
    let ih2 = 1.0 / (h * h);
    let ih3 = ih2 / h;
    var inv_fact = array<f32, 6>(1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0);
    var a: array<f32, 6>;
    for (var k = 0; k < 6; k++) {
        var v = 0.0;
        for (var r = 0; r < 6; r++) {
            v += ders[36 * s + 6 * k + r] * ctrl[u32(s + r) * nj + j];
        }
        a[k] = v * inv_fact[k];
        coeffs[base + 1u + 6u * j + u32(k)] = a[k];
    }
    var gl_x = array<f32, 4>(0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263);
    var gl_w = array<f32, 4>(0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269);
    var ia = 0.0;
    var ij = 0.0;
    for (var g = 0; g < 4; g++) {
        let tau = gl_x[g];
        let qdd = (2.0 * a[2] + tau * (6.0 * a[3] + tau * (12.0 * a[4] + tau * 20.0 * a[5]))) * ih2;
        let qddd = (6.0 * a[3] + tau * (24.0 * a[4] + tau * 60.0 * a[5])) * ih3;
        ia += gl_w[g] * qdd * qdd;
        ij += gl_w[g] * qddd * qddd;
    }
    return vec2<f32>(ia * h, ij * h);
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let m = i32(N_SPANS);
    let nj = N_JOINTS;
    let p = flat_workgroup(wg, nwg);
    if (p >= arrayLength(&x) / N_SPANS) {
        return;
    }
    let l = i32(lane);

    // Knot times (eq. 36-38): t_0 = 0, t_k = t_{k-1} + dt_k.
    if (lane == 0u) {
        times[0] = 0.0;
        for (var k = 0; k < m; k++) {
            times[k + 1] = times[k] + x[p * N_SPANS + u32(k)];
        }
    }
    workgroupBarrier();

    // Collocation matrix, row r = lane: row r interpolates via point r+1 at knot t_{r+1}
    // (nonzero B-splines N_{r+1}..N_{r+5}); unknown c is control point c + 3. Control points
    // 0..2 and m+2..m+4 follow from the via points at the ends and the boundary conditions;
    // their basis values go to `known` (the right-hand side).
    let nu = m - 1;
    if (l < nu) {
        let nb = basis_at_span_start(l + 1, m);
        for (var e = 0; e < 5; e++) {
            let c = l + 1 + e;
            let unknown = c >= 3 && c <= m + 1;
            band[5 * l + e] = select(0.0, nb[e], unknown);
            known[5 * l + e] = select(nb[e], 0.0, unknown);
        }
    }
    // Derivative table of span s = lane.
    if (l < m) {
        ders_at_span_start(l, m, lane);
    }
    workgroupBarrier();
    // LU without pivoting (collocation matrices of B-splines are totally positive, so this is
    // stable: de Boor & Pinkus 1977). Multipliers overwrite the sub-diagonals.
    if (lane == 0u) {
        for (var r = 0; r < nu; r++) {
            let piv = band[5 * r + 2];
            for (var d = 1; d <= 2; d++) {
                if (r + d < nu) {
                    let lm = band[5 * (r + d) + 2 - d] / piv;
                    band[5 * (r + d) + 2 - d] = lm;
                    for (var e = 1; e <= 2; e++) {
                        band[5 * (r + d) + 2 + e - d] -= lm * band[5 * r + 2 + e];
                    }
                }
            }
        }
    }
    workgroupBarrier();
    if (lane < nj) {
        solve_joint(lane, m);
    }
    workgroupBarrier();

    // Per (span, joint): Taylor coefficients and quadrature.
    let pairs = N_SPANS * nj;
    for (var i = lane; i < pairs; i += LANES) {
        let s = i / nj;
        let j = i - s * nj;
        let base = (p * N_SPANS + s) * coeff_stride();
        if (j == 0u) {
            coeffs[base] = times[s + 1u] - times[s];
        }
        quad[i] = span_joint(i32(s), j, base);
    }
    workgroupBarrier();
    if (lane == 0u) {
        let total = times[m];
        var s2 = 0.0;
        var s3 = 0.0;
        for (var j = 0u; j < nj; j++) {
            var acc2 = 0.0;
            var jerk2 = 0.0;
            for (var s = 0u; s < N_SPANS; s++) {
                acc2 += quad[s * nj + j].x;
                jerk2 += quad[s * nj + j].y;
            }
            s2 += sqrt(acc2 / total);
            s3 += sqrt(jerk2 / total);
        }
        let o = p * out_stride();
        out_rows[o] = total;
        out_rows[o + 1u] = s2;
        out_rows[o + 2u] = s3;
    }
}
