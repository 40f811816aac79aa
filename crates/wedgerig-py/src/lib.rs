//! Python bindings of the wedgerig engine: a generic model builder and a chunked simulator.
//! Assemblies (rig layouts) and file formats live in the Python package, not here.

use nalgebra::{Matrix6, Vector3, Vector6};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use std::time::{Duration, Instant};

use wedgerig_engine::{
    math::from_rotation_vector, Body, Contact, ContactParams, Driver, FrictionLaw, Model, Pose,
    SolverSettings, Spring,
};
use wedgerig_engine::{
    wheelrail::PolachParams, ContactTable, CreepLaw, PointColumns, TrackSpeed, WheelRail,
    WheelRailParams,
};

create_exception!(
    _engine,
    SimulationError,
    PyRuntimeError,
    "A run that could not go on: the message says when (simulated time) and why."
);

fn pose(position: [f64; 3], rotation_vector: [f64; 3]) -> Pose {
    Pose {
        position: Vector3::from(position),
        rotation: from_rotation_vector(&Vector3::from(rotation_vector)),
    }
}

// the FMU binary built by build.rs (None when it was not built)
include!(concat!(env!("OUT_DIR"), "/fmu_binary.rs"));

/// wall time between two looks at Python's pending signals while integrating
const SIGNAL_CHECK: Duration = Duration::from_millis(20);

/// Builds a model body by body, element by element (SI units, world axes x forward, y left,
/// z up). Each add_* returns the index of what it added.
#[pyclass(module = "wedgerig._engine")]
struct ModelBuilder {
    model: Model,
}

#[pymethods]
impl ModelBuilder {
    #[new]
    #[pyo3(signature = (gravity = [0.0, 0.0, -9.81]))]
    fn new(gravity: [f64; 3]) -> Self {
        Self {
            model: Model::new(Vector3::from(gravity)),
        }
    }

    /// A free 6-DoF body (mass kg, principal inertias kg·m², c.g. position m, orientation as a
    /// rotation vector rad, initial velocity m/s and angular velocity rad/s, world axes).
    #[pyo3(signature = (name, mass, inertia, position, rotation_vector = [0.0; 3], velocity = [0.0; 3], angular_velocity = [0.0; 3]))]
    #[allow(clippy::too_many_arguments)]
    fn add_free_body(
        &mut self,
        name: &str,
        mass: f64,
        inertia: [f64; 3],
        position: [f64; 3],
        rotation_vector: [f64; 3],
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
    ) -> usize {
        let mut b = Body::free(
            name,
            mass,
            Vector3::from(inertia),
            pose(position, rotation_vector),
        );
        if let wedgerig_engine::Motion::Free {
            velocity: v,
            angular_velocity: w,
            ..
        } = &mut b.motion
        {
            *v = Vector3::from(velocity);
            *w = Vector3::from(angular_velocity);
        }
        self.model.add_body(b)
    }

    /// A body fixed to ground.
    #[pyo3(signature = (name, mass, inertia, position, rotation_vector = [0.0; 3]))]
    fn add_fixed_body(
        &mut self,
        name: &str,
        mass: f64,
        inertia: [f64; 3],
        position: [f64; 3],
        rotation_vector: [f64; 3],
    ) -> usize {
        self.model.add_body(Body::fixed(
            name,
            mass,
            Vector3::from(inertia),
            pose(position, rotation_vector),
        ))
    }

