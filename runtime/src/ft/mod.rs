//! The wrist force/torque signal path of kinesthetic teaching (issue 13): what the sensor
//! reports, and the low-pass that cleans it.
//!
//! | module | job |
//! |---|---|
//! | [`sensor`] | [`SensorModel`]: an ideal [`Wrench`](crate::robot::Wrench) → a real sensor's reading (offset, bounded drift, Gaussian noise, saturation), seeded; defaults from the ATI Mini45 |
//! | [`compensation`] | [`Compensator`]: Alg. 5 + Alg. 4 line 2, the external wrench in the world from a reading, the sensor's rotation and twist, and a [`Calibration`] |
//! | [`calibration`] | [`fit`]: the calibration's least squares over static poses, with an excitation check; [`CalibrationFile`]: its versioned JSON file |
//! | [`filter`] | [`Butterworth`]: the order-N low-pass designed at run time (prewarped bilinear transform, second-order sections); [`LowPass`]: its state on any number of channels, started at the first sample's steady state |
//! | [`pipeline`] | [`FtPipeline`]: the run's signal path, the pieces above composed as Alg. 4–5 do ([`FtSettings`]); the runner calls it each tick ([`crate::runner::Runner::set_ft`]) |
//!
//! The thesis filters the F/T wrench, the joint positions and the joint velocities with a
//! 5th-order Butterworth (Sec. 2.6, 3.2.1) before Alg. 4 and 5. The pieces are pure: none
//! knows the simulator; the runner wires them in.

pub mod calibration;
pub mod compensation;
pub mod filter;
pub mod pipeline;
pub mod sensor;

pub use calibration::{
    CalibrationError, CalibrationFile, CalibrationFileError, Fit, FitRecord, StaticSample, fit,
    fit_robust, pose_residuals,
};
pub use compensation::{Calibration, CompensationError, Compensator, STANDARD_GRAVITY};
pub use filter::{Butterworth, DEFAULT_ORDER, FilterError, LowPass, MAX_ORDER, Section};
pub use pipeline::{
    DEFAULT_CUTOFF_HZ, FilterSettings, FtError, FtEstimate, FtPipeline, FtSettings,
};
pub use sensor::{PerAxis, SensorError, SensorModel, SensorModelSettings};
