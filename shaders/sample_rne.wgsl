// Stage 2, one workgroup per particle, one invocation per torque sample: the samples laid out
// as on the CPU (crate::trajectory::TorqueSampling: K per span at tau = i / K, then the end
// point t_m), one Newton-Euler call per invocation and sample, and per joint
//   * the maximum of the sampled |tau_j|, and
//   * the best-scoring sampled peak (crate::trajectory::constraints: the vertex of the parabola
//     through a local maximum and its neighbours; the earliest of equal scores) with its
//     bracket, for refine.wgsl to refine,
// both by workgroup-memory tree reductions (independent of the subgroup size).
//
// The particle's span coefficients are staged in workgroup memory first. The samples are taken
// LANES at a time in chunks that overlap by two samples, so that every sample scored has both
// neighbours in its chunk: chunk c holds samples c (LANES - 2) .. c (LANES - 2) + LANES - 1 and
// scores its interior ones.
//
// f64 reference: crate::trajectory::constraints::torque_maxima_into (the sampling pass).

/// Per (particle, span), written by spline_solve.wgsl.
@group(0) @binding(2) var<storage, read> coeffs: array<f32>;
/// Per (particle, joint) two vec4: (max |tau| [N m], index of the best peak's sample or -1,
/// its score [N m], 0) and (|tau| at the samples before, at and after the peak [N m], 0).
@group(0) @binding(3) var<storage, read_write> peaks: array<vec4<f32>>;

/// The particle's coefficient rows (the layout of `coeffs`).
var<workgroup> wco: array<f32, (MAX_VIA - 1u) * (1u + 6u * MAX_JOINTS)>;
/// Per joint: the best peak so far (score [N m], sample index, |tau| at the bracket's samples).
var<workgroup> best_score: array<f32, MAX_JOINTS>;
var<workgroup> best_k: array<f32, MAX_JOINTS>;
var<workgroup> best_f: array<vec4<f32>, MAX_JOINTS>;

/// New samples per chunk.
const STRIDE: u32 = LANES - 2u;

/// Puts the state of sample k into `lane`'s Newton-Euler entry slots.
fn sample_state(k: u32, lane: u32) {
    let span = min(k / SAMPLES_PER_SPAN, N_SPANS - 1u);
    let t = f32(k - span * SAMPLES_PER_SPAN) / f32(SAMPLES_PER_SPAN);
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

/// Length [s] of the sample interval [k, k + 1] (k < n_samples() - 1).
fn spacing(k: u32) -> f32 {
    return wco[(k / SAMPLES_PER_SPAN) * coeff_stride()] / f32(SAMPLES_PER_SPAN);
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let p = flat_workgroup(wg, nwg);
    if (p >= arrayLength(&peaks) / (2u * N_JOINTS)) {
        return;
    }
    let per = N_SPANS * coeff_stride();
    for (var i = lane; i < per; i += LANES) {
        wco[i] = coeffs[p * per + i];
    }
    if (lane < N_JOINTS) {
        best_score[lane] = -1.0;
        best_k[lane] = -1.0;
        best_f[lane] = vec4<f32>(0.0);
    }
    workgroupBarrier();

    var tmax: array<f32, MAX_JOINTS>;
    let ns = n_samples();
    let chunks = max(1u, (ns + STRIDE - 3u) / STRIDE);
    for (var c = 0u; c < chunks; c++) {
        let k = c * STRIDE + lane;
        if (k < ns) {
            sample_state(k, lane);
            newton_euler(lane);
            for (var j = 0u; j < N_JOINTS; j++) {
                tmax[j] = max(tmax[j], abs(rne[rs(j, 0u, lane)]));
            }
        }
        workgroupBarrier();
        // Score this lane's sample if it is an interior sample of the chunk and of the
        // trajectory. Slots 1 and 2 of a lane are free once its Newton-Euler call is done.
        let interior = lane >= 1u && lane + 1u < LANES && k + 1u < ns;
        var x = vec3<f32>(0.0);
        if (interior) {
            x = vec3<f32>(-spacing(k - 1u), 0.0, spacing(k));
        }
        for (var j = 0u; j < N_JOINTS; j++) {
            var score = -1.0;
            if (interior) {
                let f = vec3<f32>(
                    abs(rne[rs(j, 0u, lane - 1u)]),
                    abs(rne[rs(j, 0u, lane)]),
                    abs(rne[rs(j, 0u, lane + 1u)]),
                );
                if (is_peak(f.x, f.y, f.z)) {
                    score = parabola_peak(x, f);
                }
            }
            rne[rs(j, 1u, lane)] = score;
            rne[rs(j, 2u, lane)] = f32(k);
        }
        workgroupBarrier();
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
        // Merge into the running choice: only a strictly better score replaces it.
        if (lane < N_JOINTS) {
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
        }
        workgroupBarrier();
    }

    // Maximum of |tau_j| over the lanes.
    for (var j = 0u; j < N_JOINTS; j++) {
        rne[rs(j, 1u, lane)] = tmax[j];
    }
    workgroupBarrier();
    for (var s = LANES / 2u; s > 0u; s = s >> 1u) {
        if (lane < s) {
            for (var j = 0u; j < N_JOINTS; j++) {
                let a = rs(j, 1u, lane);
                rne[a] = max(rne[a], rne[a + s]);
            }
        }
        workgroupBarrier();
    }
    if (lane < N_JOINTS) {
        let o = 2u * (p * N_JOINTS + lane);
        peaks[o] = vec4<f32>(rne[rs(lane, 1u, 0u)], best_k[lane], best_score[lane], 0.0);
        peaks[o + 1u] = best_f[lane];
    }
}
