//! Fixed-size aliases used across the runtime.

/// A 3-vector of `f64` (a pose, a rate, a torque: units stated where it is used).
pub type Vec3 = nalgebra::Vector3<f64>;

/// A 3×3 matrix of `f64`, column-major as all of `nalgebra`.
pub type Mat3 = nalgebra::Matrix3<f64>;

/// The components of `N` vectors, axis by axis: `axes([&a, &b])` is
/// `[[a.x, b.x], [a.y, b.y], [a.z, b.z]]`. A per-axis law maps over it (and
/// `Vec3::from` gathers the result) without indexing a vector.
#[must_use]
pub fn axes<const N: usize>(vectors: [&Vec3; N]) -> [[f64; N]; 3] {
    [
        vectors.map(|v| v.x),
        vectors.map(|v| v.y),
        vectors.map(|v| v.z),
    ]
}
