//! The batched engine: `L` flights flown in lockstep, one per lane of the
//! plant state held as structure of arrays ([`Lanes`]), so that the RK4
//! stages of all `L` plants run as vector instructions.
//!
//! It is [`super::engine`]'s loop, step for step, for flights that share
//! their timing and controller design and differ in anything else a lane
//! carries: reference, plant parameters, actuator (rotor limits, motor
//! lag), sensor and disturbance realizations, initial state. Each lane
//! gives exactly the [`SimResult`] the scalar engine gives for that flight,
//! to the bit: the lane-wise plant and controller use the scalar
//! operations in the same order (see [`crate::model::lanes`]). Rotors
//! without motor lag (ideal, or with speed limits) are commanded
//! lane-wise too ([`RotorsLanes`]; a command beyond a lane's limits is
//! desaturated by its scalar mixer); what is not lane-wise — the actuator
//! of a batch with motor lag on some lane (mixer, saturation, lag: one call
//! per lane per control update and per RK4 stage), the sensor, the
//! disturbance, the 12-state view (three `atan2` for the quaternion plant,
//! when the controller or the log needs it), the log — is the scalar code
//! called lane by lane.
//!
//! Each lane logs into the log it brings ([`LaneLog`]): the full
//! [`Trajectory`], or, for a flight whose trajectory is not kept, only the
//! columns its headline figures read ([`ColumnLog`]).
//!
//! A lane that stops (diverged, or its command is not finite) is masked:
//! it keeps its last valid state, the others fly on, and the batch ends
//! when the time is up or every lane has stopped.

use super::columns::ColumnLog;
use super::controller::Controller;
use super::disturbance::Disturbance;
use super::engine::{SimConfig, SimError, SimResult, divergence, nonfinite_output};
use super::log::Trajectory;
use super::plant::Plant;
use super::reference::ReferenceSignal;
use super::sensor::Sensor;
use super::status::{Divergence, RunStatus};
use crate::model::actuator_lanes::RotorsLanes;
use crate::model::dynamics_lanes::ExternalLanes;
use crate::model::lanes::{Lanes, flat, flat_mut, lane_of, set_lane};
use crate::model::state::{INPUT_NAMES, STATE_NAMES};
use crate::model::{Actuator, Demand, External, Input, StateVec};

/// A plant integrated lane-wise: `L` plants of one kind (each lane its own
/// parameters) whose scalar plants ([`LanePlant::lane`]) give the 12-state
/// view, the embedding of the initial state and the divergence reasons.
///
/// Contract: lane `l` of [`derivative`](Self::derivative) and
/// [`finish_step`](Self::finish_step) has the bits of the scalar plant's
/// [`Plant::derivative`] and [`Plant::finish_step`]; a scalar plant with a
/// [`Plant::check`] of its own (the Euler-angle plant's singularity) has it
/// folded into [`within`](Self::within), which the engine follows by the
/// scalar engine's reasons in the scalar engine's order.
pub trait LanePlant<const N: usize, const L: usize>: Send + Sync {
    /// The scalar plant of a lane.
    type Lane: Plant<N>;
    /// Lane `l`'s scalar plant.
    fn lane(&self, l: usize) -> &Self::Lane;
    /// `ṡ` of every lane under applied wrench `u`, gyroscopic speed sum
    /// `omega_r` and external influences `ext`.
    fn derivative(
        &self,
        s: &[Lanes<L>; N],
        u: &[Lanes<L>; 4],
        omega_r: Lanes<L>,
        ext: &ExternalLanes<L>,
    ) -> [Lanes<L>; N];
    /// The state after a step, projected onto the plant's manifold.
    #[inline(always)]
    fn finish_step(&self, s: [Lanes<L>; N]) -> [Lanes<L>; N] {
        s
    }
    /// The 12-state view of every lane: lane `l` has the bits of
    /// [`Plant::view`] of lane `l`'s scalar plant (which is what this
    /// default computes).
    #[inline(always)]
    fn view(&self, s: &[Lanes<L>; N]) -> [Lanes<L>; 12] {
        let mut v = [Lanes::splat(0.0); 12];
        for l in 0..L {
            set_lane(
                &mut v,
                l,
                self.lane(l).view(&lane_of(s, l).into()).as_slice(),
            );
        }
        v
    }
    /// Per lane, whether the 12-state view of `s` is finite and within
    /// `limits` (`|x_i| <= limit_i` for every i), exactly as if the view
    /// were formed and compared, but without forming it, and passes the
    /// scalar plant's [`Plant::check`].
    fn within(&self, s: &[Lanes<L>; N], limits: &StateVec) -> [bool; L];
}

