//! The physically consistent full set of standard parameters (docs/identification.md,
//! "Physical consistency").
//!
//! A body's standard parameters are those of some mass distribution exactly when its
//! pseudo-inertia
//!
//! ```text
//! J = [ Σ    h ]     Σ = ½ tr(I_O) 1 − I_O = ∫ r r^T dm,   h = m r_c
//!     [ h^T  m ]
//! ```
//!
//! is positive semidefinite (Wensing, Kim and Slotine, 2017); friction is physical when
//! non-negative. The base parameters fix some combinations of the standard ones and leave
//! the others (the masses, among them) to the nominal model. The full set is
//!
//! ```text
//! argmin  |S (B pi − pi_b)|² + eps |pi − pi_nominal|²   over consistent pi,
//! ```
//!
//! `B` the base parameters' map, `S` their inverse standard errors, `eps` small: the
//! consistent set that reproduces the estimate as closely as its errors allow and is
//! otherwise the nominal one. The problem is convex (a quadratic over a product of
//! positive semidefinite cones and a half-space), and the projection onto its constraints
//! is closed-form: each body's `J`, in coordinates scaled by its nominal radius of
//! gyration so that its entries are all masses, with its eigenvalues raised to a floor;
//! the friction clipped at zero. So it is solved by ADMM (the quadratic's step one
//! factored linear solve, the constraints' step that projection), in those coordinates,
//! where Euclidean distance is `J`'s Frobenius distance.
//! The anchors (Wensing's LMI, FIGAROH) solve the same constraints as a semidefinite
//! program; this is the same convex problem without an SDP solver's dependencies.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, SymmetricEigen, Vector3};
use rsp_model::base_parameters::BaseParameters;
use rsp_model::params::{Standard, standard_parts, standard_vector};
use rsp_runtime::friction::JointFriction;
use rsp_runtime::regressor::{STANDARD_PARAMETER_COUNT, StandardParameters};

use crate::IdentifyError;
use crate::estimate::Estimate;

/// The weight of the pull towards the nominal set, relative to the data term's mean
/// curvature: it decides only the directions the data leave free.
pub const NOMINAL_WEIGHT: f64 = 1e-9;
/// Each body's smallest eigenvalue of `J` (scaled), relative to its nominal mass: strictly
/// positive, so that the model file's own checks (a positive definite inertia about the
/// centre of mass) pass.
pub const EIGENVALUE_FLOOR: f64 = 1e-6;
/// The iterations' limit.
pub const MAX_ITERATIONS: usize = 20_000;
/// The relative primal residual and step below which the iteration has converged.
pub const TOLERANCE: f64 = 1e-8;

/// The consistent set and how it fits.
#[derive(Debug, Clone, PartialEq)]
pub struct Consistent {
    /// The standard parameters.
    pub parameters: StandardParameters,
    /// Its base parameters.
    pub base: DVector<f64>,
    /// The largest `|B pi − pi_b| / sigma` over the base parameters.
    pub worst_sigma: f64,
    /// Each body's smallest eigenvalue of `J` [kg·m²], proximal, distal, platform.
    pub min_eigenvalue: [f64; 3],
    /// Iterations made.
    pub iterations: usize,
}

/// A body's pseudo-inertia from its standard parameters.
fn pseudo_inertia(s: &Standard) -> Matrix4<f64> {
    let sigma = Matrix3::identity() * (0.5 * s.inertia_o.trace()) - s.inertia_o;
    let h = s.first_moment;
    Matrix4::new(
        sigma.m11, sigma.m12, sigma.m13, h.x, //
        sigma.m21, sigma.m22, sigma.m23, h.y, //
        sigma.m31, sigma.m32, sigma.m33, h.z, //
        h.x, h.y, h.z, s.mass,
    )
}

/// The standard parameters of a pseudo-inertia: `I_O = tr(Σ) 1 − Σ`.
fn from_pseudo_inertia(j: &Matrix4<f64>) -> Standard {
    let sigma: Matrix3<f64> = j.fixed_view::<3, 3>(0, 0).into_owned();
    let sigma = (sigma + sigma.transpose()) * 0.5;
    Standard {
        mass: j.m44,
        first_moment: Vector3::new(j.m14, j.m24, j.m34),
        inertia_o: Matrix3::identity() * sigma.trace() - sigma,
    }
}