    /// A driven body: d(t) = s(t)·offset + H(t − start_time)·amplitude·sin(2πf(t − start_time)),
    /// with s a half-cosine ramp over ramp_time; offset and amplitude are (x, y, z, rx, ry, rz)
    /// in m and rad, world axes, added to the reference pose.
    #[pyo3(signature = (name, mass, inertia, position, rotation_vector = [0.0; 3], offset = [0.0; 6], ramp_time = 0.0, amplitude = [0.0; 6], frequency_hz = 0.0, start_time = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn add_driven_body(
        &mut self,
        name: &str,
        mass: f64,
        inertia: [f64; 3],
        position: [f64; 3],
        rotation_vector: [f64; 3],
        offset: [f64; 6],
        ramp_time: f64,
        amplitude: [f64; 6],
        frequency_hz: f64,
        start_time: f64,
    ) -> usize {
        let driver = Driver {
            reference: pose(position, rotation_vector),
            offset: Vector6::from(offset),
            ramp_time,
            amplitude: Vector6::from(amplitude),
            frequency_hz,
            start_time,
            path: None,
        };
        self.model
            .add_body(Body::driven(name, mass, Vector3::from(inertia), driver))
    }

    /// A 6×6 linear spring between a seat frame on body_a and a top frame on body_b (frames in
    /// body coordinates: position m, rotation vector rad); unstressed when the frames coincide.
    /// `damping`: an optional 6×6 damping (N·s/m, N·m·s/rad) at the deformation rate.
    /// `free_spin_b`: body_b spins in a bearing about its own y axis (a wheelset): the top
    /// frame rides on its pose without the spin and no moment about the axle is passed
    /// (give the stiffness no rate about the axle).
    #[pyo3(signature = (name, body_a, body_b, stiffness, frame_a_position, frame_b_position, frame_a_rotation = [0.0; 3], frame_b_rotation = [0.0; 3], damping = None, free_spin_b = false))]
    #[allow(clippy::too_many_arguments)]
    fn add_spring(
        &mut self,
        name: &str,
        body_a: usize,
        body_b: usize,
        stiffness: PyReadonlyArray2<'_, f64>,
        frame_a_position: [f64; 3],
        frame_b_position: [f64; 3],
        frame_a_rotation: [f64; 3],
        frame_b_rotation: [f64; 3],
        damping: Option<PyReadonlyArray2<'_, f64>>,
        free_spin_b: bool,
    ) -> PyResult<usize> {
        let c = match damping {
            None => Matrix6::zeros(),
            Some(c) => {
                let c = c.as_array();
                if c.shape() != [6, 6] {
                    return Err(PyValueError::new_err(format!(
                        "spring '{name}': damping must be 6×6, got {:?}",
                        c.shape()
                    )));
                }
                Matrix6::from_fn(|i, j| c[[i, j]])
            }
        };
        let k = stiffness.as_array();
        if k.shape() != [6, 6] {
            return Err(PyValueError::new_err(format!(
                "spring '{name}': stiffness must be 6×6, got {:?}",
                k.shape()
            )));
        }
        let m = Matrix6::from_fn(|i, j| k[[i, j]]);
        Ok(self.model.add_spring(Spring {
            name: name.to_string(),
            body_a,
            body_b,
            frame_a: pose(frame_a_position, frame_a_rotation),
            frame_b: pose(frame_b_position, frame_b_rotation),
            damping: c,
            free_spin_b,
            stiffness: m,
        }))
    }

    /// A point–plane contact: `point` fixed on point_body, plane through `plane_point` with
    /// outward `plane_normal` fixed on plane_body (body coordinates, m). Law: K_c (N/m), C_c
    /// (N·s/m), μ0, μ∞, v_str (m/s), δ, stick spring k_t (N/m) and damper c_t (N·s/m).
    /// friction_law "stick-spring" (default) or "regularized" (smooth Coulomb with
    /// regularization_velocity in m/s; creeps below μ0, kept for comparisons).
    #[pyo3(signature = (name, point_body, point, plane_body, plane_point, plane_normal, stiffness, damping, mu_static, mu_sliding, stribeck_velocity, stribeck_exponent, tangential_stiffness, tangential_damping, friction_law = "stick-spring", regularization_velocity = 1e-4))]
    #[allow(clippy::too_many_arguments)]
    fn add_contact(
        &mut self,
        name: &str,
        point_body: usize,
        point: [f64; 3],
        plane_body: usize,
        plane_point: [f64; 3],
        plane_normal: [f64; 3],
        stiffness: f64,
        damping: f64,
        mu_static: f64,
        mu_sliding: f64,
        stribeck_velocity: f64,
        stribeck_exponent: f64,
        tangential_stiffness: f64,
        tangential_damping: f64,
        friction_law: &str,
        regularization_velocity: f64,
    ) -> PyResult<usize> {
        let law = match friction_law {
            "stick-spring" => FrictionLaw::StickSpring,
            "regularized" => FrictionLaw::Regularized {
                velocity: regularization_velocity,
            },
            other => {
                return Err(PyValueError::new_err(format!(
                    "contact '{name}': friction_law {other:?} must be \"stick-spring\" or \"regularized\""
                )))
            }
        };
        Ok(self.model.add_contact(Contact {
            name: name.to_string(),
            point_body,
            point: Vector3::from(point),
            plane_body,
            plane_point: Vector3::from(plane_point),
            plane_normal: Vector3::from(plane_normal),
            params: ContactParams {
                stiffness,
                damping,
                mu_static,
                mu_sliding,
                stribeck_velocity,
                stribeck_exponent,
                tangential_stiffness,
                tangential_damping,
                law,
            },
        }))
    }

    /// A wheel–rail element: `wheelset` (a free body, c.g. at the axle centre, body y along
    /// the axle) on the rails of `rail` (its frame is the track frame), through a rigid contact
    /// table on the uniform grid y_k = y_start + k·y_step (m): `roll` (rad) and `axle_height`
    /// (m) per row, and `points`, four dicts (left first, right first, left second, right
    /// second point) of arrays `radius` (m), `lateral` (m, contact circle from the axle
    /// centre), `angle` (rad, against the track), `wheel_curvature`, `rail_curvature` (1/m),
    /// `gap` (m), `wheel_y`, `rail_y` (m, profile frames); NaN where a second point is absent.
    /// Law: E* and G (Pa), ν, Hunt–Crossley α (s/m), creep_law "polach" (μ0 = mu and Polach's
    /// A, B s/m, kA, kS), "she" (μ = mu) or "linear"; creepages divided by at least
    /// min_rolling_speed (m/s); lateral relative curvature clamped to [min_curvature,
    /// max_curvature] (1/m).
    #[pyo3(signature = (name, wheelset, rail, y_start, y_step, roll, axle_height, points, *, e_star = 82e9 / 0.72, shear_modulus = 82e9, poisson = 0.28, damping = 0.5, creep_law = "polach", mu = 0.3, polach_a = 1.0, polach_b = 0.0, polach_ka = 1.0, polach_ks = 1.0, min_rolling_speed = 0.1, min_curvature = 1.0, max_curvature = 200.0))]
    #[allow(clippy::too_many_arguments)]
    fn add_wheelrail(
        &mut self,
        name: &str,
        wheelset: usize,
        rail: usize,
        y_start: f64,
        y_step: f64,
        roll: Vec<f64>,
        axle_height: Vec<f64>,
        points: Vec<Bound<'_, PyDict>>,
        e_star: f64,
        shear_modulus: f64,
        poisson: f64,
        damping: f64,
        creep_law: &str,
        mu: f64,
        polach_a: f64,
        polach_b: f64,
        polach_ka: f64,
        polach_ks: f64,
        min_rolling_speed: f64,
        min_curvature: f64,
        max_curvature: f64,
    ) -> PyResult<usize> {
        let err =
            |what: String| PyValueError::new_err(format!("wheel-rail element '{name}': {what}"));
        if points.len() != 4 {
            return Err(err(format!("points must be 4 dicts, got {}", points.len())));
        }
        let column = |d: &Bound<'_, PyDict>, key: &str| -> PyResult<Vec<f64>> {
            match d.get_item(key)? {
                Some(v) => v.extract::<Vec<f64>>(),
                None => Err(err(format!("a point has no column '{key}'"))),
            }
        };
        let mut cols: Vec<PointColumns> = Vec::with_capacity(4);
        for d in &points {
            cols.push(PointColumns {
                radius: column(d, "radius")?,
                lateral: column(d, "lateral")?,
                angle: column(d, "angle")?,
                wheel_curvature: column(d, "wheel_curvature")?,
                rail_curvature: column(d, "rail_curvature")?,
                gap: column(d, "gap")?,
                wheel_y: column(d, "wheel_y")?,
                rail_y: column(d, "rail_y")?,
            });
        }
        let cols: [PointColumns; 4] = cols.try_into().expect("four points");
        let table = ContactTable::new(y_start, y_step, &roll, &axle_height, &cols).map_err(err)?;
        let law = match creep_law {
            "polach" => CreepLaw::Polach(PolachParams {
                mu0: mu,
                a_ratio: polach_a,
                b_decay: polach_b,
                k_a: polach_ka,
                k_s: polach_ks,
            }),
            "she" => CreepLaw::ShenHedrickElkins { mu },
            "linear" => CreepLaw::Linear,
            other => {
                return Err(err(format!(
                    "creep_law {other:?} must be \"polach\", \"she\" or \"linear\""
                )))
            }
        };
        Ok(self.model.add_wheelrail(WheelRail {
            name: name.to_string(),
            wheelset,
            rail,
            table,
            params: WheelRailParams {
                e_star,
                shear_modulus,
                poisson,
                damping,
                creep_law: law,
                min_rolling_speed,
                min_curvature,
                max_curvature,
            },
            ellipses: Default::default(),
        }))
    }

    /// The forward speed of the track frame every body lives in: V(t) = initial (m/s), changing
    /// at `acceleration` (m/s²) from ramp_start to ramp_end (s); the rails' material moves at
    /// −V(t), and while V changes every body feels −m·dV/dt along x.
    #[pyo3(signature = (initial, acceleration = 0.0, ramp_start = 0.0, ramp_end = 0.0))]
    fn set_track_speed(&mut self, initial: f64, acceleration: f64, ramp_start: f64, ramp_end: f64) {
        self.model.track = TrackSpeed {
            initial,
            acceleration,
            ramp_start,
            ramp_end,
        };
    }

    /// The track's irregularities along its distance s (m), read by every wheel–rail element at
    /// its wheelset's distance: on a uniform grid from s_start every s_step (m), vertical
    /// profile, alignment, cross-level and gauge deviation (m, equal lengths); zero outside.
    /// Refused when the grid or the lengths do not fit.
    fn set_track_irregularity(
        &mut self,
        s_start: f64,
        s_step: f64,
        vertical: Vec<f64>,
        alignment: Vec<f64>,
        cross_level: Vec<f64>,
        gauge: Vec<f64>,
    ) -> PyResult<()> {
        let irr = wedgerig_engine::track::TrackIrregularity {
            s_start,
            s_step,
            vertical,
            alignment,
            cross_level,
            gauge,
        };
        if let Some(why) = irr.problem() {
            return Err(PyValueError::new_err(why));
        }
        self.model.irregularity = Some(irr);
        Ok(())
    }

    /// Curved track: the track frame follows a centre line whose curvature (1/m, positive to
    /// the left) and track-plane roll (rad, positive lifting the left rail) are given at the
    /// knots s (m, strictly increasing, the track distance of the frame plus x), linear
    /// between them and constant beyond. Refused when the knots do not fit (|κ| ≤ 1/50 m,
    /// |roll| ≤ 0.2 rad).
    fn set_track_layout(
        &mut self,
        s: Vec<f64>,
        curvature: Vec<f64>,
        roll: Vec<f64>,
    ) -> PyResult<()> {
        let layout = wedgerig_engine::track::TrackLayout::new(&s, &curvature, &roll)
            .map_err(PyValueError::new_err)?;
        self.model.layout = Some(layout);
        Ok(())
    }

    /// names of the bodies, in index order
    fn body_names(&self) -> Vec<String> {
        self.model.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// (name, mass kg, principal inertias kg·m²) of every free body, in index order
    fn free_body_inertias(&self) -> Vec<(String, f64, [f64; 3])> {
        self.model
            .bodies
            .iter()
            .filter(|b| b.is_free())
            .map(|b| {
                (
                    b.name.clone(),
                    b.mass,
                    [b.inertia.x, b.inertia.y, b.inertia.z],
                )
            })
            .collect()
    }

    /// The suspension template (wedgerig_suspension::add_suspension): four wedges, their
    /// contacts and springs, and the bolster nests between the bolster and the two side frames
    /// (body indices, placed at the template's reference poses by the caller). `keys`: the
    /// scenario keys the suspension uses, in scenario units (vector components as
    /// `wedge.inertia_kg_m2[1]` .. `[3]`); `drop` (m): how far the bolster starts below its
    /// reference height; `origin` (m): the bogie centre the hosts' reference poses are relative
    /// to; `prefix`: put before every name the template adds. Returns per wedge (name,
    /// reference c.g., contact names per interface: column, slope, pocket_wall, column_guide).
    #[pyo3(signature = (keys, layout, bolster, side_frame_l, side_frame_r, drop = 0.0, friction = true, friction_law = "stick-spring", origin = [0.0; 3], prefix = ""))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn add_suspension(
        &mut self,
        keys: std::collections::HashMap<String, f64>,
        layout: &str,
        bolster: usize,
        side_frame_l: usize,
        side_frame_r: usize,
        drop: f64,
        friction: bool,
        friction_law: &str,
        origin: [f64; 3],
        prefix: &str,
    ) -> PyResult<Vec<(String, [f64; 3], Vec<Vec<String>>)>> {
        use wedgerig_suspension as susp;
        let params = susp::Params::from_keys(&|k| keys.get(k).copied(), layout)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let law = match friction_law {
            "stick-spring" => FrictionLaw::StickSpring,
            // the regularisation velocity of add_contact's default
            "regularized" => FrictionLaw::Regularized { velocity: 1e-4 },
            other => {
                return Err(PyValueError::new_err(
                    susp::ParamError::FrictionLaw(other.to_string()).to_string(),
                ))
            }
        };
        let hosts = susp::Hosts {
            bolster,
            side_frames: [side_frame_l, side_frame_r],
        };
        let placement = susp::Placement {
            origin: Vector3::from(origin),
            prefix: prefix.to_string(),
        };
        let built = susp::add_suspension(
            &mut self.model,
            &params,
            hosts,
            &placement,
            drop,
            friction,
            law,
        );
        Ok(built
            .into_iter()
            .map(|w| {
                let names = w
                    .contacts
                    .iter()
                    .map(|c| c.iter().map(|(n, _)| n.clone()).collect())
                    .collect();
                (w.name, [w.reference.x, w.reference.y, w.reference.z], names)
            })
            .collect())
    }

    /// The model as JSON text, every number exactly (the FMU's model file, see
    /// wedgerig_fmu::modelfile).
    fn to_json(&self) -> String {
        wedgerig_fmu::modelfile::to_json(&self.model)
    }

    /// numbers of bodies, springs and contacts
    fn counts(&self) -> (usize, usize, usize) {
        (
            self.model.bodies.len(),
            self.model.springs.len(),
            self.model.contacts.len(),
        )
    }
}

