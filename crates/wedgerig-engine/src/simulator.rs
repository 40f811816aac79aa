//! the simulator: a mechanism, its integrator and the decimated output, advanced in chunks.

use std::time::{Duration, Instant};

use nalgebra::UnitQuaternion;

use crate::body::Motion;
use crate::driver::HermitePath;
use crate::error::{ModelError, SimError, SimErrorKind};
use crate::integrator::{Integrator, OdeProblem, SolverSettings, SolverStats, TrBdf2};
use crate::mechanism::Mechanism;
use crate::model::Model;
use crate::output::{self, OutputPlan};

/// Runs a [`Model`]: call [`Simulator::advance_to`] as often as needed (a caller can show
/// progress between calls), then read the samples. Memory grows with the number of output
/// samples only, never with the number of integrator steps. A clone is an exact copy of the
/// run (state, friction anchors, step size, Newton matrix): advancing both gives the same bits.
#[derive(Clone)]
pub struct Simulator {
    mech: Mechanism,
    integ: TrBdf2,
    output_dt: f64,
    next_sample: u64,
    names: Vec<String>,
    plan: OutputPlan,
    times: Vec<f64>,
    data: Vec<f64>,
    breakpoints: Vec<f64>,
    r0: Vec<UnitQuaternion<f64>>,
    y_buf: Vec<f64>,
    q_buf: Vec<f64>,
    failure: Option<SimError>,
    stall: StallGuard,
}

/// Watches the progress of a run (see [`SolverSettings::stall_steps`] and
/// [`SolverSettings::stall_min_rate`]); wall time counts only while the simulator integrates.
#[derive(Clone, Copy, Debug)]
struct StallGuard {
    max_small_steps: u64,
    small_step: f64,
    min_rate: f64,
    window: f64,
    small_steps: u64,
    window_t0: f64,
    window_wall: f64,
}

impl StallGuard {
    fn new(s: &SolverSettings) -> Self {
        Self {
            max_small_steps: s.stall_steps,
            small_step: 10.0 * s.min_step,
            min_rate: s.stall_min_rate,
            window: s.stall_window,
            small_steps: 0,
            window_t0: 0.0,
            window_wall: 0.0,
        }
    }

    /// After an accepted step from `t0` to `t1` that took `wall` seconds: why the run is
    /// stalled, if it is.
    fn check(&mut self, t0: f64, t1: f64, wall: f64) -> Option<String> {
        if t1 - t0 <= self.small_step {
            self.small_steps += 1;
        } else {
            self.small_steps = 0;
        }
        if self.max_small_steps > 0 && self.small_steps >= self.max_small_steps {
            return Some(format!(
                "{} consecutive steps no longer than {:.1e} s (10 × the minimum step)",
                self.small_steps, self.small_step
            ));
        }
        // one step counts at most 0.1 s: a longer one is the process being suspended (or
        // starved of the processor), not the integrator stalling
        self.window_wall += wall.min(0.1);
        if self.window_wall >= self.window {
            let rate = (t1 - self.window_t0) / self.window_wall;
            let wall = self.window_wall;
            self.window_t0 = t1;
            self.window_wall = 0.0;
            if self.min_rate > 0.0 && rate < self.min_rate {
                return Some(format!(
                    "{rate:.2e} s simulated per wall-clock second over the last {wall:.1} s, \
                     below the floor of {:.1e} s/s",
                    self.min_rate
                ));
            }
        }
        None
    }
}

