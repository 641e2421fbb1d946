// Stage 2, one thread per (particle, knot span): samples q, qd, qdd of every joint at
// tau = k / S (k = 0..=S) of the span from the Taylor coefficients of stage 1, the joint torques
// by recursive Newton-Euler in modified DH (paper eq. 24-32; rigid body plus the optional
// armature G^2 Jm qdd), and the span's maxima of |q|, |qd|, |qdd|, |tau| per joint. Kinematic
// maxima are refined by the vertex of the parabola through three consecutive samples wherever
// that parabola is concave with its vertex inside the three samples (O((h/S)^3) error); torque
// maxima by successive parabolic interpolation on the true torque from the best sample, as the
// CPU does (REFINE_STEPS Newton-Euler calls per joint and span, plus three to start it when the
// best sample is not the centre of a concave window).
//
// Every loop over joints runs to the constant MAX_JOINTS with an `if (j < n)` guard, and every
// private array is indexed by the loop variable alone, so that compilers unroll the loops and
// keep the arrays in registers (a private array indexed at run time becomes, on some drivers,
// e.g. Mesa's llvmpipe, a chain of selects over all its elements: two orders of magnitude
// slower).
//
// CPU twin: crate::robot::rne and the constraint maxima of
// crate::problem::trajectory::TrajectoryProblem.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> links: array<Link>;
/// Per (particle, span), written by spline_solve.wgsl.
@group(0) @binding(2) var<storage, read> coeffs: array<f32>;
/// Per (particle, span): 4 n maxima ordered [|q| j1..n, |qd| .., |qdd| .., |tau| ..].
@group(0) @binding(3) var<storage, read_write> partial: array<f32>;

/// Kinematic state of the chain at one sample.
var<private> q: array<f32, MAX_JOINTS>;
var<private> qd: array<f32, MAX_JOINTS>;
var<private> qdd: array<f32, MAX_JOINTS>;
var<private> tau: array<f32, MAX_JOINTS>;
/// Newton-Euler scratch: cos/sin of theta_i, net force F_i and moment N_i of link i (frame {i}).
var<private> ct: array<f32, MAX_JOINTS>;
var<private> st: array<f32, MAX_JOINTS>;
var<private> force: array<vec3<f32>, MAX_JOINTS>;
var<private> moment: array<vec3<f32>, MAX_JOINTS>;

/// R^T v: a vector of frame {i-1} expressed in frame {i}, R = RotX(alpha) RotZ(theta).
fn rot_t(ca: f32, sa: f32, c: f32, s: f32, v: vec3<f32>) -> vec3<f32> {
    let w1 = ca * v.y + sa * v.z;
    return vec3<f32>(c * v.x + s * w1, -s * v.x + c * w1, -sa * v.y + ca * v.z);
}

/// R v: a vector of frame {i} expressed in frame {i-1}.
fn rot(ca: f32, sa: f32, c: f32, s: f32, v: vec3<f32>) -> vec3<f32> {
    let w0 = c * v.x - s * v.y;
    let w1 = s * v.x + c * v.y;
    return vec3<f32>(w0, ca * w1 - sa * v.z, sa * w1 + ca * v.z);
}

/// Origin of frame {i} in frame {i-1}: TransX(a) RotX(alpha) TransZ(d).
fn origin(l: Link) -> vec3<f32> {
    return vec3<f32>(l.dh.z, -l.dh.y * l.dh.w, l.dh.x * l.dh.w);
}

/// Inertia tensor about the centre of mass times v.
fn inertia_mul(l: Link, v: vec3<f32>) -> vec3<f32> {
    let d = l.inertia_diag;
    let o = l.inertia_off; // Ixy, Iyz, Ixz
    return vec3<f32>(
        d.x * v.x + o.x * v.y + o.z * v.z,
        o.x * v.x + d.y * v.y + o.y * v.z,
        o.z * v.x + o.y * v.y + d.z * v.z,
    );
}