/// A controller updated lane-wise: `L` copies of one design, each with its
/// own internal state, all updated at the same time.
pub trait LaneController<const L: usize>: Send {
    /// The wrench of each lane for its measured state; lane `l` tracks lane
    /// `l` of `reference`. Lanes not `active` have stopped: their output
    /// is not used (a controller may skip them).
    fn update(
        &mut self,
        t: f64,
        measured: &[Lanes<L>; 12],
        reference: &LaneReference<L>,
        active: [bool; L],
    ) -> [Lanes<L>; 4];
}

/// The references of a batch's lanes at a control update, as a
/// [`LaneController`] reads them: one state for all lanes when they share
/// it (a sweep's flights; read as a broadcast, entry by entry, as needed),
/// else each lane's.
#[derive(Debug, Clone)]
pub struct LaneReference<const L: usize> {
    shared: bool,
    /// Each lane's reference (only the first's when shared).
    now: [StateVec; L],
    /// The same lane-wise (not used when shared).
    lanes: [Lanes<L>; 12],
}

impl<const L: usize> LaneReference<L> {
    /// Entry `i` of every lane's reference.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Lanes<L> {
        if self.shared {
            Lanes::splat(self.now[0][i])
        } else {
            self.lanes[i]
        }
    }

    /// Lane `l`'s reference.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> &StateVec {
        &self.now[if self.shared { 0 } else { l }]
    }
}

/// Any scalar [`Controller`] in a batch: one instance per lane, each
/// updated in turn (the fallback for controllers without a lane-wise
/// implementation; the same bits by construction).
pub struct PerLane<const L: usize>(pub [Box<dyn Controller>; L]);

impl<const L: usize> LaneController<L> for PerLane<L> {
    fn update(
        &mut self,
        t: f64,
        measured: &[Lanes<L>; 12],
        reference: &LaneReference<L>,
        active: [bool; L],
    ) -> [Lanes<L>; 4] {
        let mut u = [Lanes::splat(0.0); 4];
        for (l, c) in self.0.iter_mut().enumerate() {
            if active[l] {
                let x = StateVec::from(lane_of(measured, l));
                let r = reference.lane(l);
                set_lane(&mut u, l, c.update(t, &x, r).as_slice());
            }
        }
        u
    }
}

/// What a lane records of its flight: the full trajectory, or only the
/// columns its headline figures read (a flight whose trajectory is not
/// kept; see [`ColumnLog`]).
///
/// The variants differ in size (17 column headers against 5); a log is held
/// once per lane and written every sample, so it is not boxed.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
pub enum LaneLog {
    /// Every sample, as [`Trajectory`]; returned in the result.
    Trajectory(Trajectory),
    /// The headline's columns; returned beside the result (whose
    /// trajectory is then empty).
    Columns(ColumnLog),
}

impl LaneLog {
    /// Empties the log for a run of at most `n` samples, keeping its memory.
    fn clear_for(&mut self, n: usize) {
        match self {
            Self::Trajectory(log) => log.clear_for(n),
            Self::Columns(log) => log.clear_for(n),
        }
    }

