// Stage 3, one invocation per (particle, joint), LANES / N_JOINTS particles per workgroup:
//   * the CPU's torque refinement (crate::trajectory::torque_maxima::torque_maxima_into):
//     REFINE_STEPS parabolic steps on the bracket of the joint's best sampled peak, one
//     Newton-Euler call each, then the error bound's branch and bound (torque_bound::
//     IntervalSearch) on the joint's candidate intervals from sample_rne.wgsl, in order of
//     decreasing bound, depth first, each open piece split at the maximiser of its bound with
//     one Newton-Euler call until no piece's bound exceeds the maximum found times (1 + tol).
//     At most EVALUATION_BUDGET calls per (particle, joint) and STACK_DEPTH open pieces per
//     candidate: a piece left for either, and stage 2's overflow bound, are reported instead
//     of the maximum where they exceed it by more than the tolerance (an over-estimate, on
//     the safe side of the limit check). Every call's torques count for every joint's
//     maximum, merged across the particle's invocations through workgroup memory;
//   * the exact maxima of |q|, |qd|, |qdd| of the joint by the CPU's root method
//     (crate::trajectory::kinematic_maxima::kinematic_maxima_into: closed-form roots of the
//     jerk, then safeguarded Newton on the monotone pieces of qdd and then of qd);
//   * the constraint values g = max / limit - 1 (eq. 48), ordered [angle j1..n, velocity ..,
//     acceleration .., torque ..].
//
// f64 reference: crate::trajectory (torque_maxima_into, kinematic_maxima_into).

/// Per (particle, span), written by spline_solve.wgsl.
@group(0) @binding(2) var<storage, read> coeffs: array<f32>;
/// Per (particle, joint), written by sample_rne.wgsl (its layout is described there).
@group(0) @binding(3) var<storage, read> peaks: array<vec4<f32>>;
/// Per joint: angle [rad], velocity [rad/s], acceleration [rad/s^2], torque [N m] limits.
@group(0) @binding(4) var<storage, read> limits: array<vec4<f32>>;
/// This batch's output rows (objectives from spline_solve.wgsl, constraints here).
@group(0) @binding(5) var<storage, read_write> out_rows: array<f32>;

/// Open pieces of the branch and bound, STACK_DEPTH per invocation (slot d of `lane` at
/// d LANES + lane): local times tau_a, tau_b of the candidate's span and signed tau_j there.
var<workgroup> pieces: array<vec4<f32>, STACK_DEPTH * LANES>;

/// Most Newton steps of one root search (a bisection halves the bracket: 40 reach float32
/// resolution from any start).
const ROOT_STEPS: u32 = 40u;

/// Coefficient row of span `span` of particle `p`.
fn row(p: u32, span: u32) -> u32 {
    return (p * N_SPANS + span) * coeff_stride();
}

/// Taylor coefficients a0..a2 (xyz of .lo) and a3..a5 of joint j in the row at `base`.
struct Quintic {
    lo: vec3<f32>,
    hi: vec3<f32>,
}

fn quintic(base: u32, j: u32) -> Quintic {
    let c = base + 1u + 6u * j;
    return Quintic(
        vec3<f32>(coeffs[c], coeffs[c + 1u], coeffs[c + 2u]),
        vec3<f32>(coeffs[c + 3u], coeffs[c + 4u], coeffs[c + 5u]),
    );
}

/// Torques at local time t of span `span` of particle p into `lane`'s slot 0; returns tau_j
/// [N m] (signed).
fn torque_at(p: u32, span: u32, t: f32, lane: u32, j: u32) -> f32 {
    let base = row(p, span);
    let ih = 1.0 / coeffs[base];
    for (var jj = 0u; jj < N_JOINTS; jj++) {
        let a = quintic(base, jj);
        put_joint_state(jj, lane, a.lo, a.hi, t, ih);
    }
    newton_euler(lane);
    return rne[rs(j, 0u, lane)];
}

/// Folds every joint's |tau| of `lane`'s last Newton-Euler call into `cand`.
fn take_torques(lane: u32, cand: ptr<function, array<f32, MAX_JOINTS>>) {
    for (var jj = 0u; jj < N_JOINTS; jj++) {
        (*cand)[jj] = max((*cand)[jj], abs(rne[rs(jj, 0u, lane)]));
    }
}