impl Simulator {
    /// Validates `model` and `settings`, sets up the state at t = 0 and records the first
    /// sample. `output_rate_hz` (> 0) sets the decimated sample rate.
    pub fn new(
        model: Model,
        settings: SolverSettings,
        output_rate_hz: f64,
    ) -> Result<Self, ModelError> {
        model.validate()?;
        if let Some(what) = settings.problem() {
            return Err(ModelError::Settings { what });
        }
        if !(output_rate_hz.is_finite() && output_rate_hz > 0.0) {
            return Err(ModelError::Settings {
                what: format!("output rate {output_rate_hz} Hz must be > 0"),
            });
        }
        let mut breakpoints: Vec<f64> = model
            .bodies
            .iter()
            .filter_map(|b| match &b.motion {
                Motion::Driven { driver } => Some(driver.breakpoints()),
                _ => None,
            })
            .flatten()
            .chain(model.track.breakpoints())
            // where the frame passes a knot of the layout (κ' and θ' step there)
            .chain(model.layout.iter().flat_map(|l| {
                l.knots()
                    .iter()
                    .filter_map(|&s| model.track.time_at_distance(s))
                    .collect::<Vec<_>>()
            }))
            .collect();
        breakpoints.sort_by(|a, b| a.total_cmp(b));
        let mut mech = Mechanism::new(model);
        let r0 = mech.kin.iter().map(|k| k.pose.rotation).collect();
        let names = output::channel_names(&mech);
        // every channel is read by its name: refuse a name given twice
        let mut seen = std::collections::HashSet::new();
        if let Some(dup) = names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(ModelError::DuplicateChannel {
                channel: dup.clone(),
            });
        }
        let plan = OutputPlan::all(&mech);
        let y0 = mech.initial_state();
        let q0 = vec![0.0; mech.n_quadratures()];
        let mut integ = TrBdf2::new(settings);
        integ.init(&mut mech, 0.0, &y0, &q0);
        let mut s = Self {
            y_buf: y0.clone(),
            q_buf: q0.clone(),
            mech,
            integ,
            output_dt: 1.0 / output_rate_hz,
            next_sample: 0,
            names,
            plan,
            times: Vec::new(),
            data: Vec::new(),
            breakpoints,
            r0,
            failure: None,
            stall: StallGuard::new(&settings),
        };
        s.record(0.0, &y0, &q0);
        Ok(s)
    }

    /// Records only the channels called `names` (in that order) from now on; allowed before
    /// the first step only (the sample at t = 0 is recorded again). The cost of a sample is
    /// then that of the groups of values these channels need. An unknown name is refused.
    pub fn select_channels(&mut self, names: &[String]) -> Result<(), ModelError> {
        if self.integ.time() > 0.0 {
            return Err(ModelError::Settings {
                what: "channels can only be selected before the run starts".into(),
            });
        }
        self.plan =
            OutputPlan::select(&self.mech, names).map_err(|what| ModelError::Settings { what })?;
        self.names = names.to_vec();
        self.times.clear();
        self.data.clear();
        self.next_sample = 0;
        let (y, q) = (
            self.integ.state().to_vec(),
            self.integ.quadratures().to_vec(),
        );
        self.record(0.0, &y, &q);
        Ok(())
    }

    /// every channel the model can record, in the default order
    pub fn all_channel_names(&self) -> Vec<String> {
        output::channel_names(&self.mech)
    }

    fn record(&mut self, t: f64, y: &[f64], q: &[f64]) {
        output::write_planned_sample(
            &mut self.mech,
            t,
            y,
            q,
            &self.r0,
            &mut self.plan,
            &mut self.data,
        );
        self.times.push(t);
        self.next_sample += 1;
    }

    /// Integrates up to `t_end` (s), recording samples on the way. On failure the samples up
    /// to the failure are kept and the same error is returned by every later call.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        self.advance_until(t_end, None).map(|_| ())
    }

    /// Integrates towards `t_end` (s) until it is reached (returns true) or the wall clock
    /// passes `deadline` (returns false, after the step in progress; a later call goes on from
    /// there). Failures as in [`Simulator::advance_to`]; the stall guard of the settings turns
    /// a run that cannot advance into a [`SimErrorKind::Stalled`] failure.
    pub fn advance_until(
        &mut self,
        t_end: f64,
        deadline: Option<Instant>,
    ) -> Result<bool, SimError> {
        if let Some(e) = &self.failure {
            return Err(e.clone());
        }
        // times closer than this count as equal (round-off of summed steps)
        let eps = 1e-12 * t_end.abs().max(1.0);
        let mut clock = Instant::now();
        while t_end - self.integ.time() > eps {
            if deadline.is_some_and(|d| clock >= d) {
                return Ok(false);
            }
            // land exactly on the drivers' breakpoints
            let t = self.integ.time();
            let limit = self
                .breakpoints
                .iter()
                .copied()
                .find(|&b| b > t + eps)
                .map_or(t_end, |b| b.min(t_end));
            let t_new = match self.integ.step(&mut self.mech, limit) {
                Ok(t) => t,
                Err(e) => return Err(self.fail(e)),
            };
            // the last evaluation was the step's final Newton iterate: keep its anchors
            self.mech.hold_anchors();
            if let Some(body) = self.mech.non_finite_body(self.integ.state()) {
                let kind = SimErrorKind::NonFinite {
                    what: format!("the state of body '{body}'"),
                };
                return Err(self.fail(SimError { time: t, kind }));
            }
            // a wheelset that left its contact table: derailed, or the table is too narrow
            if let Some(what) = self.mech.wheelrail_outside() {
                let kind = SimErrorKind::OutOfTable { what };
                return Err(self.fail(SimError { time: t_new, kind }));
            }
            // stall guard: progress per step and per wall second
            let now = Instant::now();
            let wall = now.duration_since(clock).as_secs_f64();
            clock = now;
            if let Some(cause) = self.stall.check(t, t_new, wall) {
                let kind = SimErrorKind::Stalled {
                    cause,
                    involved: self.most_involved(),
                };
                return Err(self.fail(SimError { time: t_new, kind }));
            }
            // decimated output inside the step, with the friction anchors of the step
            loop {
                let ts = self.next_sample as f64 * self.output_dt;
                if ts > t_new + 1e-12 {
                    break;
                }
                let (mut y, mut q) = (
                    std::mem::take(&mut self.y_buf),
                    std::mem::take(&mut self.q_buf),
                );
                self.integ.interpolate(ts, &mut y, &mut q);
                self.record(ts, &y, &q);
                self.y_buf = y;
                self.q_buf = q;
            }
            // plastic friction update and quaternion projection
            let y = self.integ.state_mut();
            self.mech.accept_step(y);
            self.integ.state_changed(&mut self.mech);
        }
        Ok(true)
    }

    /// [`Simulator::advance_until`] with a wall-clock budget instead of a deadline.
    pub fn advance_for(&mut self, t_end: f64, budget: Duration) -> Result<bool, SimError> {
        self.advance_until(t_end, Some(Instant::now() + budget))
    }

    fn fail(&mut self, e: SimError) -> SimError {
        self.failure = Some(e.clone());
        e
    }

    /// "body 'name'" of the body that dominates the last local error estimate, with its most
    /// loaded closed contact.
    fn most_involved(&self) -> Option<String> {
        let i = self.integ.dominant_error_state()?;
        let b = self.mech.body_of_state(i)?;
        let mut s = format!("body '{}'", self.mech.model.bodies[b].name);
        if let Some(c) = self.mech.most_loaded_contact(b) {
            s += &format!(", contact '{}'", self.mech.model.contacts[c].name);
        }
        Some(s)
    }

    /// Records a sample at the current time unless the last sample is already there (so that
    /// an output ends exactly at the end of a run, off the regular sample grid).
    pub fn record_final_sample(&mut self) {
        let t = self.integ.time();
        if self.times.last().is_some_and(|&last| t > last + 1e-12) {
            let y = self.integ.state().to_vec();
            let q = self.integ.quadratures().to_vec();
            output::write_planned_sample(
                &mut self.mech,
                t,
                &y,
                &q,
                &self.r0,
                &mut self.plan,
                &mut self.data,
            );
            self.times.push(t);
        }
    }

    /// The equations of motion linearised about the current state, in minimal coordinates:
    /// per free body its c.g. position (m, world), small rotation φ (rad, body axes:
    /// q = q₀ ⊗ exp(φ/2)), velocity (m/s, world) and angular velocity (rad/s, body axes) — 12
    /// per body, in body order. Returns the row-major matrix A of ż = A·z and the coordinate
    /// names (`{body}.x … .rz, .vx … .wz`). Friction contacts enter in their current state
    /// (stuck: the stick spring; slipping: the slope of the Stribeck law), so a linearisation
    /// in stick and one in slip give the two sets of modes. Exact to first order about a
    /// state at rest (an equilibrium found by settling); about a moving state the quaternion
    /// rate's own dependence on ω is left out of the rotation rows.
    pub fn linearize(&mut self) -> (Vec<f64>, Vec<String>) {
        let (y, full) = self.dense_jacobian();
        let n = y.len();
        // minimal coordinates: T_in maps (δp, δφ, δv, δω) to δy, T_out back (δφ = 4·Gᵀ·δq)
        let bodies = self.free_bodies();
        let m = 12 * bodies.len();
        let mut t_in = vec![0.0; n * m];
        let mut t_out = vec![0.0; m * n];
        let mut names = Vec::with_capacity(m);
        for (k, &(b, o)) in bodies.iter().enumerate() {
            let c = 12 * k;
            let (w, x, yq, z) = (y[o + 3], y[o + 4], y[o + 5], y[o + 6]);
            // G = ½·∂(q ⊗ (0, φ))/∂φ, rows (w, x, y, z), columns φ
            let g = [[-x, -yq, -z], [w, -z, yq], [z, w, -x], [-yq, x, w]];
            for i in 0..3 {
                // position and velocity: identity
                t_in[(o + i) * m + c + i] = 1.0;
                t_out[(c + i) * n + o + i] = 1.0;
                t_in[(o + 7 + i) * m + c + 6 + i] = 1.0;
                t_out[(c + 6 + i) * n + o + 7 + i] = 1.0;
                t_in[(o + 10 + i) * m + c + 9 + i] = 1.0;
                t_out[(c + 9 + i) * n + o + 10 + i] = 1.0;
            }
            for (r, row) in g.iter().enumerate() {
                for (i, gv) in row.iter().enumerate() {
                    t_in[(o + 3 + r) * m + c + 3 + i] = 0.5 * gv;
                    t_out[(c + 3 + i) * n + o + 3 + r] = 2.0 * gv;
                }
            }
            names.extend(self.coordinate_names(b));
        }
        // A = T_out · J · T_in
        let jt = dense_product(&full, &t_in, n, n, m);
        (dense_product(&t_out, &jt, m, n, m), names)
    }

    /// [`Simulator::linearize`] in world-axis rotation coordinates, for spinning bodies (a
    /// wheelset rolling at V/r0): per free body x, y, z (m), a small rotation φ in **world**
    /// axes (q = exp(φ/2) ⊗ q₀), vx, vy, vz (m/s) and ω′ = δω + ω₀ × φ (rad/s, world; δω the
    /// change of the world angular velocity), 12 per body. With these coordinates φ̇ = ω′
    /// exactly to first order, and ω̇′ = R₀·δω̇_b + ω₀ × ω′ (for a nominal state of steady
    /// rotation, ω̇₀ = 0): a body spinning steadily about an axis of symmetry, loaded
    /// independently of its spin angle, has a constant A here, where the body-axis coordinates
    /// of [`Simulator::linearize`] turn with the spin (its A then changes along the motion and
    /// its eigenvalues mean nothing). About a state at rest the two give the same eigenvalues.
    /// Names as [`Simulator::linearize`]'s (`{body}.rx` … are world-axis rotations here).
    pub fn linearize_world(&mut self) -> (Vec<f64>, Vec<String>) {
        let (y, full) = self.dense_jacobian();
        let n = y.len();
        let bodies = self.free_bodies();
        let m = 12 * bodies.len();
        // T_in: (δp, φ, δv, ω′) → δy
        let mut t_in = vec![0.0; n * m];
        let mut rot = Vec::with_capacity(bodies.len());
        let mut names = Vec::with_capacity(m);
        for (k, &(b, o)) in bodies.iter().enumerate() {
            let c = 12 * k;
            let (w, x, yq, z) = (y[o + 3], y[o + 4], y[o + 5], y[o + 6]);
            let q0 =
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, yq, z));
            let r0 = q0.to_rotation_matrix().into_inner();
            let w_body = nalgebra::Vector3::new(y[o + 10], y[o + 11], y[o + 12]);
            rot.push((r0, r0 * w_body));
            // ½·∂((0, φ) ⊗ q)/∂φ, rows (w, x, y, z)
            let g = [[-x, -yq, -z], [w, z, -yq], [-z, w, x], [yq, -x, w]];
            for i in 0..3 {
                t_in[(o + i) * m + c + i] = 1.0;
                t_in[(o + 7 + i) * m + c + 6 + i] = 1.0;
                for j in 0..3 {
                    // δω_b = R₀ᵀ·ω′
                    t_in[(o + 10 + i) * m + c + 9 + j] = r0[(j, i)];
                }
            }
            for (r, row) in g.iter().enumerate() {
                for (i, gv) in row.iter().enumerate() {
                    t_in[(o + 3 + r) * m + c + 3 + i] = 0.5 * gv;
                }
            }
            names.extend(self.coordinate_names(b));
        }
        // J·T_in
        let jt = dense_product(&full, &t_in, n, n, m);
        let mut a = vec![0.0; m * m];
        for (k, &(_, o)) in bodies.iter().enumerate() {
            let c = 12 * k;
            let (r0, w0) = rot[k];
            for j in 0..m {
                for i in 0..3 {
                    // ṗ and v̇ rows as they are
                    a[(c + i) * m + j] = jt[(o + i) * m + j];
                    a[(c + 6 + i) * m + j] = jt[(o + 7 + i) * m + j];
                    // ω̇′ = R₀·δω̇_b (+ ω₀ × ω′ below)
                    a[(c + 9 + i) * m + j] =
                        (0..3).map(|l| r0[(i, l)] * jt[(o + 10 + l) * m + j]).sum();
                }
            }
            let skew = [[0.0, -w0.z, w0.y], [w0.z, 0.0, -w0.x], [-w0.y, w0.x, 0.0]];
            for i in 0..3 {
                // φ̇ = ω′
                a[(c + 3 + i) * m + c + 9 + i] = 1.0;
                for j in 0..3 {
                    a[(c + 9 + i) * m + c + 9 + j] += skew[i][j];
                }
            }
        }
        (a, names)
    }

    /// Prescribes the motion of driven body `body` from now on by `path` (the one change a run
    /// allows to its model: a host's input over its next communication step). The path should
    /// start at the current time; the integrator restarts from the derivatives at the current
    /// state with the new motion, keeping its step size. Refused for a body that is not driven
    /// or a path that cannot be followed.
    pub fn set_driver_path(&mut self, body: usize, path: HermitePath) -> Result<(), ModelError> {
        let b = self
            .mech
            .model
            .bodies
            .get_mut(body)
            .ok_or_else(|| ModelError::Settings {
                what: format!("no body {body} to prescribe a path for"),
            })?;
        let Motion::Driven { driver } = &mut b.motion else {
            return Err(ModelError::Body {
                body: b.name.clone(),
                what: "only a driven body can follow a prescribed path".into(),
            });
        };
        if let Some(what) = path.problem() {
            return Err(ModelError::Body {
                body: b.name.clone(),
                what: format!("prescribed path: {what}"),
            });
        }
        driver.path = Some(Box::new(path));
        self.integ.problem_changed(&mut self.mech);
        Ok(())
    }

    /// Continues from a state saved from a run of the same model: time `t` (s), state `y`,
    /// quadratures `q`, friction anchors (plane-body coordinates, one per contact) and the
    /// step size it had reached. The integrator restarts there with a new Newton matrix, so the
    /// continuation equals the saved run's to within its tolerances, not bit for bit (a clone
    /// of the simulator is the exact copy). Refused when the sizes do not fit the model.
    pub fn restore(
        &mut self,
        t: f64,
        y: &[f64],
        q: &[f64],
        anchors: &[nalgebra::Vector3<f64>],
        step: f64,
    ) -> Result<(), ModelError> {
        let (n, nq, nc) = (
            self.integ.state().len(),
            self.integ.quadratures().len(),
            self.mech.anchors.len(),
        );
        if y.len() != n || q.len() != nq || anchors.len() != nc || !t.is_finite() {
            return Err(ModelError::Settings {
                what: format!(
                    "a saved state of {} states, {} quadratures and {} anchors at t = {t} s does                      not fit this model ({n}, {nq}, {nc})",
                    y.len(),
                    q.len(),
                    anchors.len()
                ),
            });
        }
        self.mech.anchors.copy_from_slice(anchors);
        self.integ.init(&mut self.mech, t, y, q);
        self.integ.set_proposed_step(step);
        self.failure = None;
        self.next_sample = (t / self.output_dt).floor() as u64 + 1;
        Ok(())
    }

    /// The mechanism evaluated at the current time and state (forces, contact modes), e.g. to
    /// read the wrenches on the bodies between two calls of [`Simulator::advance_to`]; the
    /// friction anchors are not changed.
    pub fn evaluate_now(&mut self) -> &Mechanism {
        let t = self.integ.time();
        let y = self.integ.state().to_vec();
        self.mech.evaluate(t, &y);
        &self.mech
    }

    /// The state and the dense ∂f/∂y (row-major) there, from the structured Jacobian.
    fn dense_jacobian(&mut self) -> (Vec<f64>, Vec<f64>) {
        use crate::integrator::BlockMatrix;
        let t = self.integ.time();
        let y = self.integ.state().to_vec();
        let n = y.len();
        let (mut f0, mut q) = (vec![0.0; n], vec![0.0; self.mech.n_quadratures()]);
        self.mech.rhs(t, &y, &mut f0, &mut q);
        let scale = self.mech.tolerance_scale();
        let mut jac = BlockMatrix::new(&self.mech.sparsity());
        self.mech.structured_jacobian(t, &y, &f0, &scale, &mut jac);
        (y, jac.to_dense())
    }

    /// (body index, state offset) of every free body, in body order.
    fn free_bodies(&self) -> Vec<(usize, usize)> {
        self.mech
            .offsets
            .iter()
            .enumerate()
            .filter_map(|(b, o)| o.map(|o| (b, o)))
            .collect()
    }

    /// The 12 minimal-coordinate names of body `b`.
    fn coordinate_names(&self, b: usize) -> impl Iterator<Item = String> + '_ {
        let name = &self.mech.model.bodies[b].name;
        [
            "x", "y", "z", "rx", "ry", "rz", "vx", "vy", "vz", "wx", "wy", "wz",
        ]
        .into_iter()
        .map(move |s| format!("{name}.{s}"))
    }

    /// current simulated time (s)
    pub fn time(&self) -> f64 {
        self.integ.time()
    }

    /// integrator work counters
    pub fn stats(&self) -> SolverStats {
        self.integ.stats()
    }

    /// the step size the integrator proposes next (s)
    pub fn proposed_step(&self) -> f64 {
        self.integ.proposed_step()
    }

    /// output channel names, in sample order
    pub fn channel_names(&self) -> &[String] {
        &self.names
    }

    /// times of the recorded samples (s)
    pub fn sample_times(&self) -> &[f64] {
        &self.times
    }

    /// recorded samples, row-major: one row of `channel_names().len()` values per time
    pub fn samples(&self) -> &[f64] {
        &self.data
    }

    /// Moves the recorded sample times and samples out (row-major, as [`Simulator::samples`]),
    /// leaving none recorded: the end of a run hands its output over without a copy.
    pub fn take_samples(&mut self) -> (Vec<f64>, Vec<f64>) {
        (
            std::mem::take(&mut self.times),
            std::mem::take(&mut self.data),
        )
    }

    /// the current state vector
    pub fn state(&self) -> &[f64] {
        self.integ.state()
    }

    /// the mechanism (model and last evaluated forces)
    pub fn mechanism(&self) -> &Mechanism {
        &self.mech
    }

    /// every quadrature so far (J; indexed by [`crate::mechanism::Q_DRIVE_WORK`] and its
    /// siblings): what [`Simulator::restore`] takes back
    pub fn quadratures(&self) -> &[f64] {
        self.integ.quadratures()
    }

    /// [work done by driven bodies, energy dissipated] so far (J)
    pub fn work(&self) -> [f64; 2] {
        let q = self.integ.quadratures();
        [q[0], q[1]]
    }

    /// the failure that stopped the run, if any
    pub fn failure(&self) -> Option<&SimError> {
        self.failure.as_ref()
    }
}

/// The row-major product of an r×k matrix `a` and a k×c matrix `b` (skipping zeros of `a`).
fn dense_product(a: &[f64], b: &[f64], r: usize, k: usize, c: usize) -> Vec<f64> {
    let mut out = vec![0.0; r * c];
    for i in 0..r {
        for l in 0..k {
            let v = a[i * k + l];
            if v != 0.0 {
                for j in 0..c {
                    out[i * c + j] += v * b[l * c + j];
                }
            }
        }
    }
    out
}
