//! one FMU instance in plain Rust: inputs, parameters, the engine run between communication
//! points, outputs and snapshots. The C API (`fmi2`) only translates to and from this.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::{json, Value};

use crate::modelfile::{FileError, Obj};

use crate::spec::{
    Suspension, HOST_BODIES, INPUTS, MONITOR, VR_INPUT, VR_MONITOR, VR_PARAMETER, VR_WRENCH,
};
use wedgerig_engine::contact::ContactMode;
use wedgerig_engine::driver::{HermitePath, PathPoint};
use wedgerig_engine::{Body, Driver, Model, Motion, Pose, Simulator, SolverSettings};
use wedgerig_suspension::Params;

/// `"format"` of a serialized FMU state
pub const STATE_FORMAT: &str = "wedgerig-fmu-state 2";

/// number of real inputs (13 per host body)
pub const N_INPUTS: usize = 13 * HOST_BODIES.len();

/// Why a call was refused: the message for the FMI logger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FmuError {
    /// a call that does not fit the instance's state, or a bad argument
    #[error("{0}")]
    Usage(String),
    /// the engine could not go on
    #[error("{0}")]
    Simulation(String),
}

fn usage(msg: impl Into<String>) -> FmuError {
    FmuError::Usage(msg.into())
}

/// Where an instance is in the FMI life cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
}

/// A JSON array of 3-vectors, or None.
fn vectors(v: &Value) -> Option<Vec<Vector3<f64>>> {
    v.as_array()?
        .iter()
        .map(|a| {
            let a: Vec<f64> = a
                .as_array()?
                .iter()
                .map(Value::as_f64)
                .collect::<Option<_>>()?;
            (a.len() == 3).then(|| Vector3::new(a[0], a[1], a[2]))
        })
        .collect()
}

/// The pose a body of the exported model starts from.
pub fn reference_pose(b: &Body) -> Pose {
    match &b.motion {
        Motion::Free { pose, .. } | Motion::Fixed { pose } => *pose,
        Motion::Driven { driver } => driver.reference,
    }
}

/// Everything that changes during a run: what a snapshot (FMU state) holds.
#[derive(Clone)]
pub struct RunState {
    pub phase: Phase,
    /// host time of the engine's t = 0 (s)
    pub start_time: f64,
    /// current communication point (s, host time)
    pub time: f64,
    pub inputs: [f64; N_INPUTS],
    /// first time derivatives of the inputs set for the next step (velocity inputs only)
    pub derivatives: [Option<f64>; N_INPUTS],
    /// inputs at the previous communication point and its time
    pub previous: Option<(f64, [f64; N_INPUTS])>,
    /// values of the real and the string parameters
    pub parameters: Vec<f64>,
    pub strings: Vec<String>,
    pub outputs: Vec<f64>,
    /// reference placement of each wedge's c.g. in the host's frame (m)
    pub wedge_reference: Vec<Vector3<f64>>,
    pub sim: Option<Simulator>,
    /// the engine failure that ended the run
    pub failure: Option<String>,
}

/// An FMU instance.
pub struct Instance {
    pub name: String,
    pub suspension: Suspension,
    pub run: RunState,
}

fn inputs_of_pose(inputs: &mut [f64; N_INPUTS], k: usize, pose: &Pose) {
    let q = pose.rotation.quaternion();
    let o = 13 * k;
    inputs[o..o + 3].copy_from_slice(pose.position.as_slice());
    inputs[o + 3..o + 7].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    inputs[o + 7..o + 13].fill(0.0);
}

impl Instance {
    /// A new instance of `suspension`, inputs at the reference poses (at rest).
    pub fn new(name: &str, suspension: Suspension) -> Self {
        let mut inputs = [0.0; N_INPUTS];
        for (k, &b) in suspension.host.iter().enumerate() {
            inputs_of_pose(&mut inputs, k, &reference_pose(&suspension.model.bodies[b]));
        }
        let n_out = 6 * HOST_BODIES.len() + MONITOR.len() * suspension.wedges.len();
        let run = RunState {
            phase: Phase::Instantiated,
            start_time: 0.0,
            time: 0.0,
            inputs,
            derivatives: [None; N_INPUTS],
            previous: None,
            parameters: suspension.parameters.iter().map(|p| p.value).collect(),
            strings: suspension
                .string_parameters
                .iter()
                .map(|p| p.value.clone())
                .collect(),
            outputs: vec![0.0; n_out],
            wedge_reference: Vec::new(),
            sim: None,
            failure: None,
        };
        Self {
            name: name.to_string(),
            suspension,
            run,
        }
    }