/// REFINE_STEPS parabolic steps (Bracket::vertex, Bracket::step) on the bracket of joint j's
/// best sampled peak, from the peak rows at o.
fn polish(p: u32, j: u32, lane: u32, o: u32, cand: ptr<function, array<f32, MAX_JOINTS>>) {
    let geo = peaks[o + 2u];
    let lengths = peaks[o + 3u];
    var x = vec3<f32>(-lengths.x, 0.0, lengths.y);
    var f = peaks[o + 1u].xyz;
    for (var step = 0u; step < REFINE_STEPS; step++) {
        // Bracket::vertex: the vertex strictly inside the bracket and not its middle.
        let v = parabola_vertex(x, f);
        let xv = v.x;
        if (v.y == 0.0 || !(xv > x.x && xv < x.z && xv != x.y)) {
            break;
        }
        // The peak's sample is at geo.y in span geo.x, and at geo.w in span geo.z.
        var span = u32(geo.z);
        var t = geo.w;
        if (xv < 0.0) {
            span = u32(geo.x);
            t = geo.y;
        }
        let fv = abs(torque_at(p, span, t + xv / coeffs[row(p, span)], lane, j));
        take_torques(lane, cand);
        // Bracket::step: keep a bracket around the peak.
        if (xv < x.y) {
            if (fv >= f.y) {
                x = vec3<f32>(x.x, xv, x.y);
                f = vec3<f32>(f.x, fv, f.y);
            } else {
                x = vec3<f32>(xv, x.y, x.z);
                f = vec3<f32>(fv, f.y, f.z);
            }
        } else if (fv >= f.y) {
            x = vec3<f32>(x.y, xv, x.z);
            f = vec3<f32>(f.y, fv, f.z);
        } else {
            x = vec3<f32>(x.x, x.y, xv);
            f = vec3<f32>(f.x, f.y, fv);
        }
    }
}

/// The error bound's branch and bound on joint j's candidates in the peak rows at o, from the
/// maximum |tau_j| found so far `start` [N m]: returns the maximum found, or the largest bound
/// left unresolved where it exceeds that times (1 + tol).
fn bound_search(
    p: u32,
    j: u32,
    lane: u32,
    o: u32,
    start: f32,
    cand: ptr<function, array<f32, MAX_JOINTS>>,
) -> f32 {
    let head = peaks[o];
    let tol1 = 1.0 + params.torque.x;
    var best = start;
    var unresolved = head.z;
    var evals = 0u;
    for (var ci = 0u; ci < u32(head.w); ci++) {
        let c0 = peaks[o + 4u + 2u * ci];
        let c1 = peaks[o + 5u + 2u * ci];
        let span = u32(c0.x);
        let h = coeffs[row(p, span)];
        pieces[lane] = vec4<f32>(c0.y, c0.z, c1.x, c1.y);
        var sp = 1u;
        // Each pass closes a piece or splits one (at most EVALUATION_BUDGET splits).
        for (var it = 0u; it <= 2u * EVALUATION_BUDGET && sp > 0u; it++) {
            sp -= 1u;
            let q = pieces[sp * LANES + lane];
            let w = (q.y - q.x) * h;
            let b = interval_bound(w, q.z, q.w, c0.w);
            // Also drops a NaN bound (a non-finite torque: the result is poisoned anyway).
            if (!(b > best * tol1)) {
                continue;
            }
            let x = q.x + split_offset(w, q.z, q.w, c0.w) / h;
            if (evals >= EVALUATION_BUDGET || !(x > q.x && x < q.y) || sp + 2u > STACK_DEPTH) {
                // Out of budget or stack, or a piece too narrow to split in float32.
                unresolved = max(unresolved, b);
                continue;
            }
            evals += 1u;
            let v = torque_at(p, span, x, lane, j);
            take_torques(lane, cand);
            best = max(best, abs(v));
            let left = vec4<f32>(q.x, x, q.z, v);
            let right = vec4<f32>(x, q.y, v, q.w);
            // The piece with the larger bound is looked at first (the left one of equal bounds).
            let bl = interval_bound((x - q.x) * h, q.z, v, c0.w);
            let br = interval_bound((q.y - x) * h, v, q.w, c0.w);
            var first = left;
            var second = right;
            if (br > bl) {
                first = right;
                second = left;
            }
            pieces[sp * LANES + lane] = second;
            pieces[(sp + 1u) * LANES + lane] = first;
            sp += 2u;
        }
    }
    if (unresolved > best * tol1) {
        return unresolved;
    }
    return best;
}

