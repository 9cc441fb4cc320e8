//! What the lane-wise plants' tests fly against their scalar plants: four
//! airframes, four external influences, and varied states and inputs.

use nalgebra::Vector3;

use crate::model::{External, Input, QuadParams, StateVec};

/// Four airframes (mass and drag varied by lane) and one external
/// influence for each.
pub(super) fn four_airframes() -> ([QuadParams; 4], [External; 4]) {
    let params = std::array::from_fn(|l| QuadParams {
        mass: 0.45 + 0.05 * l as f64,
        drag: [0.2, 0.1 * l as f64, 0.3],
        ..Default::default()
    });
    let ext = std::array::from_fn(|l| External {
        force: Vector3::new(0.1, 0.2 * l as f64, -0.1),
        torque: Vector3::new(1e-3 * l as f64, 0.0, -1e-4),
        wind: Vector3::new(2.0, -1.0, 0.1 * l as f64),
    });
    (params, ext)
}

/// Lane `l`'s state at test step `k`: entries of order one, up to ±1.3
/// (so angles beyond ±π/4).
pub(super) fn varied_state(k: usize, l: usize) -> StateVec {
    StateVec::from_fn(|i, _| (((k * 4 + l) * 12 + i) as f64 * 0.618).sin() * 1.3)
}

/// Lane `l`'s applied wrench and gyroscopic speed sum at test step `k`.
pub(super) fn varied_input(k: usize, l: usize) -> (Input, f64) {
    (
        Input::new(9.0 + l as f64, 0.01, -0.02 * k as f64, 0.003),
        30.0 * l as f64 - 10.0,
    )
}