/// Runs a model built by a ModelBuilder. Validation happens here (ValueError); advance_to
/// integrates in chunks without holding the GIL and raises SimulationError if the run cannot
/// go on — the samples recorded until then stay readable.
#[pyclass(module = "wedgerig._engine")]
struct Simulator {
    sim: wedgerig_engine::Simulator,
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (builder, *, rtol = 1e-4, atol = 1e-8, max_step = 1e-3, min_step = 1e-12, initial_step = 1e-5, output_rate_hz = 1000.0, stall_steps = 500, stall_min_rate = 1e-3, stall_window_s = 2.0, channels = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        builder: &ModelBuilder,
        rtol: f64,
        atol: f64,
        max_step: f64,
        min_step: f64,
        initial_step: f64,
        output_rate_hz: f64,
        stall_steps: u64,
        stall_min_rate: f64,
        stall_window_s: f64,
        channels: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let settings = SolverSettings {
            rtol,
            atol,
            max_step,
            min_step,
            initial_step,
            stall_steps,
            stall_min_rate,
            stall_window: stall_window_s,
            ..SolverSettings::default()
        };
        let mut sim =
            wedgerig_engine::Simulator::new(builder.model.clone(), settings, output_rate_hz)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(names) = channels {
            sim.select_channels(&names)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        Ok(Self { sim })
    }

    /// Integrates towards t_end (s): True when it is reached, False when wall_limit_s seconds
    /// of wall time passed first (a later call goes on). Python's signal handlers run every
    /// ~20 ms meanwhile, so KeyboardInterrupt (or whatever a handler raises) comes out of
    /// this call promptly; the samples recorded until then stay readable.
    #[pyo3(signature = (t_end, wall_limit_s = None))]
    fn advance_to(
        &mut self,
        py: Python<'_>,
        t_end: f64,
        wall_limit_s: Option<f64>,
    ) -> PyResult<bool> {
        let start = Instant::now();
        let limit = match wall_limit_s {
            Some(w) if w.is_nan() || w < 0.0 => {
                return Err(PyValueError::new_err(format!(
                    "wall_limit_s = {w} must be ≥ 0 (s)"
                )))
            }
            Some(w) => Some(start + Duration::from_secs_f64(w.min(1e9))),
            None => None,
        };
        loop {
            // integrate in slices of at most SIGNAL_CHECK without the GIL
            let slice_end = Instant::now() + SIGNAL_CHECK;
            let deadline = limit.map_or(slice_end, |l| l.min(slice_end));
            let sim = &mut self.sim;
            let reached = py
                .detach(|| sim.advance_until(t_end, Some(deadline)))
                .map_err(|e| SimulationError::new_err(e.to_string()))?;
            if reached {
                return Ok(true);
            }
            py.check_signals()?;
            if limit.is_some_and(|l| Instant::now() >= l) {
                return Ok(false);
            }
        }
    }

    /// Records a sample at the current time (off the regular grid) unless one is there.
    fn record_final_sample(&mut self) {
        self.sim.record_final_sample();
    }

    /// current simulated time (s)
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// solver statistics: steps, rejected_steps, newton_iterations, newton_failures,
    /// rhs_evaluations, jacobian_evaluations, factorizations
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.sim.stats();
        let d = PyDict::new(py);
        d.set_item("steps", s.steps)?;
        d.set_item("rejected_steps", s.rejected_steps)?;
        d.set_item("newton_iterations", s.newton_iterations)?;
        d.set_item("newton_failures", s.newton_failures)?;
        d.set_item("rhs_evaluations", s.rhs_evaluations)?;
        d.set_item("jacobian_evaluations", s.jacobian_evaluations)?;
        d.set_item("factorizations", s.factorizations)?;
        Ok(d)
    }

