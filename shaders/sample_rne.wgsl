// Stage 2, one workgroup per particle, one invocation per torque sample: the samples laid out
// as on the CPU (crate::trajectory::TorqueSampling: K per span at tau = i / K, then the end
// point t_m, and more in a span whose joints sweep fast: torque_bound::resolved_per_span), one
// Newton-Euler call per invocation and sample, and per joint
//   * the maximum of the sampled |tau_j|,
//   * the best-scoring sampled peak (crate::trajectory::torque_maxima: the vertex of the
//     parabola through a local maximum and its neighbours; the earliest of equal scores) with
//     its bracket, for refine.wgsl to polish, by workgroup-memory tree reductions, and
//   * the candidate intervals of the error bound (crate::trajectory::torque_bound): every
//     sample interval whose bound on |tau_j|, from the curvature estimate S max(|D2|) of the
//     second differences at its ends, exceeds the running maximum times (1 + tol), for
//     refine.wgsl's branch and bound. At most MAX_CANDIDATES per joint: when more qualify,
//     those with the smallest bounds are dropped and the largest bound dropped is kept (the
//     overflow bound), which refine.wgsl reports where it stays unresolved.
//
// The particle's span coefficients (vec4s from spline_solve.wgsl) are staged in workgroup
// memory first, packed (wco), then the sample intervals of each span (off). The samples are
// taken LANES at a time in chunks that overlap by three samples: chunk c holds samples
// c STRIDE .. c STRIDE + LANES - 1, scores the peaks of its lanes 1..STRIDE and bounds the
// intervals [k, k + 1] starting there (and the first interval, in chunk 0), whose second
// differences at both ends lie inside the chunk.
//
// Peak buffer, peak_vecs() vec4 per (particle, joint):
//   0: sampled max |tau_j| [N m], best peak's score [N m] (-1: none), overflow bound [N m]
//      (0: none), number of candidates
//   1: |tau_j| at the samples before, at and after the peak [N m], 0
//   2: the peak's sample as (span, local time) of the interval before it and of the one after
//      it: span_l, tau in span_l, span_r, tau in span_r
//   3: lengths [s] of those intervals, 0, 0
//   4 + 2 i, 5 + 2 i: candidate i, in order of decreasing bound: (span, tau_a, tau_b, curvature
//      bound M [N m/s^2]) and (signed tau_j at tau_a and tau_b [N m], its bound [N m], 0)
//
// CPU twin: crate::eval::gpu::twin::TwinProblem::sample_rne. f64 reference:
// crate::trajectory::torque_maxima::torque_maxima_into (the sampling pass).

/// Per (particle, span, joint), written by spline_solve.wgsl (its layout is described there).
@group(0) @binding(2) var<storage, read> coeffs: array<vec4<f32>>;
/// Per (particle, joint), the layout above.
@group(0) @binding(3) var<storage, read_write> peaks: array<vec4<f32>>;

/// The particle's coefficients, packed: per span its length h [s], then per joint a0..a5
/// (coeff_stride() floats per span).
var<workgroup> wco: array<f32, (MAX_VIA - 1u) * (1u + 6u * MAX_JOINTS)>;
/// Index of the first sample of each span, then of the end point t_m: span s has
/// off[s + 1] - off[s] sample intervals.
var<workgroup> off: array<u32, MAX_VIA>;
/// Samples of the particle: off[N_SPANS] + 1.
var<workgroup> n_total: u32;
/// Length [s] of the sample intervals of each span.
var<workgroup> gap: array<f32, MAX_VIA - 1u>;
/// Per joint: the best peak so far (score [N m], sample index, |tau| at the bracket's samples).
var<workgroup> best_score: array<f32, MAX_JOINTS>;
var<workgroup> best_k: array<f32, MAX_JOINTS>;
var<workgroup> best_f: array<vec4<f32>, MAX_JOINTS>;

/// Floats per span in `wco`: h, then 6 Taylor coefficients per joint.
fn coeff_stride() -> u32 {
    return 1u + 6u * N_JOINTS;
}

/// New samples per chunk.
const STRIDE: u32 = LANES - 3u;