    /// fmi2SetupExperiment: the start time (s).
    pub fn setup(&mut self, start_time: f64) -> Result<(), FmuError> {
        if self.run.phase != Phase::Instantiated {
            return Err(usage(
                "fmi2SetupExperiment is allowed only before fmi2EnterInitializationMode",
            ));
        }
        if !start_time.is_finite() {
            return Err(usage(format!("start time {start_time} s is not finite")));
        }
        self.run.start_time = start_time;
        self.run.time = start_time;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> Result<(), FmuError> {
        if self.run.phase != Phase::Instantiated {
            return Err(usage("fmi2EnterInitializationMode called twice"));
        }
        self.run.phase = Phase::Initialization;
        Ok(())
    }

    /// Host pose of body k from the inputs; the quaternion is normalised.
    fn input_pose(&self, k: usize) -> Result<Pose, FmuError> {
        let u = &self.run.inputs[13 * k..13 * k + 13];
        let q = Quaternion::new(u[3], u[4], u[5], u[6]);
        let n = q.norm();
        if !(n.is_finite() && n > 1e-6) {
            return Err(usage(format!(
                "{}: orientation quaternion ({}, {}, {}, {}) has norm {n}: it must be a \
                 (nearly) unit quaternion",
                HOST_BODIES[k], u[3], u[4], u[5], u[6]
            )));
        }
        Ok(Pose {
            position: Vector3::new(u[0], u[1], u[2]),
            rotation: UnitQuaternion::new_unchecked(q / n),
        })
    }

    fn settings(&self) -> SolverSettings {
        let mut s = SolverSettings::default();
        for (p, &v) in self.suspension.parameters.iter().zip(&self.run.parameters) {
            match p.name.as_str() {
                "solver.rtol" => s.rtol = v,
                "solver.atol_m" => s.atol = v,
                "solver.max_step_s" => s.max_step = v,
                _ => {}
            }
        }
        s
    }

    /// fmi2ExitInitializationMode: places the wedges under the host's bodies and starts the
    /// engine.
    ///
    /// The suspension's frame follows the host's left side frame: T = P_host(side_frame_l) ∘
    /// P_ref(side_frame_l)⁻¹ maps the exported model's reference geometry into the host's
    /// world. The wedges start at rest at T ∘ (their reference pose), shifted by their drop
    /// direction times the bolster's drop below its reference height (in the side frame's
    /// axes), as in the rig.
    pub fn exit_initialization(&mut self) -> Result<(), FmuError> {
        if self.run.phase != Phase::Initialization {
            return Err(usage(
                "fmi2ExitInitializationMode needs fmi2EnterInitializationMode first",
            ));
        }
        let s = &self.suspension;
        let poses: Vec<Pose> = (0..3)
            .map(|k| self.input_pose(k))
            .collect::<Result<_, _>>()?;
        let params = self.params()?;
        let ref_side = Pose::from_position(params.side_frame_reference(1.0));
        let t = poses[1].compose(&Pose::from_position(-ref_side.position));
        let bolster_in_model =
            t.rotation.inverse() * (poses[0].position - t.position) - params.bolster_reference();
        let drop = -bolster_in_model.z;
        let (mut model, built) = s.build(&params, &self.run.parameters, drop);
        self.run.wedge_reference = built
            .iter()
            .map(|w| t.transform_point(&w.reference))
            .collect();
        for w in &built {
            let start = reference_pose(&model.bodies[w.body]);
            model.bodies[w.body].motion = Motion::Free {
                pose: t.compose(&start),
                velocity: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
            };
        }
        let sim = self.simulator(model, &poses)?;
        self.run.sim = Some(sim);
        self.run.phase = Phase::Stepping;
        self.update_outputs();
        Ok(())
    }

    /// The template's parameters from the current values, refused (key, value, why) when
    /// they cannot make a bogie's suspension.
    fn params(&self) -> Result<Params, FmuError> {
        let p = self
            .suspension
            .params(&self.run.parameters, &self.run.strings)
            .map_err(|e| usage(format!("parameters: {e}")))?;
        if let Some((key, value, why)) = p.problem() {
            return Err(usage(format!("parameter '{key}' = {value:?} {why}")));
        }
        Ok(p)
    }

    /// A new engine run of `model` with the host bodies held at `host` (until the first step
    /// gives them paths) and the solver settings of the parameters.
    fn simulator(&self, mut model: Model, host: &[Pose]) -> Result<Simulator, FmuError> {
        for (k, &b) in self.suspension.host.iter().enumerate() {
            model.bodies[b].motion = Motion::Driven {
                driver: Driver::hold(host[k]),
            };
        }
        let mut sim = Simulator::new(model, self.settings(), 1.0)
            .map_err(|e| usage(format!("the suspension cannot be simulated: {e}")))?;
        sim.select_channels(&[]).map_err(|e| usage(e.to_string()))?;
        Ok(sim)
    }

    /// The path of host body k over [t, t + h] (engine times): from its inputs at t to their
    /// second-order prediction at t + h, with the accelerations from the input derivatives
    /// when the host set them, else from the velocity change since the previous
    /// communication point (none at the first step).
    fn host_path(&self, k: usize, t: f64, h: f64) -> Result<HermitePath, FmuError> {
        let o = 13 * k;
        let u = &self.run.inputs;
        let pose = self.input_pose(k)?;
        let v = Vector3::new(u[o + 7], u[o + 8], u[o + 9]);
        let w = Vector3::new(u[o + 10], u[o + 11], u[o + 12]);
        let rate = |i: usize| -> f64 {
            if let Some(d) = self.run.derivatives[o + i] {
                return d;
            }
            match &self.run.previous {
                Some((tp, up)) if self.run.time > *tp => {
                    (u[o + i] - up[o + i]) / (self.run.time - tp)
                }
                _ => 0.0,
            }
        };
        let a = Vector3::new(rate(7), rate(8), rate(9));
        let alpha = Vector3::new(rate(10), rate(11), rate(12));
        let end_rotation = UnitQuaternion::from_scaled_axis(w * h + alpha * (0.5 * h * h));
        Ok(HermitePath {
            start: PathPoint {
                time: t,
                pose,
                velocity: v,
                angular_velocity: w,
            },
            end: PathPoint {
                time: t + h,
                pose: Pose {
                    position: pose.position + v * h + a * (0.5 * h * h),
                    rotation: end_rotation * pose.rotation,
                },
                velocity: v + a * h,
                angular_velocity: w + alpha * h,
            },
        })
    }

    /// fmi2DoStep from `t` (must be the current communication point) over `h` > 0.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        if self.run.phase != Phase::Stepping {
            return Err(usage(
                "fmi2DoStep needs fmi2ExitInitializationMode first (and no fmi2Terminate)",
            ));
        }
        if let Some(f) = &self.run.failure {
            return Err(FmuError::Simulation(format!(
                "the run stopped earlier: {f}; restore an FMU state taken before to go on"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(usage(format!("communication step size {h} s must be > 0")));
        }
        let tol = 1e-9 * t.abs().max(1.0);
        let off = (t - self.run.time).abs();
        if off.is_nan() || off > tol {
            return Err(usage(format!(
                "currentCommunicationPoint {t} s is not the FMU's time {} s",
                self.run.time
            )));
        }
        let t_engine = self.run.time - self.run.start_time;
        let paths: Vec<HermitePath> = (0..3)
            .map(|k| self.host_path(k, t_engine, h))
            .collect::<Result<_, _>>()?;
        let host = self.suspension.host;
        let sim = self
            .run
            .sim
            .as_mut()
            .expect("a stepping instance has a run");
        for (k, path) in paths.into_iter().enumerate() {
            sim.set_driver_path(host[k], path)
                .map_err(|e| usage(e.to_string()))?;
        }
        if let Err(e) = sim.advance_to(t_engine + h) {
            let msg = format!(
                "fmi2DoStep from t = {t} s over {h} s: {e} (host time = engine time + {} s)",
                self.run.start_time
            );
            self.run.failure = Some(msg.clone());
            return Err(FmuError::Simulation(msg));
        }
        self.run.previous = Some((self.run.time, self.run.inputs));
        self.run.derivatives = [None; N_INPUTS];
        self.run.time = t + h;
        self.update_outputs();
        Ok(())
    }

    /// Outputs at the current communication point.
    fn update_outputs(&mut self) {
        let Some(sim) = self.run.sim.as_mut() else {
            return;
        };
        let mech = sim.evaluate_now();
        let out = &mut self.run.outputs;
        for (k, &b) in self.suspension.host.iter().enumerate() {
            let w = &mech.wrench[b];
            out[6 * k..6 * k + 3].copy_from_slice(w.force.as_slice());
            out[6 * k + 3..6 * k + 6].copy_from_slice(w.moment.as_slice());
        }
        let base = 6 * HOST_BODIES.len();
        for (i, wedge) in self.suspension.wedges.iter().enumerate() {
            let o = base + MONITOR.len() * i;
            let d = mech.kin[wedge.body].pose.position - self.run.wedge_reference[i];
            out[o..o + 3].copy_from_slice(d.as_slice());
            for (j, contacts) in [&wedge.column, &wedge.slope].iter().enumerate() {
                let (mut normal, mut friction, mut closed, mut stuck) = (0.0, 0.0, 0, 0);
                for &c in contacts.iter() {
                    let f = &mech.contacts[c];
                    normal += f.normal;
                    friction += f.friction.norm();
                    if f.mode != ContactMode::Open {
                        closed += 1;
                    }
                    if f.mode == ContactMode::Stick {
                        stuck += 1;
                    }
                }
                let share = if closed > 0 {
                    stuck as f64 / closed as f64
                } else {
                    0.0
                };
                out[o + 3 + 3 * j..o + 6 + 3 * j].copy_from_slice(&[normal, friction, share]);
            }
        }
    }

    /// fmi2GetReal of one value reference.
    pub fn get_real(&self, vr: u32) -> Result<f64, FmuError> {
        let n_out_w = 6 * HOST_BODIES.len() as u32;
        let n_mon = (MONITOR.len() * self.suspension.wedges.len()) as u32;
        if (VR_INPUT..VR_INPUT + N_INPUTS as u32).contains(&vr) {
            return Ok(self.run.inputs[(vr - VR_INPUT) as usize]);
        }
        if (VR_WRENCH..VR_WRENCH + n_out_w).contains(&vr) {
            return Ok(self.run.outputs[(vr - VR_WRENCH) as usize]);
        }
        if (VR_MONITOR..VR_MONITOR + n_mon).contains(&vr) {
            return Ok(self.run.outputs[(vr - VR_MONITOR + n_out_w) as usize]);
        }
        if let Some(i) = self.parameter_index(vr) {
            return Ok(self.run.parameters[i]);
        }
        Err(usage(format!("no Real variable with value reference {vr}")))
    }

    fn parameter_index(&self, vr: u32) -> Option<usize> {
        if vr < VR_PARAMETER {
            return None;
        }
        self.suspension.parameters.iter().position(|p| p.vr == vr)
    }

    /// fmi2SetReal of one value reference: an input (any time before fmi2Terminate) or a
    /// parameter (before fmi2ExitInitializationMode), any value in its range.
    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), FmuError> {
        if (VR_INPUT..VR_INPUT + N_INPUTS as u32).contains(&vr) {
            if self.run.phase == Phase::Terminated {
                return Err(usage("inputs cannot be set after fmi2Terminate"));
            }
            let i = (vr - VR_INPUT) as usize;
            if !value.is_finite() {
                return Err(usage(format!(
                    "input {}.{} = {value} is not finite",
                    HOST_BODIES[i / 13],
                    INPUTS[i % 13].0
                )));
            }
            self.run.inputs[i] = value;
            return Ok(());
        }
        if let Some(i) = self.parameter_index(vr) {
            let p = &self.suspension.parameters[i];
            if !matches!(self.run.phase, Phase::Instantiated | Phase::Initialization) {
                return Err(usage(format!(
                    "parameter '{}' can only be set before fmi2ExitInitializationMode",
                    p.name
                )));
            }
            if !p.in_range(value) {
                let why = if p.why.is_empty() {
                    String::new()
                } else {
                    format!(": {}", p.why)
                };
                return Err(usage(format!(
                    "parameter '{}' = {value:?} is out of range: allowed {}{why}",
                    p.name,
                    p.range_text()
                )));
            }
            self.run.parameters[i] = value;
            return Ok(());
        }
        if (VR_WRENCH..VR_PARAMETER).contains(&vr) {
            return Err(usage(format!(
                "value reference {vr} is an output: it cannot be set"
            )));
        }
        Err(usage(format!("no Real variable with value reference {vr}")))
    }

    /// fmi2SetRealInputDerivatives (order 1 only): the rates of the velocity inputs
    /// (accelerations, m/s² and rad/s², world) for the next step. Derivatives of the position
    /// and quaternion inputs are accepted and not used: the velocity inputs already give them.
    pub fn set_input_derivative(
        &mut self,
        vr: u32,
        order: i32,
        value: f64,
    ) -> Result<(), FmuError> {
        if order != 1 {
            return Err(usage(format!(
                "input derivative of order {order} for value reference {vr}: only order 1 \
                 (MaxInputDerivativeOrder = 1)"
            )));
        }
        if !(VR_INPUT..VR_INPUT + N_INPUTS as u32).contains(&vr) {
            return Err(usage(format!("value reference {vr} is not an input")));
        }
        if !value.is_finite() {
            return Err(usage(format!("input derivative {value} is not finite")));
        }
        let i = (vr - VR_INPUT) as usize;
        if i % 13 >= 7 {
            self.run.derivatives[i] = Some(value);
        }
        Ok(())
    }

    fn string_index(&self, vr: u32) -> Result<usize, FmuError> {
        self.suspension
            .string_parameters
            .iter()
            .position(|p| p.vr == vr)
            .ok_or_else(|| usage(format!("no String variable with value reference {vr}")))
    }

    /// fmi2GetString of a string parameter.
    pub fn get_string(&self, vr: u32) -> Result<&str, FmuError> {
        Ok(&self.run.strings[self.string_index(vr)?])
    }

    /// fmi2SetString of a string parameter (before fmi2ExitInitializationMode), one of its
    /// allowed values.
    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmuError> {
        let i = self.string_index(vr)?;
        let p = &self.suspension.string_parameters[i];
        if !matches!(self.run.phase, Phase::Instantiated | Phase::Initialization) {
            return Err(usage(format!(
                "parameter '{}' can only be set before fmi2ExitInitializationMode",
                p.name
            )));
        }
        if !p.choices.iter().any(|c| c == value) {
            return Err(usage(format!(
                "parameter '{}' = {value:?} is not allowed: one of {}",
                p.name,
                p.choices
                    .iter()
                    .map(|c| format!("{c:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        self.run.strings[i] = value.to_string();
        Ok(())
    }

    /// A snapshot as text (fmi2SerializeFMUstate): the phase, times, inputs and their
    /// history, parameters, outputs and the engine's state, anchors and step size.
    pub fn serialize(&self, run: &RunState) -> String {
        let engine = run.sim.as_ref().map(|sim| {
            let anchors: Vec<[f64; 3]> = sim
                .mechanism()
                .anchors
                .iter()
                .map(|a| [a.x, a.y, a.z])
                .collect();
            json!({"time": sim.time(), "y": sim.state(), "q": sim.quadratures(),
                   "anchors": anchors, "step": sim.proposed_step()})
        });
        let phase = match run.phase {
            Phase::Instantiated => 0,
            Phase::Initialization => 1,
            Phase::Stepping => 2,
            Phase::Terminated => 3,
        };
        let refs: Vec<[f64; 3]> = run
            .wedge_reference
            .iter()
            .map(|r| [r.x, r.y, r.z])
            .collect();
        json!({
            "format": STATE_FORMAT,
            "guid": self.suspension.guid,
            "phase": phase,
            "start_time": run.start_time,
            "time": run.time,
            "inputs": run.inputs.as_slice(),
            "derivatives": run.derivatives.as_slice(),
            "previous": run.previous.map(|(t, u)| json!({"time": t, "inputs": u.as_slice()})),
            "parameters": run.parameters,
            "strings": run.strings,
            "outputs": run.outputs,
            "wedge_reference": refs,
            "failure": run.failure,
            "engine": engine,
        })
        .to_string()
    }

    /// A snapshot from text written by [`Instance::serialize`] for this FMU. The engine
    /// restarts from the saved state with a new Newton matrix: the continuation agrees with
    /// the saved run's to within the solver tolerances (an in-memory FMU state is exact).
    pub fn deserialize(&self, text: &str) -> Result<RunState, FmuError> {
        let bad = |e: FileError| usage(format!("serialized FMU state: {e}"));
        let v = serde_json::from_str::<Value>(text)
            .map_err(|e| usage(format!("serialized FMU state is not readable: {e}")))?;
        let o = Obj::new(&v, "state").map_err(bad)?;
        if o.str("format").map_err(bad)? != STATE_FORMAT
            || o.str("guid").map_err(bad)? != self.suspension.guid
        {
            return Err(usage(
                "serialized FMU state: not a state of this FMU (format or GUID differ)",
            ));
        }
        let nums = |key: &str, n: usize| o.numbers(key, n).map_err(bad);
        let mut inputs = [0.0; N_INPUTS];
        inputs.copy_from_slice(&nums("inputs", N_INPUTS)?);
        let mut derivatives = [None; N_INPUTS];
        let ders = o.array("derivatives").map_err(bad)?;
        for (d, v) in derivatives.iter_mut().zip(ders) {
            *d = v.as_f64();
        }
        let previous = match o.get("previous").map_err(bad)? {
            Value::Null => None,
            _ => {
                let p = o.obj("previous").map_err(bad)?;
                let mut u = [0.0; N_INPUTS];
                u.copy_from_slice(&p.numbers("inputs", N_INPUTS).map_err(bad)?);
                Some((p.f64("time").map_err(bad)?, u))
            }
        };
        let n_par = self.suspension.parameters.len();
        let n_out = self.run.outputs.len();
        let wedge_reference = vectors(o.get("wedge_reference").map_err(bad)?)
            .ok_or_else(|| usage("serialized FMU state: bad wedge_reference"))?;
        let phase = match o.usize("phase").map_err(bad)? {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::Stepping,
            _ => Phase::Terminated,
        };
        let mut run = RunState {
            phase,
            start_time: o.f64("start_time").map_err(bad)?,
            time: o.f64("time").map_err(bad)?,
            inputs,
            derivatives,
            previous,
            parameters: nums("parameters", n_par)?,
            strings: o
                .array("strings")
                .map_err(bad)?
                .iter()
                .map(|v| v.as_str().unwrap_or("").to_string())
                .collect(),
            outputs: nums("outputs", n_out)?,
            wedge_reference,
            sim: None,
            failure: o.get("failure").map_err(bad)?.as_str().map(str::to_string),
        };
        if let Value::Object(_) = o.get("engine").map_err(bad)? {
            let e = o.obj("engine").map_err(bad)?;
            // the engine's model of the saved parameters, hosts held at the saved inputs
            let saved = Instance {
                name: self.name.clone(),
                suspension: self.suspension.clone(),
                run: run.clone(),
            };
            let host: Vec<Pose> = (0..3)
                .map(|k| saved.input_pose(k))
                .collect::<Result<_, _>>()?;
            let params = saved.params()?;
            let (model, _) = self.suspension.build(&params, &run.parameters, 0.0);
            let mut sim = saved.simulator(model, &host)?;
            let y = e.array("y").map_err(bad)?.len();
            let q = e.array("q").map_err(bad)?.len();
            let anchors = vectors(e.get("anchors").map_err(bad)?)
                .ok_or_else(|| usage("serialized FMU state: bad anchors"))?;
            sim.restore(
                e.f64("time").map_err(bad)?,
                &e.numbers("y", y).map_err(bad)?,
                &e.numbers("q", q).map_err(bad)?,
                &anchors,
                e.f64("step").map_err(bad)?,
            )
            .map_err(|e| usage(format!("serialized FMU state: {e}")))?;
            run.sim = Some(sim);
        }
        Ok(run)
    }

    /// fmi2Terminate
    pub fn terminate(&mut self) {
        self.run.phase = Phase::Terminated;
    }

    /// fmi2Reset: back to the state after fmi2Instantiate.
    pub fn reset(&mut self) {
        let name = self.name.clone();
        let fresh = Instance::new(&name, self.suspension.clone());
        self.run = fresh.run;
    }
}