    /// output channel names, column order of samples()
    fn channel_names(&self) -> Vec<String> {
        self.sim.channel_names().to_vec()
    }

    /// Records only the channels called `names` (in that order) from now on; before the first
    /// advance_to only. ValueError for an unknown name.
    fn select_channels(&mut self, names: Vec<String>) -> PyResult<()> {
        self.sim
            .select_channels(&names)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The equations of motion linearised about the current state: (A, names) with A the
    /// matrix of ż = A·z in minimal coordinates, 12 per free body (x, y, z m; rx, ry, rz rad,
    /// small rotation in body axes; vx, vy, vz m/s; wx, wy, wz rad/s body axes).
    fn linearize<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Vec<String>)> {
        let (a, names) = self.sim.linearize();
        let m = names.len();
        Ok((PyArray1::from_vec(py, a).reshape([m, m])?, names))
    }

    /// linearize() in world-axis rotation coordinates (for spinning bodies such as a rolling
    /// wheelset): per free body x, y, z (m), a small world-axis rotation rx, ry, rz (rad), vx,
    /// vy, vz (m/s) and ω′ = δω + ω₀ × φ (rad/s, world).
    fn linearize_world<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Vec<String>)> {
        matrix_and_names(py, self.sim.linearize_world())
    }

    /// every channel the model can record (what channels=None records)
    fn all_channel_names(&self) -> Vec<String> {
        self.sim.all_channel_names()
    }

    /// times of the recorded samples (s)
    fn sample_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.sample_times())
    }

    /// recorded samples, shape (n_samples, n_channels)
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.sim.sample_times().len();
        let nc = self.sim.channel_names().len();
        PyArray1::from_slice(py, self.sim.samples()).reshape([n, nc])
    }

    /// Moves the recorded samples out without copying them: (times (n,), samples (n,
    /// n_channels)); the simulator keeps none afterwards (use at the end of a run).
    #[allow(clippy::type_complexity)]
    fn take_samples<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
        let nc = self.sim.channel_names().len();
        let (times, data) = self.sim.take_samples();
        let n = times.len();
        let samples = PyArray1::from_vec(py, data).reshape([n, nc])?;
        Ok((PyArray1::from_vec(py, times), samples))
    }

    /// (work done by driven bodies, energy dissipated) so far (J)
    #[getter]
    fn work(&self) -> (f64, f64) {
        let w = self.sim.work();
        (w[0], w[1])
    }

    /// every work quadrature so far (J): (work done by driven bodies, energy dissipated, work
    /// the rails' material does on the wheelsets, −V times the wheel–rail forces along the
    /// track frame's x), integrated with the states (the channels `work.drive`,
    /// `work.dissipated`, `work.rails`, `work.rails_along_x` sample them)
    #[getter]
    fn quadratures(&self) -> (f64, f64, f64, f64) {
        let q = self.sim.quadratures();
        (
            q[wedgerig_engine::mechanism::Q_DRIVE_WORK],
            q[wedgerig_engine::mechanism::Q_DISSIPATED],
            q[wedgerig_engine::mechanism::Q_RAIL_WORK],
            q[wedgerig_engine::mechanism::Q_RAIL_WORK_ALONG_X],
        )
    }

    /// message of the failure that stopped the run, or None
    #[getter]
    fn failure(&self) -> Option<String> {
        self.sim.failure().map(|e| e.to_string())
    }
}