/// Sample intervals of span s (torque_bound::resolved_per_span): SAMPLES_PER_SPAN, or
/// ceil(sweep / RESOLVED_SWEEP) where the sweep [rad] is the sum over the joints of the
/// Bernstein bounds of |dq/dtau| on the span, at most MAX_RESOLVED_PER_SPAN.
fn resolved_per_span(s: u32) -> u32 {
    let base = s * coeff_stride();
    var sweep = 0.0;
    for (var j = 0u; j < N_JOINTS; j++) {
        let c = base + 1u + 6u * j;
        // dq/dtau = b0 + b1 tau + ... + b4 tau^4; its Bernstein coefficients on [0, 1].
        let b0 = wco[c + 1u];
        let b1 = 2.0 * wco[c + 2u];
        let b2 = 3.0 * wco[c + 3u];
        let b3 = 4.0 * wco[c + 4u];
        let b4 = 5.0 * wco[c + 5u];
        let e = max(abs(b0), abs(b0 + 0.25 * b1));
        let m = max(abs(b0 + 0.5 * b1 + b2 / 6.0), abs(b0 + 0.75 * b1 + 0.5 * b2 + 0.25 * b3));
        sweep += max(max(e, m), abs(b0 + b1 + b2 + b3 + b4));
    }
    let need = ceil(sweep * params.torque.z);
    let k = f32(SAMPLES_PER_SPAN);
    // Also a NaN sweep: no extra samples.
    if (!(need > k)) {
        return SAMPLES_PER_SPAN;
    }
    return u32(min(need, max(params.torque.w, k)));
}

/// Span of sample k: the last span starting at or before it.
fn span_of(k: u32) -> u32 {
    var s = 0u;
    for (var i = 1u; i < N_SPANS; i++) {
        if (off[i] <= k) {
            s = i;
        }
    }
    return s;
}

/// Local time of sample k in span s.
fn local_time(k: u32, s: u32) -> f32 {
    return f32(k - off[s]) / f32(off[s + 1u] - off[s]);
}

/// Puts the state of sample k, in span `span`, into `lane`'s Newton-Euler entry slots.
fn sample_state(k: u32, span: u32, lane: u32) {
    let t = local_time(k, span);
    let base = span * coeff_stride();
    let ih = 1.0 / wco[base];
    for (var j = 0u; j < N_JOINTS; j++) {
        let c = base + 1u + 6u * j;
        put_joint_state(
            j,
            lane,
            vec3<f32>(wco[c], wco[c + 1u], wco[c + 2u]),
            vec3<f32>(wco[c + 3u], wco[c + 4u], wco[c + 5u]),
            t,
            ih,
        );
    }
}

/// Length [s] of the sample interval [k, k + 1] (k < n_total - 1).
fn spacing(k: u32) -> f32 {
    return gap[span_of(k)];
}

/// Second divided difference 2 f[t0, t1, t2] [N m/s^2] of the samples g at spacings h0, h1
/// [s] (torque_bound::difference_weights, second_difference).
fn second_difference(h0: f32, h1: f32, g: vec3<f32>) -> f32 {
    let r0 = 1.0 / h0;
    let r1 = 1.0 / h1;
    let r2 = 2.0 / (h0 + h1);
    return ((g.z - g.y) * r1 - (g.y - g.x) * r0) * r2;
}

/// After the chunk's Newton-Euler calls, for this lane's sample k in span s: per joint its
/// peak score (-1: not scored or not a peak) in slot 1, k in slot 2 and the second difference
/// (0 at an end of the chunk or of the trajectory) in slot 3.
fn local_terms(k: u32, s: u32, lane: u32, ns: u32) {
    let interior = lane >= 1u && lane + 1u < LANES && k + 1u < ns;
    var x = vec3<f32>(0.0);
    if (interior) {
        // The interval before k lies in the span before when k starts its span.
        x = vec3<f32>(-gap[select(s, s - 1u, k == off[s])], 0.0, gap[s]);
    }
    for (var j = 0u; j < N_JOINTS; j++) {
        var score = -1.0;
        var d2 = 0.0;
        if (interior) {
            let g = vec3<f32>(
                rne[rs(j, 0u, lane - 1u)],
                rne[rs(j, 0u, lane)],
                rne[rs(j, 0u, lane + 1u)],
            );
            d2 = second_difference(-x.x, x.z, g);
            let f = abs(g);
            if (lane <= STRIDE && is_peak(f.x, f.y, f.z)) {
                score = parabola_peak(x, f);
            }
        }
        rne[rs(j, 1u, lane)] = score;
        rne[rs(j, 2u, lane)] = f32(k);
        rne[rs(j, 3u, lane)] = d2;
    }
}