    /// Appends one sample.
    #[inline(always)]
    fn push(&mut self, t: f64, x: &StateVec, r: &StateVec, u: &Input, omega: [f64; 4]) {
        match self {
            Self::Trajectory(log) => log.push(t, x, r, u, omega),
            Self::Columns(log) => log.push(t, x, r, u),
        }
    }

    /// Appends one sample whose state is lane `l` of `x` (the columns
    /// read only the states they keep).
    #[inline(always)]
    fn push_lane<const L: usize>(
        &mut self,
        t: f64,
        x: &[Lanes<L>; 12],
        l: usize,
        r: &StateVec,
        u: &Input,
        omega: [f64; 4],
    ) {
        match self {
            Self::Trajectory(log) => log.push(t, &lane_of(x, l).into(), r, u, omega),
            Self::Columns(log) => log.push_with(t, |i| x[i].0[l], r, u),
        }
    }

    /// The time of the last sample.
    fn last_t(&self) -> Option<f64> {
        match self {
            Self::Trajectory(log) => log.t.last().copied(),
            Self::Columns(log) => log.time().last().copied(),
        }
    }
}

/// A lane's run: its result, and its columns when it logged
/// [`LaneLog::Columns`] (the result's trajectory is then empty).
#[derive(Debug)]
pub struct LaneRun {
    /// What the scalar engine returns for the flight (but the trajectory,
    /// when the lane logged columns).
    pub result: SimResult,
    /// The headline's columns of the flight, if it logged them.
    pub columns: Option<ColumnLog>,
}

/// What each lane of a batch brings besides the plant and controller: its
/// actuator, sensor, disturbance, initial state and the log to fill
/// (emptied first; pass one with room for the run to reuse its memory).
pub struct Lane<S, D> {
    /// Rotors of this flight.
    pub actuator: Actuator,
    /// What its controller sees.
    pub sensor: S,
    /// What acts on its airframe; `None` for calm air (every step's
    /// influences are exactly zero, so it is not asked).
    pub disturbance: Option<D>,
    /// Initial 12-state.
    pub x0: StateVec,
    /// The log to fill.
    pub log: LaneLog,
    /// Whether the lane flies: a lane that fills a partial batch is
    /// stopped before the first step (it costs none of the per-lane work;
    /// its result is not a flight, to be dropped).
    pub used: bool,
}

/// A lane's record of its run, as the scalar engine keeps it.
struct Record {
    status: RunStatus,
    /// The lane's initial 12-state until its first step (`stale` after
    /// it: the view of its state is then formed when the run needs it).
    x: StateVec,
    stale: bool,
    r: StateVec,
    updates: usize,
    saturated: usize,
    peak: f64,
    demand: Demand,
    last_t: f64,
}

impl Record {
    /// Stops the lane with `reason` at `time`.
    fn stop(&mut self, time: f64, reason: Divergence) {
        self.status = RunStatus::Diverged { time, reason };
    }
}