/// The FMU's input and output variables for a model file with its "fmu" section: a list of
/// (name, value reference, causality, unit, description, start or None).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn fmu_io_variables(
    model_json: &str,
) -> PyResult<Vec<(String, u32, String, String, String, Option<f64>)>> {
    let s = wedgerig_fmu::spec::Suspension::from_json(model_json)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(wedgerig_fmu::spec::io_variables(&s)
        .into_iter()
        .map(|v| {
            (
                v.name,
                v.vr,
                v.causality.to_string(),
                v.unit.to_string(),
                v.description,
                v.start,
            )
        })
        .collect())
}

/// The front wedge's triangle with its centroid at the origin (suspension template): apex,
/// column-bottom and slope-bottom corners (x, z in m), column and slope face normals.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn wedge_geometry(
    alpha_deg: f64,
    toe_deg: f64,
    height_m: f64,
) -> ([f64; 2], [f64; 2], [f64; 2], [f64; 2], [f64; 2]) {
    let g = wedgerig_suspension::WedgeGeometry::new(alpha_deg, toe_deg, height_m);
    (
        g.apex,
        g.column_bottom,
        g.slope_bottom,
        g.column_normal,
        g.slope_normal,
    )
}

/// Why a wedge cannot fit a bogie, or None (suspension template, `wedge_fit_problem`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn wedge_fit_problem(
    angle_deg: f64,
    toe_deg: f64,
    column_face_height_m: f64,
    cg_longitudinal_m: f64,
    cg_height_m: f64,
    width_m: f64,
    side_frame_cg_lateral_m: f64,
    spring_height_m: f64,
) -> Option<String> {
    wedgerig_suspension::wedge_fit_problem(&wedgerig_suspension::WedgeFit {
        angle_deg,
        toe_deg,
        column_face_height_m,
        cg_longitudinal_m,
        cg_height_m,
        width_m,
        side_frame_cg_lateral_m,
        spring_height_m,
    })
}