/// For the interval [k, k + 1] of this lane (lanes 1..STRIDE, and lane 0 of the first chunk),
/// per joint its bound [N m] in slot 4 (-1: not this lane's) and its curvature bound M in slot
/// 5: M = S max(|D2|) at its ends, the first interval's left end and the last one's right end
/// taking the second difference of their neighbour sample.
fn interval_terms(c: u32, k: u32, s: u32, lane: u32, ns: u32) {
    let owns = k + 1u < ns && ((lane >= 1u && lane <= STRIDE) || (c == 0u && lane == 0u));
    let w = gap[s];
    for (var j = 0u; j < N_JOINTS; j++) {
        var bound = -1.0;
        var m = 0.0;
        if (owns) {
            var left = rne[rs(j, 3u, lane)];
            if (lane == 0u) {
                left = rne[rs(j, 3u, 1u)];
            }
            var right = rne[rs(j, 3u, lane + 1u)];
            if (k + 2u >= ns) {
                right = rne[rs(j, 3u, lane)];
            }
            m = params.torque.y * max(abs(left), abs(right));
            bound = interval_bound(w, rne[rs(j, 0u, lane)], rne[rs(j, 0u, lane + 1u)], m);
        }
        rne[rs(j, 4u, lane)] = bound;
        rne[rs(j, 5u, lane)] = m;
    }
}

/// Offers the interval [k, k + 1] of chunk lane l (bound above the threshold thr [N m]) to
/// the candidates of joint j in the peak rows from o, `count` of them: appended while there is
/// room, else it replaces the one with the smallest bound if its own is larger. Returns the new
/// count and the bound [N m] of the interval dropped (0: none, or one already resolved, its
/// bound at most thr).
fn offer(o: u32, count: u32, thr: f32, j: u32, k: u32, l: u32) -> vec2<f32> {
    let s = span_of(k);
    let c0 = vec4<f32>(f32(s), local_time(k, s), local_time(k + 1u, s), rne[rs(j, 5u, l)]);
    let c1 = vec4<f32>(rne[rs(j, 0u, l)], rne[rs(j, 0u, l + 1u)], rne[rs(j, 4u, l)], 0.0);
    if (count < MAX_CANDIDATES) {
        peaks[o + 4u + 2u * count] = c0;
        peaks[o + 5u + 2u * count] = c1;
        return vec2<f32>(f32(count + 1u), 0.0);
    }
    var low = 0u;
    var lb = peaks[o + 5u].z;
    for (var i = 1u; i < MAX_CANDIDATES; i++) {
        let b = peaks[o + 5u + 2u * i].z;
        if (b < lb) {
            low = i;
            lb = b;
        }
    }
    if (c1.z <= lb) {
        return vec2<f32>(f32(count), c1.z);
    }
    peaks[o + 4u + 2u * low] = c0;
    peaks[o + 5u + 2u * low] = c1;
    return vec2<f32>(f32(count), select(lb, 0.0, lb <= thr));
}

