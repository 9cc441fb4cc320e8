//! Newton refinement of a Riccati solution, shared by the CARE
//! (Newton–Kleinman: each step a Lyapunov solve, Kleinman 1968) and the DARE
//! (Hewer 1971: each step a Stein solve), and the tolerances both use.

use nalgebra::DMatrix;

use super::care::Residual;
use super::error::LinalgError;
use super::validate::symmetrize;

/// Below this relative residual a solution is at rounding level: refinement
/// stops there, and a split solution is returned without a whole solve.
pub(crate) const REFINE_TARGET: f64 = 1e-14;
/// Solutions whose final relative residual exceeds this are rejected.
pub(crate) const ACCEPT_TOL: f64 = 1e-8;
/// A step that leaves more than this fraction of the residual has met the
/// rounding floor: it is kept, and no further step is tried. Newton's
/// method lowers the residual quadratically near the solution and by a
/// factor of about two per step in its slowest (initial) phase; steps that
/// lower it by less than 10 % are rounding noise (on a dense 96-state CARE:
/// 3.6e-11 → 7.4e-14, then 7.0e-14, 6.3e-14, 6.1e-14, 6.7e-14 — four
/// Lyapunov solves for nothing).
const FLOOR_RATIO: f64 = 0.9;

/// Refines `p` (with residual `best`) by at most `max_steps` Newton steps
/// `P ← sym(P + correction(P, residual))`, keeping a step only while it
/// lowers the relative residual; stops at [`REFINE_TARGET`], when the
/// correction cannot be computed, when a step does not help, or after a
/// step that helps by less than 10 % ([`FLOOR_RATIO`]). Returns the
/// best `P`, its residual and the number of steps tried.
pub(crate) fn refine(
    mut p: DMatrix<f64>,
    mut best: Residual,
    max_steps: usize,
    correction: impl Fn(&DMatrix<f64>, &Residual) -> Option<DMatrix<f64>>,
    residual: impl Fn(&DMatrix<f64>) -> Result<Residual, LinalgError>,
) -> (DMatrix<f64>, Residual, usize) {
    let mut steps = 0;
    while best.rel > REFINE_TARGET && steps < max_steps {
        let Some(delta) = correction(&p, &best) else {
            break;
        };
        let mut p_new = &p + delta;
        symmetrize(&mut p_new);
        steps += 1;
        match residual(&p_new) {
            Ok(cand) if cand.rel < best.rel => {
                let at_floor = cand.rel > FLOOR_RATIO * best.rel;
                p = p_new;
                best = cand;
                if at_floor {
                    break;
                }
            }
            _ => break,
        }
    }
    (p, best, steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs [`refine`] on a scalar "P" whose residual after step k is
    /// `seq[k]`; returns (steps tried, final residual, final P).
    fn run(seq: &[f64]) -> (usize, f64, f64) {
        let at = |p: &DMatrix<f64>| Residual {
            rel: seq[p[(0, 0)] as usize],
            res: DMatrix::zeros(1, 1),
            k: DMatrix::zeros(1, 1),
        };
        let p0 = DMatrix::zeros(1, 1);
        let best = at(&p0);
        let (p, best, steps) = refine(
            p0,
            best,
            seq.len() - 1,
            |_, _| Some(DMatrix::from_element(1, 1, 1.0)),
            |p| Ok(at(p)),
        );
        (steps, best.rel, p[(0, 0)])
    }

    #[test]
    fn stops_after_a_step_that_helps_by_less_than_ten_percent() {
        // 3.6e-11 → 7.4e-14 is progress, 7.0e-14 is kept but ends it.
        assert_eq!(
            run(&[3.6e-11, 7.4e-14, 7.0e-14, 6.3e-14, 6.1e-14]),
            (2, 7.0e-14, 2.0)
        );
    }

    #[test]
    fn keeps_going_while_each_step_helps_and_stops_at_the_target() {
        // Newton's slow initial phase (halving) is not mistaken for the floor.
        assert_eq!(
            run(&[1e-9, 5e-10, 2.5e-10, 1e-12, 5e-15, 1e-15]),
            (4, 5e-15, 4.0)
        );
    }

    #[test]
    fn a_step_that_does_not_help_is_dropped() {
        assert_eq!(run(&[1e-12, 2e-12, 1e-16]), (1, 1e-12, 0.0));
    }
}
