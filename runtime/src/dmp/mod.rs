//! Dynamical Movement Primitives (thesis 2.2): the reference sources taught motions come from.
//!
//! | module | job |
//! |---|---|
//! | [`kernels`] | normalized Gaussian kernels of the phase, with analytic derivatives |
//! | [`position`] | positional DMP for any number of DoF: fit, spatial scaling, reference |
//! | [`quaternion`] | quaternion DMP in log space |
//! | [`library`] | the DMP library file: a versioned JSON format for taught primitives, atomic save, checked load |
//!
//! The phase and duration systems that drive them are in [`crate::phase`].

pub mod kernels;
pub mod library;
pub mod mpc;
pub mod position;
pub mod quaternion;

pub use kernels::Kernels;
pub use mpc::{DmpMpc, Limits, MpcConfig, MpcError, MpcFailure, MpcStatus};
pub use position::{Dmp, FitError, FitOptions, Sample, Scaling};
pub use quaternion::{OrientationSample, QuatDmp};