/// Keeps the `count` candidates from o whose bound exceeds thr [N m], in order of decreasing
/// bound (stable: insertion sort); returns how many.
fn sort_candidates(o: u32, count: u32, thr: f32) -> u32 {
    var kept = 0u;
    for (var i = 0u; i < MAX_CANDIDATES; i++) {
        if (i < count) {
            let c0 = peaks[o + 4u + 2u * i];
            let c1 = peaks[o + 5u + 2u * i];
            if (c1.z > thr) {
                var at = kept;
                for (var step = 0u; step < MAX_CANDIDATES; step++) {
                    if (at == 0u || peaks[o + 3u + 2u * at].z >= c1.z) {
                        break;
                    }
                    peaks[o + 4u + 2u * at] = peaks[o + 2u + 2u * at];
                    peaks[o + 5u + 2u * at] = peaks[o + 3u + 2u * at];
                    at -= 1u;
                }
                peaks[o + 4u + 2u * at] = c0;
                peaks[o + 5u + 2u * at] = c1;
                kept += 1u;
            }
        }
    }
    return kept;
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let p = flat_workgroup(wg, nwg);
    if (p >= arrayLength(&peaks) / (peak_vecs() * N_JOINTS)) {
        return;
    }
    // Staging: vec4 i of the particle is half i % 2 of joint j's coefficients on span s.
    let per = coeff_vecs();
    for (var i = lane; i < per; i += LANES) {
        let v = coeffs[p * per + i];
        let sj = i / 2u;
        let s = sj / N_JOINTS;
        let c = s * coeff_stride() + 1u + 6u * (sj - s * N_JOINTS) + 3u * (i % 2u);
        wco[c] = v.x;
        wco[c + 1u] = v.y;
        wco[c + 2u] = v.z;
        if (i == 2u * N_JOINTS * s) {
            wco[s * coeff_stride()] = v.w;
        }
    }
    if (lane < N_JOINTS) {
        best_score[lane] = -1.0;
        best_k[lane] = -1.0;
        best_f[lane] = vec4<f32>(0.0);
    }
    workgroupBarrier();
    if (lane < N_SPANS) {
        let k = resolved_per_span(lane);
        off[lane + 1u] = k;
        gap[lane] = wco[lane * coeff_stride()] / f32(k);
    }
    workgroupBarrier();
    if (lane == 0u) {
        off[0] = 0u;
        for (var s = 0u; s < N_SPANS; s++) {
            off[s + 1u] += off[s];
        }
        n_total = off[N_SPANS] + 1u;
    }
    // At most N_SPANS MAX_RESOLVED_PER_SPAN + 1 samples.
    let ns = workgroupUniformLoad(&n_total);

    // Lane j < N_JOINTS: joint j's running maximum [N m], candidates and overflow bound.
    let o = (p * N_JOINTS + lane) * peak_vecs();
    var run = 0.0;
    var count = 0u;
    var overflow = 0.0;
    let chunks = max(1u, (ns + STRIDE - 3u) / STRIDE);
    for (var c = 0u; c < chunks; c++) {
        let k = c * STRIDE + lane;
        let span = span_of(min(k, ns - 1u));
        if (k < ns) {
            sample_state(k, span, lane);
            newton_euler(lane);
        }
        workgroupBarrier();
        // Slots 1..7 of a lane are free once its Newton-Euler call is done.
        local_terms(k, span, lane, ns);
        workgroupBarrier();
        interval_terms(c, k, span, lane, ns);
        // Best score per joint over the chunk, the lowest sample of equal scores.
        for (var s = LANES / 2u; s > 0u; s = s >> 1u) {
            if (lane < s) {
                for (var j = 0u; j < N_JOINTS; j++) {
                    let a = rs(j, 1u, lane);
                    let b = rs(j, 1u, lane + s);
                    let sa = rne[a];
                    let sb = rne[b];
                    if (sb > sa || (sb == sa && rne[b + LANES] < rne[a + LANES])) {
                        rne[a] = sb;
                        rne[a + LANES] = rne[b + LANES];
                    }
                }
            }
            workgroupBarrier();
        }
        if (lane < N_JOINTS) {
            // Merge into the running choice: only a strictly better score replaces it.
            let sc = rne[rs(lane, 1u, 0u)];
            if (sc > best_score[lane]) {
                let kw = u32(rne[rs(lane, 2u, 0u)]);
                let w = kw - c * STRIDE;
                best_score[lane] = sc;
                best_k[lane] = f32(kw);
                best_f[lane] = vec4<f32>(
                    abs(rne[rs(lane, 0u, w - 1u)]),
                    abs(rne[rs(lane, 0u, w)]),
                    abs(rne[rs(lane, 0u, w + 1u)]),
                    0.0,
                );
            }
            // The chunk's samples, then its intervals above the running maximum's threshold.
            for (var l = 0u; l < LANES; l++) {
                if (c * STRIDE + l < ns) {
                    run = max(run, abs(rne[rs(lane, 0u, l)]));
                }
            }
            let thr = run * (1.0 + params.torque.x);
            for (var l = 0u; l <= STRIDE; l++) {
                if (rne[rs(lane, 4u, l)] > thr) {
                    let r = offer(o, count, thr, lane, c * STRIDE + l, l);
                    count = u32(r.x);
                    overflow = max(overflow, r.y);
                }
            }
        }
        workgroupBarrier();
    }

    if (lane < N_JOINTS) {
        let kept = sort_candidates(o, count, run * (1.0 + params.torque.x));
        var geo = vec4<f32>(0.0);
        var lengths = vec4<f32>(0.0);
        if (best_k[lane] >= 0.0) {
            let k = u32(best_k[lane]);
            let sl = span_of(k - 1u);
            let sr = span_of(k);
            geo = vec4<f32>(f32(sl), local_time(k, sl), f32(sr), local_time(k, sr));
            lengths = vec4<f32>(spacing(k - 1u), spacing(k), 0.0, 0.0);
        }
        peaks[o] = vec4<f32>(run, best_score[lane], overflow, f32(kept));
        peaks[o + 1u] = best_f[lane];
        peaks[o + 2u] = geo;
        peaks[o + 3u] = lengths;
    }
}