/// (value, derivative) of the derivative of order `order` (1: q', 2: q'') of the quintic at t.
fn deriv(a: Quintic, order: u32, t: f32) -> vec2<f32> {
    let d1 = a.lo.y + t * (2.0 * a.lo.z + t * (3.0 * a.hi.x + t * (4.0 * a.hi.y + t * 5.0 * a.hi.z)));
    let d2 = 2.0 * a.lo.z + t * (6.0 * a.hi.x + t * (12.0 * a.hi.y + t * 20.0 * a.hi.z));
    let d3 = 6.0 * a.hi.x + t * (24.0 * a.hi.y + t * 60.0 * a.hi.z);
    if (order == 1u) {
        return vec2<f32>(d1, d2);
    }
    return vec2<f32>(d2, d3);
}

/// Roots of a t^2 + b t + c inside (0, 1), ascending, in .xy; .z the count.
fn quadratic_roots_in(a: f32, b: f32, c: f32) -> vec3<f32> {
    var r = vec3<f32>(0.0);
    var n = 0u;
    var cand = vec2<f32>(-1.0, -1.0);
    if (a == 0.0) {
        if (b != 0.0) {
            cand.x = -c / b;
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if (disc >= 0.0) {
            let q = -0.5 * (b + select(-1.0, 1.0, b >= 0.0) * sqrt(disc));
            if (q != 0.0) {
                let r1 = q / a;
                let r2 = c / q;
                cand = vec2<f32>(min(r1, r2), max(r1, r2));
                if (cand.y == cand.x) {
                    cand.y = -1.0;
                }
            }
        }
    }
    if (cand.x > 0.0 && cand.x < 1.0) {
        r.x = cand.x;
        n = 1u;
    }
    if (cand.y > 0.0 && cand.y < 1.0) {
        if (n == 0u) {
            r.x = cand.y;
        } else {
            r.y = cand.y;
        }
        n += 1u;
    }
    r.z = f32(n);
    return r;
}

/// A root of derivative `order` in [lo, hi], where its values fa, fb have opposite signs:
/// Newton steps, bisection whenever a step leaves the bracket.
fn bracketed_root(a: Quintic, order: u32, lo: f32, hi: f32, fa: f32, fb: f32) -> f32 {
    var l = lo;
    var r = hi;
    let tol = 1e-6 * (hi - lo);
    var x = l - fa * (r - l) / (fb - fa);
    if (!(x > l && x < r)) {
        x = 0.5 * (l + r);
    }
    for (var it = 0u; it < ROOT_STEPS; it++) {
        let d = deriv(a, order, x);
        if (d.x == 0.0) {
            return x;
        }
        if ((d.x > 0.0) == (fa > 0.0)) {
            l = x;
        } else {
            r = x;
        }
        let newton = x - d.x / d.y;
        var next = 0.5 * (l + r);
        if (newton > l && newton < r) {
            next = newton;
        }
        if (abs(next - x) <= tol || r - l <= tol) {
            return next;
        }
        x = next;
    }
    return x;
}

/// Rounding level of derivative `order` on [0, 1]: 16 eps(f32) times the sum of the absolute
/// values of its coefficients.
fn rounding_level(a: Quintic, order: u32) -> f32 {
    var s = 0.0;
    if (order == 1u) {
        s = abs(a.lo.y) + 2.0 * abs(a.lo.z) + 3.0 * abs(a.hi.x) + 4.0 * abs(a.hi.y) + 5.0 * abs(a.hi.z);
    } else {
        s = 2.0 * abs(a.lo.z) + 6.0 * abs(a.hi.x) + 12.0 * abs(a.hi.y) + 20.0 * abs(a.hi.z);
    }
    return 16.0 * 1.1920929e-7 * s;
}

/// Up to 4 roots of derivative `order` on [0, 1], monotone between consecutive `breaks[0..nb]`
/// (0 first, 1 last); a break where the derivative is within rounding of zero is a root.
/// Returns the roots and, in `count`, how many.
struct Roots {
    r: array<f32, 4>,
    count: u32,
}

fn monotone_roots(a: Quintic, order: u32, breaks: array<f32, 6>, nb: u32, cap: u32) -> Roots {
    var out = Roots(array<f32, 4>(0.0, 0.0, 0.0, 0.0), 0u);
    let zero = rounding_level(a, order);
    var fa = deriv(a, order, breaks[0]).x;
    for (var w = 1u; w < 6u; w++) {
        if (w < nb) {
            let fb = deriv(a, order, breaks[w]).x;
            if (out.count < cap) {
                if (abs(fa) <= zero) {
                    out.r[out.count] = breaks[w - 1u];
                    out.count += 1u;
                } else if ((fa > 0.0) != (fb > 0.0) && abs(fb) > zero) {
                    out.r[out.count] = bracketed_root(a, order, breaks[w - 1u], breaks[w], fa, fb);
                    out.count += 1u;
                }
            }
            fa = fb;
        }
    }
    if (out.count < cap && abs(fa) <= zero) {
        out.r[out.count] = breaks[nb - 1u];
        out.count += 1u;
    }
    return out;
}

/// Offers the quintic's (|q|, |q'| / h, |q''| / h^2) at t to the maxima `m`.
fn offer(a: Quintic, t: f32, ih: f32, m: vec3<f32>) -> vec3<f32> {
    let q = a.lo.x + t * (a.lo.y + t * (a.lo.z + t * (a.hi.x + t * (a.hi.y + t * a.hi.z))));
    let d = deriv(a, 1u, t);
    return max(m, abs(vec3<f32>(q, d.x * ih, d.y * ih * ih)));
}

/// Exact maxima of |q| [rad], |qd| [rad/s], |qdd| [rad/s^2] of joint j of particle p.
fn kinematic_maxima(p: u32, j: u32) -> vec3<f32> {
    var m = vec3<f32>(0.0);
    for (var span = 0u; span < N_SPANS; span++) {
        let base = row(p, span);
        let ih = 1.0 / coeffs[base];
        let a = quintic(base, j);
        m = offer(a, 0.0, ih, m);
        m = offer(a, 1.0, ih, m);
        // Critical points of q'': roots of q''' (quadratic).
        let r3 = quadratic_roots_in(60.0 * a.hi.z, 24.0 * a.hi.y, 6.0 * a.hi.x);
        let n3 = u32(r3.z);
        var breaks = array<f32, 6>(0.0, r3.x, r3.y, 1.0, 1.0, 1.0);
        breaks[n3 + 1u] = 1.0;
        let r2 = monotone_roots(a, 2u, breaks, n3 + 2u, 3u);
        var breaks1 = array<f32, 6>(0.0, 1.0, 1.0, 1.0, 1.0, 1.0);
        for (var i = 0u; i < 3u; i++) {
            if (i < r2.count) {
                breaks1[i + 1u] = r2.r[i];
            }
        }
        breaks1[r2.count + 1u] = 1.0;
        let r1 = monotone_roots(a, 1u, breaks1, r2.count + 2u, 4u);
        for (var i = 0u; i < 2u; i++) {
            if (i < n3) {
                m = offer(a, r3[i], ih, m);
            }
        }
        for (var i = 0u; i < 3u; i++) {
            if (i < r2.count) {
                m = offer(a, r2.r[i], ih, m);
            }
        }
        for (var i = 0u; i < 4u; i++) {
            if (i < r1.count) {
                m = offer(a, r1.r[i], ih, m);
            }
        }
    }
    return m;
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let per_group = LANES / N_JOINTS;
    let slot = lane / N_JOINTS;
    let j = lane - slot * N_JOINTS;
    let p = flat_workgroup(wg, nwg) * per_group + slot;
    let live = slot < per_group && p < arrayLength(&peaks) / (peak_vecs() * N_JOINTS);

    // Refinement of joint j; `cand` collects every joint's |tau| at the points evaluated.
    var cand: array<f32, MAX_JOINTS>;
    var pk = vec4<f32>(0.0);
    if (live) {
        let o = (p * N_JOINTS + j) * peak_vecs();
        pk = peaks[o];
        if (pk.y >= 0.0) {
            polish(p, j, lane, o, &cand);
        }
        let found = bound_search(p, j, lane, o, max(pk.x, cand[j]), &cand);
        cand[j] = max(cand[j], found);
    }
    // Each lane wrote only its own column so far: no barrier needed before slot 1.
    for (var jj = 0u; jj < N_JOINTS; jj++) {
        rne[rs(jj, 1u, lane)] = cand[jj];
    }
    workgroupBarrier();
    if (live) {
        var tmax = pk.x;
        for (var other = 0u; other < N_JOINTS; other++) {
            tmax = max(tmax, rne[rs(j, 1u, slot * N_JOINTS + other)]);
        }
        let km = kinematic_maxima(p, j);
        let lim = limits[j];
        let o = p * out_stride() + 3u + j;
        out_rows[o] = km.x / lim.x - 1.0;
        out_rows[o + N_JOINTS] = km.y / lim.y - 1.0;
        out_rows[o + 2u * N_JOINTS] = km.z / lim.z - 1.0;
        out_rows[o + 3u * N_JOINTS] = tmax / lim.w - 1.0;
    }
}