/// The coordinates: per body `J` scaled by `D = diag(1/l, 1/l, 1/l, 1)` (`l` its nominal
/// radius of gyration about O), its upper triangle with off-diagonal entries times √2;
/// then the six friction coefficients.
#[derive(Debug, Clone, Copy)]
struct Coordinates {
    lengths: [f64; 3],
}

/// The coordinates' weight of `J`'s entry `(r, c)`: √2 off the diagonal, so that the
/// coordinates' Euclidean norm is `J`'s Frobenius norm.
fn weight(r: usize, c: usize) -> f64 {
    if r == c {
        1.0
    } else {
        std::f64::consts::SQRT_2
    }
}

/// Writes body `b`'s `J` into the coordinates `u`.
fn write_j(u: &mut DVector<f64>, b: usize, j: &Matrix4<f64>) {
    for (k, (r, c)) in PAIRS.iter().enumerate() {
        u[10 * b + k] = j[(*r, *c)] * weight(*r, *c);
    }
}

/// The upper triangle of a 4×4 `J`, in the coordinates' order.
const PAIRS: [(usize, usize); 10] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (3, 3),
    (0, 1),
    (0, 2),
    (1, 2),
    (0, 3),
    (1, 3),
    (2, 3),
];

impl Coordinates {
    fn of_nominal(bodies: &[Standard; 3]) -> Self {
        Self {
            lengths: bodies.map(|b| {
                let sigma_trace = 0.5 * b.inertia_o.trace();
                (sigma_trace / b.mass).sqrt().max(1e-3)
            }),
        }
    }

    fn scale(&self, body: usize) -> Matrix4<f64> {
        let l = self.lengths[body];
        Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0 / l, 1.0 / l, 1.0 / l, 1.0))
    }

    fn coordinates_of(&self, pi: &StandardParameters) -> DVector<f64> {
        let (bodies, viscous, coulomb) = standard_parts(pi);
        let mut u = DVector::zeros(STANDARD_PARAMETER_COUNT);
        for (b, body) in bodies.iter().enumerate() {
            let d = self.scale(b);
            write_j(&mut u, b, &(d * pseudo_inertia(body) * d));
        }
        for i in 0..3 {
            u[30 + i] = viscous[i];
            u[33 + i] = coulomb[i];
        }
        u
    }

    fn body_j(&self, u: &DVector<f64>, b: usize) -> Matrix4<f64> {
        let mut j = Matrix4::zeros();
        for (k, (r, c)) in PAIRS.iter().enumerate() {
            j[(*r, *c)] = u[10 * b + k] / weight(*r, *c);
            j[(*c, *r)] = j[(*r, *c)];
        }
        j
    }

    fn parameters_of(&self, u: &DVector<f64>, rate: f64) -> StandardParameters {
        let bodies = [0, 1, 2].map(|b| {
            let l = self.lengths[b];
            let d_inverse = Matrix4::from_diagonal(&nalgebra::Vector4::new(l, l, l, 1.0));
            from_pseudo_inertia(&(d_inverse * self.body_j(u, b) * d_inverse))
        });
        let friction = JointFriction {
            viscous: Vector3::new(u[30], u[31], u[32]),
            coulomb: Vector3::new(u[33], u[34], u[35]),
            coulomb_rate: rate,
        };
        standard_vector(&bodies, &friction)
    }

    /// The closest consistent point: each body's scaled `J` with its eigenvalues at least
    /// `floors[b]`, friction at least zero.
    fn project(&self, u: &mut DVector<f64>, floors: &[f64; 3]) {
        for (b, floor) in floors.iter().enumerate() {
            let eigen = SymmetricEigen::new(self.body_j(u, b));
            let clipped = eigen.eigenvalues.map(|e| e.max(*floor));
            let j = eigen.eigenvectors
                * Matrix4::from_diagonal(&clipped)
                * eigen.eigenvectors.transpose();
            write_j(u, b, &j);
        }
        for i in 30..STANDARD_PARAMETER_COUNT {
            u[i] = u[i].max(0.0);
        }
    }
}

/// The base parameters' map `B` (rows: base parameters; columns: standard ones).
pub fn base_map(base: &BaseParameters) -> DMatrix<f64> {
    let mut b = DMatrix::zeros(base.len(), STANDARD_PARAMETER_COUNT);
    for (i, p) in base.parameters.iter().enumerate() {
        b[(i, p.lead)] = 1.0;
        for (k, c) in &p.terms {
            b[(i, *k)] = *c;
        }
    }
    b
}