/// Flies `L` flights of `plant` in lockstep under `controller`, each lane
/// with its own [`Lane`] parts, lane `l` tracking `references[l]` (lanes
/// that pass the same object evaluate it once), with timing `cfg`.
/// Returns each lane's result, the same as [`super::Simulation::run`] of
/// that flight alone (with its log as the lane asked for it).
///
/// Inlined into its caller, so that the vector width is the one the caller
/// is compiled for (e.g. a function with `#[target_feature(enable =
/// "avx512f")]`).
///
/// # Errors
/// A timing the engine cannot run ([`SimConfig::steps`]).
#[inline(always)]
pub fn simulate_lanes<const N: usize, const L: usize, P, C, R, S, D>(
    plant: &P,
    controller: &mut C,
    references: [&R; L],
    lanes: [Lane<S, D>; L],
    cfg: &SimConfig,
) -> Result<[LaneRun; L], SimError>
where
    P: LanePlant<N, L>,
    C: LaneController<L> + ?Sized,
    R: ReferenceSignal + ?Sized,
    S: Sensor,
    D: Disturbance,
{
    let (steps, ratio) = cfg.steps()?;
    let dt = cfg.dt;
    let samples = steps / cfg.log_every + 2;
    let mut lanes = lanes;
    for lane in &mut lanes {
        lane.log.clear_for(samples);
    }
    let mut s: [Lanes<L>; N] = [Lanes::splat(0.0); N];
    for (l, lane) in lanes.iter().enumerate() {
        set_lane(&mut s, l, plant.lane(l).embed(&lane.x0).as_slice());
    }
    let mut refs = References::new(references);
    refs.at(0.0);
    let mut rec: [Record; L] = std::array::from_fn(|l| {
        let x0 = lanes[l].x0;
        let status = match (0..12).find(|&i| !x0[i].is_finite()) {
            Some(i) => RunStatus::Diverged {
                time: 0.0,
                reason: Divergence::NonFinite {
                    quantity: STATE_NAMES[i].to_string(),
                },
            },
            None => RunStatus::Completed,
        };
        Record {
            status,
            x: x0,
            stale: false,
            r: *refs.of(l),
            updates: 0,
            saturated: 0,
            peak: 0.0,
            demand: lanes[l].actuator.demand_record(),
            last_t: 0.0,
        }
    });
    let mut active: [bool; L] = std::array::from_fn(|l| lanes[l].used && rec[l].status.completed());
    // A lane that is not active (unused, stopped) flies on in lockstep with
    // the others, its results discarded, from its plant's state at rest at
    // every step: a state whose every part takes the vector path (a frozen
    // tumbling attitude would send its angles to `libm::sincos` at every
    // derivative, for the rest of the batch).
    let mut rest = [Lanes::splat(0.0); N];
    for l in 0..L {
        set_lane(
            &mut rest,
            l,
            plant.lane(l).embed(&StateVec::zeros()).as_slice(),
        );
    }
    for (si, ri) in s.iter_mut().zip(&rest) {
        *si = Lanes::select(active, *si, *ri);
    }
    // The 12-state of every lane as the controller and the log take it:
    // the initial states at the first step, then the lane-wise view of
    // `s`, formed only at a step that updates or logs.
    let mut view = [Lanes::splat(0.0); 12];
    for (l, lane) in lanes.iter().enumerate() {
        set_lane(&mut view, l, lane.x0.as_slice());
    }
    // Perfect sensors hand the controller the view as it is.
    let perfect = lanes.iter().all(|l| l.sensor.is_perfect());
    // Lanes without motor lag hold their output between updates.
    let held: [bool; L] = std::array::from_fn(|l| lanes[l].actuator.held_output().is_some());
    let all_held = held.iter().all(|h| *h);
    let mut rotors = RotorsLanes::new(std::array::from_fn(|l| &lanes[l].actuator));
    let (mut u_held, mut om_held) = ([Lanes::splat(0.0); 4], Lanes::splat(0.0));
    let mut measured = [Lanes::splat(0.0); 12];
    let mut ext = ExternalLanes::new(&[External::default(); L]);
    let calm = lanes.iter().all(|l| l.disturbance.is_none());
    let (mut to_update, mut to_log) = (0usize, 0usize);
    let limits = cfg.bounds.limits();
    // `refs` holds the references of the last control update: a lane's
    // record takes its own when the lane stops (and at the end), not at
    // every update.
    let mut was_active = active;
    let mut k = 0usize;
    while k < steps && active.iter().any(|a| *a) {
        was_active = active;
        let t = k as f64 * dt;
        if (to_update == 0 || to_log == 0) && k > 0 {
            view = plant.view(&s);
        }
        if to_update == 0 {
            to_update = ratio;
            refs.at(t);
            let seen = if perfect {
                &view
            } else {
                for l in (0..L).filter(|&l| active[l]) {
                    let m = lanes[l].sensor.measure(t, &lane_of(&view, l).into());
                    set_lane(&mut measured, l, m.as_slice());
                }
                &measured
            };
            let u = controller.update(t, seen, &refs.now, active);
            if let Some(rotors) = &mut rotors {
                // The lanes with a non-finite output, found lane-wise; only
                // theirs are searched for the quantity to name.
                let mut finite = [true; L];
                for ui in &u {
                    for (f, ok) in finite.iter_mut().zip(ui.is_finite()) {
                        *f &= ok;
                    }
                }
                let live = active;
                for l in (0..L).filter(|&l| live[l] && !finite[l]) {
                    if let Some(i) = (0..4).find(|&i| !u[i].0[l].is_finite()) {
                        let quantity = format!("controller output {}", INPUT_NAMES[i]);
                        rec[l].stop(t, Divergence::NonFinite { quantity });
                        active[l] = false;
                    }
                }
                let done = rotors.command(&u, active);
                let live = active;
                for l in (0..L).filter(|&l| live[l]) {
                    if done.took[l] {
                        rec[l].updates += 1;
                        rec[l].saturated += usize::from(done.clamped[l]);
                        continue;
                    }
                    // The scalar actuator names the non-finite quantity.
                    let ul = Input::from(lane_of(&u, l));
                    if let Err(quantity) = lanes[l].actuator.try_command(t, &ul, k == 0) {
                        rec[l].stop(t, Divergence::NonFinite { quantity });
                    }
                    active[l] = false;
                }
                (u_held, om_held) = rotors.held();
            }
            let live = if rotors.is_some() { [false; L] } else { active };
            for l in (0..L).filter(|&l| live[l]) {
                let ul = Input::from(lane_of(&u, l));
                let a = &mut lanes[l].actuator;
                let rl = &mut rec[l];
                if let Some(i) = (0..4).find(|&i| !ul[i].is_finite()) {
                    let quantity = format!("controller output {}", INPUT_NAMES[i]);
                    rl.stop(t, Divergence::NonFinite { quantity });
                    active[l] = false;
                    continue;
                }
                match a.try_command(t, &ul, k == 0) {
                    Ok(clamped) => rl.saturated += usize::from(clamped),
                    Err(quantity) => {
                        rl.stop(t, Divergence::NonFinite { quantity });
                        active[l] = false;
                        continue;
                    }
                }
                a.record_demand(&ul, &mut rl.demand);
                rl.updates += 1;
                let w = a.speeds_at(t).iter().fold(0.0, |m: f64, w| m.max(w.abs()));
                rl.peak = rl.peak.max(w);
                if let Some((ua, om)) = a.held_output() {
                    set_lane(&mut u_held, l, ua.as_slice());
                    om_held.0[l] = om;
                }
            }
        }
        to_update -= 1;
        if to_log == 0 {
            to_log = cfg.log_every;
            let live = active;
            for l in (0..L).filter(|&l| live[l]) {
                let (ua, omega) = output(&rotors, &lanes[l].actuator, l, t);
                if let Some(quantity) = nonfinite_output(&ua, &omega) {
                    rec[l].stop(t, Divergence::NonFinite { quantity });
                    active[l] = false;
                    continue;
                }
                lanes[l].log.push_lane(t, &view, l, refs.of(l), &ua, omega);
            }
        }
        to_log -= 1;
        if !active.iter().any(|a| *a) {
            break;
        }
        if !calm {
            for l in (0..L).filter(|&l| active[l]) {
                if let Some(d) = &mut lanes[l].disturbance {
                    ext.set(l, &d.at(t, dt));
                }
            }
        }
        let e = &ext;
        let h2 = 0.5 * dt;
        let (k1, k2, k3, k4) = if all_held {
            let (u, o) = (&u_held, om_held);
            let k1 = plant.derivative(&s, u, o, e);
            let k2 = plant.derivative(&axpy(&s, &k1, h2), u, o, e);
            let k3 = plant.derivative(&axpy(&s, &k2, h2), u, o, e);
            let k4 = plant.derivative(&axpy(&s, &k3, dt), u, o, e);
            (k1, k2, k3, k4)
        } else {
            // Motor lag: each stage at its own time (t + dt/2 twice).
            let (u1, o1) = lag_output(&lanes, active, held, t, &u_held, om_held);
            let (u2, o2) = lag_output(&lanes, active, held, t + h2, &u_held, om_held);
            let (u4, o4) = lag_output(&lanes, active, held, t + dt, &u_held, om_held);
            let k1 = plant.derivative(&s, &u1, o1, e);
            let k2 = plant.derivative(&axpy(&s, &k1, h2), &u2, o2, e);
            let k3 = plant.derivative(&axpy(&s, &k2, h2), &u2, o2, e);
            let k4 = plant.derivative(&axpy(&s, &k3, dt), &u4, o4, e);
            (k1, k2, k3, k4)
        };
        let sixth = dt / 6.0;
        let mut next = s;
        // Element by element over the flat arrays (`lanes::flat`: no
        // gathers at 8 lanes).
        let (f1, f2, f3, f4) = (flat(&k1), flat(&k2), flat(&k3), flat(&k4));
        for (j, n) in flat_mut(&mut next).iter_mut().enumerate() {
            *n += (f1[j] + (f2[j] + f3[j]) * 2.0 + f4[j]) * sixth;
        }
        let next = plant.finish_step(next);
        let t_next = (k + 1) as f64 * dt;
        let within = plant.within(&next, &limits);
        let live = active;
        for l in (0..L).filter(|&l| live[l] && !within[l]) {
            let lane = plant.lane(l);
            let view = lane.view(&lane_of(&next, l).into());
            if let Some(reason) = divergence(lane, &cfg.bounds, &view) {
                let r = &mut rec[l];
                r.stop(t_next, reason);
                r.last_t = t;
                active[l] = false;
            }
        }
        // A lane that stopped in this step (here, at its update or at its
        // log) keeps the state and reference it stopped with; then it goes
        // to rest.
        if active != was_active {
            settle(&mut rec, was_active, active, &refs, plant, &s);
        }
        for (i, si) in s.iter_mut().enumerate() {
            *si = Lanes::select(active, next[i], rest[i]);
        }
        for (l, r) in rec.iter_mut().enumerate() {
            if active[l] {
                r.stale = true;
                r.last_t = t_next;
            }
        }
        k += 1;
    }
    // The lanes active when the loop ended, and those that stopped in its
    // last step.
    settle(&mut rec, was_active, [false; L], &refs, plant, &s);
    Ok(std::array::from_fn(|l| {
        let r = &mut rec[l];
        let placeholder = LaneLog::Trajectory(Trajectory::default());
        let mut log = std::mem::replace(&mut lanes[l].log, placeholder);
        if log.last_t().is_none_or(|tl| tl < r.last_t) {
            let (ua, omega) = output(&rotors, &lanes[l].actuator, l, r.last_t);
            if nonfinite_output(&ua, &omega).is_none() {
                log.push(r.last_t, &r.x, &r.r, &ua, omega);
            }
        }
        if let Some(rotors) = &rotors {
            r.peak = rotors.peak_rotor_speed(l);
            r.demand = rotors.demand(l);
        }
        let (trajectory, columns) = match log {
            LaneLog::Trajectory(log) => (log, None),
            LaneLog::Columns(log) => (Trajectory::default(), Some(log)),
        };
        let result = SimResult {
            status: r.status.clone(),
            trajectory,
            final_state: r.x,
            final_time: r.last_t,
            control_updates: r.updates,
            saturated_updates: r.saturated,
            peak_rotor_speed: r.peak,
            demand: r.demand,
        };
        LaneRun { result, columns }
    }))
}

