//! The wrist force/torque signal path of kinesthetic teaching (issue 13): what the sensor
//! reports, and the low-pass that cleans it.
//!
//! | module | job |
//! |---|---|
//! | [`sensor`] | [`SensorModel`]: an ideal [`Wrench`](crate::robot::Wrench) → a real sensor's reading (offset, bounded drift, Gaussian noise, saturation), seeded; defaults from the ATI Mini45 |
//! | [`filter`] | [`Butterworth`]: the order-N low-pass designed at run time (prewarped bilinear transform, second-order sections); [`LowPass`]: its state on any number of channels, started at the first sample's steady state |
//!
//! The thesis filters the F/T wrench, the joint positions and the joint velocities with a
//! 5th-order Butterworth (Sec. 2.6, 3.2.1) before Alg. 4 and 5. Both pieces are pure: neither
//! knows the simulator or the runner, which wire them in.

pub mod filter;
pub mod sensor;

pub use filter::{Butterworth, DEFAULT_ORDER, FilterError, LowPass, MAX_ORDER, Section};
pub use sensor::{PerAxis, SensorError, SensorModel, SensorModelSettings};
