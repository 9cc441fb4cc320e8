//! The check the tuning's `sampled_data` constraint uses
//! (`studies/tune/objective.rs`): the sampled-data loop of a controller on
//! the nominal hover model with the scenario's first-order motor lag — the
//! one check of [`super::loops`] ([`super::loops::spec_spectral_radius`])
//! with that [`LoopPath`], so a design made for the lag (e.g. the LQI with
//! `motor_time_constant`) is judged on the plant it was designed for.

use super::loops::{LoopPath, spec_spectral_radius};
use super::stability::StabilityError;
use crate::controllers::{ControllerSpec, DesignContext};

/// Spectral radius of the sampled loop of `spec`, designed for and run at
/// `ctx`, on the hover model of `ctx.params` with motor lag `tau` (s) and
/// no sensor delay: `None` for a controller without feedback.
///
/// # Errors
/// The controller has no linear model, or the loop cannot be formed.
pub fn lagged_spectral_radius(
    spec: &ControllerSpec,
    ctx: &DesignContext,
    tau: f64,
) -> Result<Option<f64>, StabilityError> {
    let path = LoopPath {
        sensor_delay_steps: 0,
        motor_time_constant: tau,
    };
    spec_spectral_radius(spec, ctx, &ctx.params, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::lqi::LqiOptions;
    use crate::model::QuadParams;

    /// The lag-aware LQI is stable on the lagged plant it was designed for
    /// and unstable without the lag it expects.
    #[test]
    fn the_lag_design_is_stable_on_its_plant() {
        let ctx = DesignContext {
            params: QuadParams::default(),
            control_period: 0.002,
        };
        let lqi = ControllerSpec::Lqi(Box::new(LqiOptions {
            motor_time_constant: 0.03,
            ..LqiOptions::default()
        }));
        let rho = lagged_spectral_radius(&lqi, &ctx, 0.03).unwrap().unwrap();
        assert!(rho < 1.0, "{rho}");
        let rho = lagged_spectral_radius(&lqi, &ctx, 0.0).unwrap().unwrap();
        assert!(rho > 1.0, "{rho}");
    }
}