/// Joint torques tau [N m] for the state (q, qd, qdd), recursive Newton-Euler, modified DH.
/// Base: omega = omegad = 0, linear acceleration -gravity (gravity enters as a base acceleration).
fn newton_euler(n: u32) {
    var w = vec3<f32>(0.0);
    var wd = vec3<f32>(0.0);
    var vd = -params.gravity.xyz;
    let z = vec3<f32>(0.0, 0.0, 1.0);
    for (var i = 0u; i < MAX_JOINTS; i++) {
        if (i >= n) {
            continue;
        }
        let l = links[i];
        let th = q[i] + l.offset_mass.x;
        ct[i] = cos(th);
        st[i] = sin(th);
        let ca = l.dh.x;
        let sa = l.dh.y;
        let p = origin(l);
        let w_prev_i = rot_t(ca, sa, ct[i], st[i], w);
        vd = rot_t(ca, sa, ct[i], st[i], cross(wd, p) + cross(w, cross(w, p)) + vd);
        wd = rot_t(ca, sa, ct[i], st[i], wd) + cross(w_prev_i, qd[i] * z) + qdd[i] * z;
        w = w_prev_i + qd[i] * z;
        let c = l.com.xyz;
        let vc = cross(wd, c) + cross(w, cross(w, c)) + vd;
        force[i] = l.offset_mass.y * vc;
        moment[i] = inertia_mul(l, wd) + cross(w, inertia_mul(l, w));
    }
    var f = vec3<f32>(0.0);
    var nn = vec3<f32>(0.0);
    for (var ii = 0u; ii < MAX_JOINTS; ii++) {
        let i = MAX_JOINTS - 1u - ii;
        if (i >= n) {
            continue;
        }
        let l = links[i];
        var f_next = vec3<f32>(0.0);
        var n_next = vec3<f32>(0.0);
        var p_next = vec3<f32>(0.0);
        if (i + 1u < n) {
            let ln = links[i + 1u];
            f_next = rot(ln.dh.x, ln.dh.y, ct[i + 1u], st[i + 1u], f);
            n_next = rot(ln.dh.x, ln.dh.y, ct[i + 1u], st[i + 1u], nn);
            p_next = origin(ln);
        }
        f = f_next + force[i];
        nn = moment[i] + n_next + cross(l.com.xyz, force[i]) + cross(p_next, f_next);
        tau[i] = nn.z + l.offset_mass.z * qdd[i];
    }
}

/// Running maxima over the samples of one span, quantity `kind * MAX_JOINTS + j` (kind: 0 angle,
/// 1 velocity, 2 acceleration, 3 torque), and the two previous samples of each.
var<private> best: array<f32, 4u * MAX_JOINTS>;
var<private> prev1: array<f32, 4u * MAX_JOINTS>;
var<private> prev2: array<f32, 4u * MAX_JOINTS>;
/// Per joint: the best score of a sampled local maximum of |tau| (the vertex of the parabola
/// through it and its neighbours, or the sample) and the index of that sample.
var<private> best_score: array<f32, MAX_JOINTS>;
var<private> best_k: array<u32, MAX_JOINTS>;
/// Per joint: |tau| at best_k - 1, best_k, best_k + 1 when the best score came from a window
/// (w = 1), so the refinement need not recompute them.
var<private> best_window: array<vec4<f32>, MAX_JOINTS>;

/// Successive parabolic steps on the true |tau_j| after the sampling.
const REFINE_STEPS: u32 = 3u;

/// Feeds |value| of kinematic quantity `qi` at sample k: the running maximum, raised to the
/// vertex of the parabola through the last three samples where that parabola is concave with
/// its vertex between them (the kinematics are quintics on the span, smooth at this scale).
fn track(qi: u32, value: f32, k: u32) {
    let a = abs(value);
    if (k == 0u) {
        best[qi] = a;
    } else {
        best[qi] = max(best[qi], a);
        if (k >= 2u) {
            let a0 = prev2[qi];
            let a1 = prev1[qi];
            let d = a0 - 2.0 * a1 + a;
            if (d < 0.0 && abs(a0 - a) <= -2.0 * d) {
                best[qi] = max(best[qi], a1 - 0.125 * (a - a0) * (a - a0) / d);
            }
        }
    }
    prev2[qi] = prev1[qi];
    prev1[qi] = a;
}

/// q, qd, qdd of every joint at local time t in [0, 1] of the span whose coefficients start at
/// `base` (h = span length [s]).
fn state_at(base: u32, n: u32, t: f32, ih: f32) {
    let ih2 = ih * ih;
    for (var j = 0u; j < MAX_JOINTS; j++) {
        if (j >= n) {
            continue;
        }
        let c = base + 1u + 6u * j;
        let a0 = coeffs[c];
        let a1 = coeffs[c + 1u];
        let a2 = coeffs[c + 2u];
        let a3 = coeffs[c + 3u];
        let a4 = coeffs[c + 4u];
        let a5 = coeffs[c + 5u];
        q[j] = a0 + t * (a1 + t * (a2 + t * (a3 + t * (a4 + t * a5))));
        qd[j] = (a1 + t * (2.0 * a2 + t * (3.0 * a3 + t * (4.0 * a4 + t * 5.0 * a5)))) * ih;
        qdd[j] = (2.0 * a2 + t * (6.0 * a3 + t * (12.0 * a4 + t * 20.0 * a5))) * ih2;
    }
}