/// Why a wedge spring cannot take its preload in `layout`, or None (suspension template).
#[pyfunction]
fn preload_problem(
    layout: &str,
    preload_kn: f64,
    kzz_kn_per_m: f64,
    height_m: f64,
) -> PyResult<Option<String>> {
    use wedgerig_suspension::{Layout, ParamError};
    let layout = match layout {
        "variable-damping" => Layout::VariableDamping,
        "constant-damping" => Layout::ConstantDamping,
        other => {
            return Err(PyValueError::new_err(
                ParamError::Layout(other.to_string()).to_string(),
            ))
        }
    };
    Ok(wedgerig_suspension::preload_problem(
        layout,
        preload_kn,
        kzz_kn_per_m,
        height_m,
    ))
}

/// The FMU binary (a shared library exporting the fmi2 functions) built for this platform
/// with the engine, or None in a build without it.
#[pyfunction]
fn fmu_binary(py: Python<'_>) -> Option<Bound<'_, pyo3::types::PyBytes>> {
    FMU_BINARY.map(|b| pyo3::types::PyBytes::new(py, b))
}

/// A row-major square matrix and its coordinate names as (numpy array, names).
#[allow(clippy::type_complexity)]
fn matrix_and_names(
    py: Python<'_>,
    (a, names): (Vec<f64>, Vec<String>),
) -> PyResult<(Bound<'_, PyArray2<f64>>, Vec<String>)> {
    let m = names.len();
    Ok((PyArray1::from_vec(py, a).reshape([m, m])?, names))
}

/// The Hertz patch and Kalker's coefficients of one wheel–rail contact, as the engine's
/// wheel–rail element computes them: relative curvatures A (along the rolling direction) and
/// B (across), both 1/m, combined modulus E* (Pa), normal force N (N), Poisson's ratio ν.
/// Returns a dict: a, b (semi-axes along and across, m), approach (m), c11, c22, c23, c33.
#[pyfunction]
fn hertz_kalker<'py>(
    py: Python<'py>,
    curvature_x: f64,
    curvature_y: f64,
    e_star: f64,
    normal: f64,
    poisson: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use wedgerig_engine::wheelrail::{kalker_coefficients, HertzEllipse};
    let e = HertzEllipse::new(curvature_x, curvature_y, e_star).map_err(|e| {
        PyValueError::new_err(format!(
            "Hertz contact with curvatures ({curvature_x}, {curvature_y}) 1/m and E* = {e_star} Pa: {e:?}"
        ))
    })?;
    let p = e.patch(normal);
    let c = kalker_coefficients(p.a, p.b, poisson);
    let d = PyDict::new(py);
    d.set_item("a", p.a)?;
    d.set_item("b", p.b)?;
    d.set_item("approach", p.delta)?;
    d.set_item("c11", c.c11)?;
    d.set_item("c22", c.c22)?;
    d.set_item("c23", c.c23)?;
    d.set_item("c33", c.c33)?;
    Ok(d)
}

/// The compiled wedgerig engine.
#[pymodule]
fn _engine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fmu_io_variables, m)?)?;
    m.add_function(wrap_pyfunction!(fmu_binary, m)?)?;
    m.add_function(wrap_pyfunction!(wedge_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(wedge_fit_problem, m)?)?;
    m.add_function(wrap_pyfunction!(preload_problem, m)?)?;
    m.add_class::<ModelBuilder>()?;
    m.add_class::<Simulator>()?;
    m.add_function(wrap_pyfunction!(hertz_kalker, m)?)?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
