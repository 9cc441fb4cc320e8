//! The paper reproduction: every case of the paper flown by every
//! controller variant on both plants, the paper's claims checked one by
//! one, the LQR gains against the printed ones and the sampled-data check
//! of both designs — returned as a [`PaperStudy`]. Its report (figures,
//! CSVs, `metrics.json`, Markdown/HTML) is written by
//! [`crate::report::paper`].
//!
//! - [`runs`]: the run matrix and its parallel execution;
//! - [`claims`]: what the paper reports and the verdict of the simulation;
//! - [`cost`]: the computation per update, counted from each design's
//!   structure (no timing: the study's output is the same bytes on every
//!   run);
//! - [`margins`]: gain, phase, delay and disk margins of the three designs.

pub mod claims;
pub mod cost;
pub mod margins;
pub mod runs;

use serde::Serialize;

pub use claims::{ClaimCheck, Verdict};
pub use cost::OpsPerUpdate;
pub use runs::{PaperRun, Variant, fly_all};

use crate::analysis::loops::{LoopPath, spec_sampled_data_check, spec_spectral_radius};
use crate::analysis::stability::{
    SampledDataCheck, StabilityError, sampled_data_check_12, sampled_spectral_radius,
};
use crate::controllers::lqr::{
    Gain, LqrDesignResult, LqrOptions, QOrder, design, paper_printed_gain,
};
use crate::controllers::{ControllerSpec, DesignContext};
use crate::flight::batch::Engine;
use crate::model::{QuadParams, hover_linearization};
use crate::scenario::presets::PAPER_DT;
use crate::studies::error::StudyError;

/// The LQR gains: the paper's printed K and the two readings of its Q.
#[derive(Debug, Clone)]
pub struct PaperGains {
    /// K as printed in eq. (27).
    pub paper_printed: Gain,
    /// K with Q read in the order of the paper's A matrix.
    pub q_paper_a: Gain,
    /// K with Q read in eq. (13) order.
    pub q_eq13: Gain,
    /// Riccati residual of the paper-A-order design.
    pub residual_q_paper_a: f64,
    /// Riccati residual of the eq.-13-order design.
    pub residual_q_eq13: f64,
}

/// The sampled-data finding: both designs under a zero-order hold.
#[derive(Debug, Clone, Serialize)]
pub struct SampledData {
    /// The continuous LQR at the report's control period.
    pub lqr: SampledDataCheck,
    /// The PID cascade at the report's control period.
    pub pid: SampledDataCheck,
    /// Spectral radius of the LQR loop at 1 kHz.
    pub lqr_rho_at_1khz: f64,
    /// Spectral radius of the PID loop at 1 kHz.
    pub pid_rho_at_1khz: f64,
}

/// Everything the reproduction found.
#[derive(Debug, Clone)]
pub struct PaperStudy {
    /// The Table I parameters every flight uses.
    pub params: QuadParams,
    /// Every flight, in report order (each with its re-flight under rotor
    /// limits).
    pub runs: Vec<PaperRun>,
    /// Case 2 on the paper's Euler-angle rigid body (`nonlinear-euler`),
    /// every variant: what the Euler singularity does to it.
    pub euler_case2: Vec<PaperRun>,
    /// Every checked claim.
    pub claims: Vec<ClaimCheck>,
    /// The LQR gains.
    pub gains: PaperGains,
    /// The sampled-data check of both designs.
    pub sampled: SampledData,
    /// The operations of one update of each controller.
    pub ops_per_update: OpsPerUpdate,
    /// Robustness margins of the PID cascade, the LQR and the DLQR.
    pub margins: margins::PaperMargins,
}

fn to_dyn<const R: usize, const C: usize>(
    m: &nalgebra::SMatrix<f64, R, C>,
) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_column_slice(R, C, m.as_slice())
}

/// The paper's PID cascade designed for `params` at `period`.
fn pid_at(params: &QuadParams, period: f64) -> (ControllerSpec, DesignContext) {
    let ctx = DesignContext {
        params: *params,
        control_period: period,
    };
    (ControllerSpec::Pid(Box::default()), ctx)
}

/// A feedback controller's sampled-data figure, which always exists.
fn feedback<T>(v: Option<T>) -> Result<T, StudyError> {
    v.ok_or_else(|| {
        StudyError::Stability(StabilityError::Unsupported {
            field: "controller".into(),
            reason: "the PID cascade has no feedback".into(),
        })
    })
}

/// Flies the whole reproduction on `engine` (every engine gives the same
/// study) and checks every claim.
///
/// The flights (the matrix and the Euler-angle case 2, one call of
/// [`crate::flight::batch::fly_batch`]) run beside the designs, the
/// sampled-data checks and the margins, so no thread waits at a barrier
/// between them; every part is a
/// deterministic function of the parameters, so the study is the same
/// whatever the scheduling.
pub fn run(engine: Engine) -> Result<PaperStudy, StudyError> {
    let params = QuadParams::default();
    let (flown, analyses) = rayon::join(|| fly_all(engine), || analyses(&params));
    let (runs, euler_case2) = flown?;
    let Analyses {
        k_a,
        k_b,
        sampled,
        margins,
    } = analyses?;
    let ops_per_update = OpsPerUpdate::paper();
    let claims = claims::check_claims(&runs, &ops_per_update);
    Ok(PaperStudy {
        params,
        runs,
        claims,
        gains: PaperGains {
            paper_printed: paper_printed_gain(),
            q_paper_a: k_a.k,
            q_eq13: k_b.k,
            residual_q_paper_a: k_a.solution.residual,
            residual_q_eq13: k_b.solution.residual,
        },
        sampled,
        ops_per_update,
        euler_case2,
        margins,
    })
}

/// What the study computes beside its flights.
struct Analyses {
    /// The LQR with Q in the paper's A-matrix order.
    k_a: LqrDesignResult,
    /// The LQR with Q in eq. (13) order.
    k_b: LqrDesignResult,
    sampled: SampledData,
    margins: margins::PaperMargins,
}

/// The two LQR designs, the sampled-data checks and the margins.
fn analyses(params: &QuadParams) -> Result<Analyses, StudyError> {
    let k_a = design(params, &LqrOptions::default(), PAPER_DT)?;
    let k_b = design(
        params,
        &LqrOptions {
            q_order: QOrder::Eq13,
            ..LqrOptions::default()
        },
        PAPER_DT,
    )?;
    let lin = hover_linearization(params, 0.0);
    let sampled = SampledData {
        lqr: sampled_data_check_12(&lin.a, &lin.b, &k_a.k, PAPER_DT)?,
        pid: {
            let (spec, ctx) = pid_at(params, PAPER_DT);
            feedback(spec_sampled_data_check(
                &spec,
                &ctx,
                params,
                LoopPath::default(),
            )?)?
        },
        lqr_rho_at_1khz: sampled_spectral_radius(
            &to_dyn(&lin.a),
            &to_dyn(&lin.b),
            &to_dyn(&k_a.k),
            1e-3,
        )?,
        pid_rho_at_1khz: {
            let (spec, ctx) = pid_at(params, 1e-3);
            feedback(spec_spectral_radius(
                &spec,
                &ctx,
                params,
                LoopPath::default(),
            )?)?
        },
    };
    Ok(Analyses {
        margins: margins::paper_margins(params, PAPER_DT)?,
        k_a,
        k_b,
        sampled,
    })
}