/// The lanes active before (`was`) and not now (`now`) record what they
/// stopped with: the reference of the last control update and, if a step
/// has begun since their state was last recorded, their state in `s`.
#[inline(always)]
fn settle<const N: usize, const L: usize, P, R>(
    rec: &mut [Record; L],
    was: [bool; L],
    now: [bool; L],
    refs: &References<'_, R, L>,
    plant: &P,
    s: &[Lanes<L>; N],
) where
    P: LanePlant<N, L>,
    R: ReferenceSignal + ?Sized,
{
    for (l, rl) in rec.iter_mut().enumerate() {
        if was[l] && !now[l] {
            rl.r = *refs.of(l);
            if rl.stale {
                rl.x = plant.lane(l).view(&lane_of(s, l).into());
                rl.stale = false;
            }
        }
    }
}

/// The reference signal of every lane and their values at the last
/// control update, evaluated once when all lanes pass the same signal (a
/// sweep's flights).
struct References<'a, R: ?Sized, const L: usize> {
    signals: [&'a R; L],
    now: LaneReference<L>,
}

impl<'a, R: ReferenceSignal + ?Sized, const L: usize> References<'a, R, L> {
    fn new(signals: [&'a R; L]) -> Self {
        Self {
            now: LaneReference {
                shared: signals.iter().all(|r| std::ptr::eq(*r, signals[0])),
                now: [StateVec::zeros(); L],
                lanes: [Lanes::splat(0.0); 12],
            },
            signals,
        }
    }

    /// Evaluates every lane's reference at `t`.
    #[inline(always)]
    fn at(&mut self, t: f64) {
        let now = &mut self.now;
        if now.shared {
            now.now[0] = self.signals[0].at(t);
        } else {
            for (l, (n, r)) in now.now.iter_mut().zip(self.signals).enumerate() {
                *n = r.at(t);
                set_lane(&mut now.lanes, l, n.as_slice());
            }
        }
    }

    /// Lane `l`'s reference.
    #[inline(always)]
    fn of(&self, l: usize) -> &StateVec {
        self.now.lane(l)
    }
}

/// Lane `l`'s applied wrench and rotor speeds at `t`: from the lane-wise
/// `rotors` when the batch has them, else from its actuator.
#[inline(always)]
fn output<const L: usize>(
    rotors: &Option<RotorsLanes<L>>,
    actuator: &Actuator,
    l: usize,
    t: f64,
) -> (Input, [f64; 4]) {
    match rotors {
        Some(rotors) => {
            let (u, w) = rotors.output(l);
            (Input::from(u), w)
        }
        None => (actuator.output_at(t).0, actuator.speeds_at(t)),
    }
}

/// The wrench and gyroscopic speed sum of every lane at stage time `tau`:
/// `held` lanes' from `u`, `om`, the others' (motor lag) from their
/// actuator at that time.
#[inline(always)]
fn lag_output<S, D, const L: usize>(
    lanes: &[Lane<S, D>; L],
    active: [bool; L],
    held: [bool; L],
    tau: f64,
    u: &[Lanes<L>; 4],
    om: Lanes<L>,
) -> ([Lanes<L>; 4], Lanes<L>) {
    let (mut u, mut om) = (*u, om);
    for l in (0..L).filter(|&l| active[l] && !held[l]) {
        let (ul, o) = lanes[l].actuator.output_at(tau);
        for (ui, v) in u.iter_mut().zip(ul.iter()) {
            ui.0[l] = *v;
        }
        om.0[l] = o;
    }
    (u, om)
}

/// `x + k·h`, element by element (an RK4 stage's argument).
#[inline(always)]
fn axpy<const N: usize, const L: usize>(
    x: &[Lanes<L>; N],
    k: &[Lanes<L>; N],
    h: f64,
) -> [Lanes<L>; N] {
    let mut out = *x;
    // Element by element over the flat arrays (`lanes::flat`: no gathers
    // at 8 lanes).
    for (o, ki) in flat_mut(&mut out).iter_mut().zip(flat(k)) {
        *o += *ki * h;
    }
    out
}