/// Torques at local time t; every joint's torque maximum takes the true values; returns
/// |tau_jr|.
fn torque_at(base: u32, n: u32, t: f32, ih: f32, jr: u32) -> f32 {
    state_at(base, n, t, ih);
    newton_euler(n);
    for (var j = 0u; j < MAX_JOINTS; j++) {
        if (j < n) {
            best[3u * MAX_JOINTS + j] = max(best[3u * MAX_JOINTS + j], abs(tau[j]));
        }
    }
    return abs(tau[jr]);
}

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n_joints;
    let n_rows = arrayLength(&partial) / partial_stride(n);
    let row = gid.x; // particle * m + span
    if (row >= n_rows) {
        return;
    }
    let base = row * params.coeff_stride;
    let ih = 1.0 / coeffs[base];
    let ns = params.samples_per_span;
    let inv_ns = 1.0 / f32(ns);
    for (var k = 0u; k <= ns; k++) {
        state_at(base, n, f32(k) * inv_ns, ih);
        newton_euler(n);
        for (var j = 0u; j < MAX_JOINTS; j++) {
            if (j >= n) {
                continue;
            }
            track(j, q[j], k);
            track(MAX_JOINTS + j, qd[j], k);
            track(2u * MAX_JOINTS + j, qdd[j], k);
            let qi = 3u * MAX_JOINTS + j;
            let a = abs(tau[j]);
            if (k == 0u || a > best_score[j]) {
                best_score[j] = a;
                best_k[j] = k;
                best_window[j].w = 0.0;
            }
            if (k >= 2u) {
                let a0 = prev2[qi];
                let a1 = prev1[qi];
                let d = a0 - 2.0 * a1 + a;
                if (a1 >= a0 && a1 >= a && d < 0.0) {
                    let score = a1 - 0.125 * (a - a0) * (a - a0) / d;
                    if (score > best_score[j]) {
                        best_score[j] = score;
                        best_k[j] = k - 1u;
                        best_window[j] = vec4<f32>(a0, a1, a, 1.0);
                    }
                }
            }
            best[qi] = select(max(best[qi], a), a, k == 0u);
            prev2[qi] = prev1[qi];
            prev1[qi] = a;
        }
    }
    // Torque maxima: successive parabolic interpolation on the true |tau_j| from the best-scoring
    // sampled local maximum and its neighbours (the CPU's rule) (kept inside the span; a maximum at a span end is a sample of both
    // spans that share it, or refined by the neighbour span). Every value taken is a true
    // |tau(t)|, so the result never exceeds the continuous maximum.
    for (var jr = 0u; jr < n; jr++) {
        let kc = clamp(best_k[jr], 1u, ns - 1u);
        var x = vec3<f32>(f32(kc - 1u), f32(kc), f32(kc + 1u)) * inv_ns;
        var f = best_window[jr].xyz;
        if (best_window[jr].w == 0.0) {
            f = vec3<f32>(
                torque_at(base, n, x.x, ih, jr),
                torque_at(base, n, x.y, ih, jr),
                torque_at(base, n, x.z, ih, jr),
            );
        }
        for (var step = 0u; step < REFINE_STEPS; step++) {
            // Vertex of the parabola through the three points (x sorted ascending).
            let d10 = (f.y - f.x) / (x.y - x.x);
            let d21 = (f.z - f.y) / (x.z - x.y);
            let curv = (d21 - d10) / (x.z - x.x);
            if (!(curv < 0.0)) {
                break;
            }
            let xs = 0.5 * (x.x + x.y) - d10 / (2.0 * curv);
            if (!(xs > 0.0 && xs < 1.0) || xs == x.x || xs == x.y || xs == x.z) {
                break;
            }
            let fs = torque_at(base, n, xs, ih, jr);
            // Keep the three best points, sorted.
            var lo = 0u;
            if (f.y < f[lo]) {
                lo = 1u;
            }
            if (f.z < f[lo]) {
                lo = 2u;
            }
            if (fs <= f[lo]) {
                break;
            }
            x[lo] = xs;
            f[lo] = fs;
            if (x.x > x.y) {
                x = vec3<f32>(x.y, x.x, x.z);
                f = vec3<f32>(f.y, f.x, f.z);
            }
            if (x.y > x.z) {
                x = vec3<f32>(x.x, x.z, x.y);
                f = vec3<f32>(f.x, f.z, f.y);
            }
            if (x.x > x.y) {
                x = vec3<f32>(x.y, x.x, x.z);
                f = vec3<f32>(f.y, f.x, f.z);
            }
        }
    }
    let o = row * partial_stride(n);
    for (var kind = 0u; kind < 4u; kind++) {
        for (var j = 0u; j < MAX_JOINTS; j++) {
            if (j < n) {
                partial[o + kind * n + j] = best[kind * MAX_JOINTS + j];
            }
        }
    }
}
