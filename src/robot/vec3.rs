//! Plain `[f64; 3]` vector helpers for the hot paths (kinematics, Newton–Euler): no allocation,
//! no dynamic types, everything inlined.

/// A 3-vector.
pub(crate) type V3 = [f64; 3];

#[inline(always)]
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn scale(k: f64, a: V3) -> V3 {
    [k * a[0], k * a[1], k * a[2]]
}

#[inline(always)]
pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `m · v` for a symmetric 3×3 matrix stored by rows.
#[inline(always)]
pub(crate) fn mat_vec(m: &[V3; 3], v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// The rotation `{i-1} <- {i}` of a modified-DH link, `RotX(alpha) · RotZ(theta)`, given
/// `cos/sin` of both angles; it maps a vector in frame {i} to frame {i-1}.
#[inline(always)]
pub(crate) fn rot_to_prev(ca: f64, sa: f64, c: f64, s: f64, v: V3) -> V3 {
    let x = c * v[0] - s * v[1];
    let y = s * v[0] + c * v[1];
    [x, ca * y - sa * v[2], sa * y + ca * v[2]]
}

/// The inverse of [`rot_to_prev`]: `RotZ(theta)ᵀ · RotX(alpha)ᵀ`, frame {i-1} to frame {i}.
#[inline(always)]
pub(crate) fn rot_to_next(ca: f64, sa: f64, c: f64, s: f64, v: V3) -> V3 {
    let u = ca * v[1] + sa * v[2];
    let z = -sa * v[1] + ca * v[2];
    [c * v[0] + s * u, -s * v[0] + c * u, z]
}
