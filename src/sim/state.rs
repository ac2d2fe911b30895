//! The rigid-body state every simulator reports.

use nalgebra::{UnitQuaternion, Vector3};

/// Kinematic state of the robot body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidState {
    /// Simulated time since reset \[s\].
    pub time_s: f64,
    /// Body-origin position in the ISS frame \[m\].
    pub position_iss: Vector3<f64>,
    /// Attitude: rotation from the body frame to the ISS frame.
    pub attitude_iss_from_body: UnitQuaternion<f64>,
    /// Body-origin velocity in the ISS frame [m/s].
    pub velocity_iss: Vector3<f64>,
    /// Angular rate of the body relative to the ISS frame, in body coordinates [rad/s].
    pub omega_body: Vector3<f64>,
}

impl RigidState {
    /// At rest at `position_iss` with body axes aligned to the ISS frame.
    pub fn at_rest(position_iss: Vector3<f64>) -> RigidState {
        RigidState {
            time_s: 0.0,
            position_iss,
            attitude_iss_from_body: UnitQuaternion::identity(),
            velocity_iss: Vector3::zeros(),
            omega_body: Vector3::zeros(),
        }
    }
}
