//! The standard library of the `.task` language.
//!
//! For now it holds the robot profile `std::tiago`: the bundled TIAGo model (a URDF written by
//! this project from MuJoCo Menagerie's numbers, see `robots/tiago/tiago.urdf`) and the facts a
//! task script refers to by name: joint order, base, end-effector and wrist F/T frames, and the
//! home posture. The language front end (`taskc-lang`) resolves `use std::tiago` against it.

pub mod tiago;