/// The consistent full set for the estimate `estimate` of `base`, nearest the nominal
/// standard parameters `nominal` otherwise; `coulomb_rate` is kept.
///
/// # Errors
/// An estimate that is not finite.
pub fn consistent(
    base: &BaseParameters,
    estimate: &Estimate,
    nominal: &StandardParameters,
    coulomb_rate: f64,
) -> Result<Consistent, IdentifyError> {
    let (nominal_bodies, _, _) = standard_parts(nominal);
    let coords = Coordinates::of_nominal(&nominal_bodies);
    let floors = nominal_bodies.map(|b| EIGENVALUE_FLOOR * b.mass.abs());
    let b = base_map(base);
    // The linear map from u to the base parameters, scaled by 1/sigma: column k is B of
    // the standard parameters of u's k-th unit vector. A sigma of an exact fit keeps a
    // floor of its estimate's size.
    let inv_sigma = estimate.sigma.zip_map(&estimate.values, |s, v| {
        1.0 / s.max(1e-12 * v.abs()).max(1e-300)
    });
    let mut m = DMatrix::zeros(base.len(), STANDARD_PARAMETER_COUNT);
    for k in 0..STANDARD_PARAMETER_COUNT {
        let mut e = DVector::zeros(STANDARD_PARAMETER_COUNT);
        e[k] = 1.0;
        let column = &b * coords.parameters_of(&e, coulomb_rate);
        m.set_column(k, &column.component_mul(&inv_sigma));
    }
    let target = estimate.values.component_mul(&inv_sigma);
    // ADMM on u = z, z consistent: the u-step is one linear solve with the Hessian of the
    // quadratic plus rho, factored once.
    let gram = m.transpose() * &m;
    let scale = (gram.trace() / STANDARD_PARAMETER_COUNT as f64).max(f64::MIN_POSITIVE);
    let eps = NOMINAL_WEIGHT * scale;
    let rho = scale;
    let u_nominal = coords.coordinates_of(nominal);
    let system = (&gram
        + DMatrix::identity(STANDARD_PARAMETER_COUNT, STANDARD_PARAMETER_COUNT)
            * (eps + 0.5 * rho))
        * 2.0;
    let fixed = (m.transpose() * &target + &u_nominal * eps) * 2.0;
    // The Gram matrix plus a positive multiple of the identity: positive definite unless
    // the estimate is not finite.
    let factor = system.cholesky().ok_or_else(|| {
        IdentifyError::Data("the estimate's standard errors make no finite problem".into())
    })?;
    let mut z = u_nominal.clone();
    coords.project(&mut z, &floors);
    let mut dual = DVector::zeros(STANDARD_PARAMETER_COUNT);
    let mut iterations = 0;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let u = factor.solve(&(&fixed + (&z - &dual) * rho));
        let mut next = &u + &dual;
        coords.project(&mut next, &floors);
        dual += &u - &next;
        let primal = (&u - &next).norm();
        let change = (&next - &z).norm();
        z = next;
        let size = z.norm().max(f64::MIN_POSITIVE);
        if primal <= TOLERANCE * size && change <= TOLERANCE * size {
            break;
        }
    }
    let u = z;
    let parameters = coords.parameters_of(&u, coulomb_rate);
    let base_values = &b * parameters;
    let worst_sigma = (&base_values - &estimate.values)
        .component_mul(&inv_sigma)
        .amax();
    let min_eigenvalue =
        [0, 1, 2].map(|b| SymmetricEigen::new(coords.body_j(&u, b)).eigenvalues.min());
    Ok(Consistent {
        parameters,
        base: DVector::from_iterator(base_values.len(), base_values.iter().copied()),
        worst_sigma,
        min_eigenvalue,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_inertia_round_trips() {
        let s = Standard {
            mass: 0.5,
            first_moment: Vector3::new(0.1, -0.02, 0.03),
            inertia_o: Matrix3::new(
                0.03, -0.001, 0.002, -0.001, 0.025, 0.0005, 0.002, 0.0005, 0.02,
            ),
        };
        let back = from_pseudo_inertia(&pseudo_inertia(&s));
        assert!((back.inertia_o - s.inertia_o).amax() < 1e-15);
        assert!((back.first_moment - s.first_moment).amax() < 1e-15);
        assert_eq!(back.mass, s.mass);
    }
}
