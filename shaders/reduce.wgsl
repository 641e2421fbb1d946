// Stage 3, one thread per particle: the maxima over the knot spans of stage 2, divided by the
// joint limits, give the constraint values g = max_t |x_j(t)| / limit_j - 1 (eq. 48; g <= 0 is
// satisfied), ordered [angle j1..n, velocity .., acceleration .., torque ..].

@group(0) @binding(0) var<uniform> params: Params;
/// Per joint: angle [rad], velocity [rad/s], acceleration [rad/s^2], torque [N m] limits.
@group(0) @binding(1) var<storage, read> limits: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> partial: array<f32>;
@group(0) @binding(3) var<storage, read_write> out_rows: array<f32>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n_joints;
    let m = params.n_spans;
    let ps = partial_stride(n);
    let n_particles = arrayLength(&partial) / (ps * m);
    let p = gid.x;
    if (p >= n_particles) {
        return;
    }
    let o = p * out_stride(n) + 3u;
    for (var kind = 0u; kind < 4u; kind++) {
        for (var j = 0u; j < n; j++) {
            let qi = kind * n + j;
            var mx = 0.0;
            for (var s = 0u; s < m; s++) {
                mx = max(mx, partial[(p * m + s) * ps + qi]);
            }
            out_rows[o + qi] = mx / limits[j][kind] - 1.0;
        }
    }
}
