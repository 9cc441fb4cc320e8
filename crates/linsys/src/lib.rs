//! Linear-algebra kernels for controller design: algebraic Riccati equations
//! (continuous and discrete), Lyapunov equations, the matrix exponential and
//! zero-order-hold discretization, on `nalgebra::DMatrix<f64>` of any size;
//! and robustness [`margins`] (gain, phase, delay and disk margins, MATLAB
//! `allmargin` / `diskmargin` conventions) of loops given in state space.
//!
//! Conventions follow SciPy (`solve_continuous_are`, `solve_discrete_are`,
//! `solve_continuous_lyapunov`, `solve_discrete_lyapunov`,
//! `cont2discrete(method='zoh')`) and python-control (`lqr`, `dlqr`:
//! `u = −K x`). No function panics on bad input; errors are [`LinalgError`]
//! ([`margins::MarginError`] for the margins).
//!
//! ```
//! use nalgebra::{DMatrix, dmatrix};
//! use quadlab_linsys::solve_care;
//!
//! // The double integrator ẍ = u with Q = I, R = 1: analytically
//! // P = [[√3, 1], [1, √3]] and K = R⁻¹BᵀP = [1, √3].
//! let a = dmatrix![0.0, 1.0; 0.0, 0.0];
//! let b = dmatrix![0.0; 1.0];
//! let q = DMatrix::identity(2, 2);
//! let r = dmatrix![1.0];
//! let sol = solve_care(&a, &b, &q, &r, None).unwrap();
//! let s3 = 3f64.sqrt();
//! assert!((&sol.p - dmatrix![s3, 1.0; 1.0, s3]).amax() < 1e-12);
//! assert!((&sol.k - dmatrix![1.0, s3]).amax() < 1e-12);
//! assert!(sol.residual < 1e-14);
//! ```

mod care;
mod certificate;
mod dare;
mod decouple;
mod delta_form;
mod dense;
mod discretize;
mod eigen;
mod error;
mod expm;
mod hessenberg;
mod lyapunov;
mod lyapunov_sign;
pub mod margins;
mod norm;
mod phi1;
mod quasi_triangular;
mod refine;
mod schur;
mod solution;
mod validate;

#[cfg(test)]
mod test_matrices;
#[cfg(test)]
mod tests;

pub use care::solve_care;
pub use certificate::StabilityCertificate;
pub use dare::solve_dare;
pub use delta_form::{Delta, DeltaForm, SERIES_REACH, SERIES_STATES};
pub use discretize::zoh_discretize;
pub use eigen::{BLOCKED_EIGEN_ORDER, eigenvalues};
pub use error::LinalgError;
pub use expm::{expm, try_expm};
pub use lyapunov::{solve_continuous_lyapunov, solve_discrete_lyapunov};
pub use phi1::{expm_phi1, phi1};
pub use solution::RiccatiSolution;
