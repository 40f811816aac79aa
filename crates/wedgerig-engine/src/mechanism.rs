//! the mechanism: a model's equations of motion as an ODE, stage by stage —
//! kinematics, spring forces, contact forces, wheel–rail forces, accelerations, powers.
//!
//! Every body lives in the track frame ([`crate::track`]): while the frame's speed changes,
//! each body's acceleration gets the fictitious −a·x on top of gravity.
//!
//! State of each free body (13 numbers): c.g. position (3, m, world), orientation quaternion
//! (4: w, x, y, z), c.g. velocity (3, m/s, world), angular velocity (3, rad/s, body axes).
//! Quadratures: [0] work done on the mechanism by driven bodies (J), [1] energy dissipated by
//! contact damping and friction (J).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::body::{Body, BodyKinematics, Motion};
use crate::contact::{ContactForces, ContactMode};
use crate::integrator::{BlockMatrix, OdeProblem, Sparsity};
use crate::math::quaternion_rate;
use crate::model::Model;
use crate::spring::SpringForces;
use crate::track::FrameMotion;
use crate::wheelrail::WheelRailForces;

/// numbers of state per free body
pub const BODY_STATES: usize = 13;
/// quadrature index of the work done by driven bodies
pub const Q_DRIVE_WORK: usize = 0;
/// quadrature index of the dissipated energy
pub const Q_DISSIPATED: usize = 1;
/// quadrature index of the work the rails' material does on the wheelsets
pub const Q_RAIL_WORK: usize = 2;
/// quadrature index of −V times the wheel–rail forces' component along the track frame's x
/// (the locomotive's work if the rails' material streamed along x: on rigid tangent track
/// the same as [`Q_RAIL_WORK`]; on a moving track mass its material streams along the
/// mass's own axes)
pub const Q_RAIL_WORK_ALONG_X: usize = 3;

/// Force and moment (about the c.g.) accumulated on a body, world axes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

/// The mutable side of a simulation: discrete friction state and scratch space.
#[derive(Clone)]
pub struct Mechanism {
    pub model: Model,
    /// state offset of each body (None for fixed and driven bodies)
    pub offsets: Vec<Option<usize>>,
    /// friction anchor of each contact, plane-body coordinates
    pub anchors: Vec<Vector3<f64>>,
    /// anchors proposed for the end of the current step
    pending_anchors: Vec<Vector3<f64>>,
    /// per-stage results, valid after [`Mechanism::evaluate`]
    pub kin: Vec<BodyKinematics>,
    pub wrench: Vec<Wrench>,
    pub springs: Vec<SpringForces>,
    pub contacts: Vec<ContactForces>,
    pub wheelrails: Vec<WheelRailForces>,
    /// speed of the track frame at the last evaluation (m/s)
    pub speed: f64,
    /// distance the track frame has run at the last evaluation (m)
    pub distance: f64,
    /// gravity plus the track frame's fictitious acceleration at the last evaluation (m/s²,
    /// frame axes): on curved track gravity turned into the canted frame, less the frame
    /// origin's acceleration (dV/dt along x and the centripetal ω_F × V·x)
    pub effective_gravity: Vector3<f64>,
    /// the track frame's motion at the last evaluation (still on tangent track)
    pub frame: FrameMotion,
    /// kinematics of fixed bodies, computed once
    fixed_kin: Vec<BodyKinematics>,
    n_states: usize,
    /// every force element as (body a, body b, element)
    elements: Vec<(usize, usize, Element)>,
    /// plane (face) of each contact: contacts on the same plane of the same body share one
    face_of: Vec<usize>,
    /// the contact whose plane data stands for each face, and its world plane this evaluation
    faces: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    /// scratch of the structured Jacobian
    jac: JacobianScratch,
}

/// A force element: spring, contact or wheel–rail element, by index.
#[derive(Clone, Copy, Debug)]
enum Element {
    Spring(usize),
    Contact(usize),
    WheelRail(usize),
}

/// Work space of [`Mechanism::structured_jacobian`].
#[derive(Clone, Debug, Default)]
struct JacobianScratch {
    kin_base: Vec<BodyKinematics>,
    kin_pert: Vec<BodyKinematics>,
    wrench_base: Vec<Wrench>,
    wrench_own: Vec<Wrench>,
    /// wrenches of each element on its two bodies at the base state
    element_base: Vec<(Wrench, Wrench)>,
    y_pert: Vec<f64>,
    delta: Vec<f64>,
}

/// Node (pose: 7 states) of the free body whose states start at `offset`; its velocity node
/// is the next one (free bodies have consecutive 13-state blocks, two nodes each).
fn pose_node(offset: usize) -> usize {
    2 * (offset / BODY_STATES)
}

impl Mechanism {
    /// Lays out the state of `model` (which must be valid) and places every anchor under its
    /// contact point.
    pub fn new(model: Model) -> Self {
        let mut offsets = Vec::with_capacity(model.bodies.len());
        let mut n = 0;
        for b in &model.bodies {
            if b.is_free() {
                offsets.push(Some(n));
                n += BODY_STATES;
            } else {
                offsets.push(None);
            }
        }
        let nb = model.bodies.len();
        let fixed_kin = model
            .bodies
            .iter()
            .map(|b| match &b.motion {
                Motion::Fixed { pose } => BodyKinematics::at_rest(*pose),
                _ => BodyKinematics::at_rest(crate::math::Pose::identity()),
            })
            .collect();
        let elements = model
            .springs
            .iter()
            .enumerate()
            .map(|(i, sp)| (sp.body_a, sp.body_b, Element::Spring(i)))
            .chain(
                model
                    .contacts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c.point_body, c.plane_body, Element::Contact(i))),
            )
            .chain(
                model
                    .wheelrails
                    .iter()
                    .enumerate()
                    .map(|(i, w)| (w.wheelset, w.rail, Element::WheelRail(i))),
            )
            .collect();
        // contacts on one plane of one body: same normal and same offset along it
        let mut face_of = Vec::with_capacity(model.contacts.len());
        let mut faces: Vec<(usize, Vector3<f64>, Vector3<f64>)> = Vec::new();
        for (i, c) in model.contacts.iter().enumerate() {
            let same = faces.iter().position(|&(j, _, _)| {
                let o = &model.contacts[j];
                o.plane_body == c.plane_body
                    && o.plane_normal == c.plane_normal
                    && o.plane_normal.dot(&o.plane_point) == c.plane_normal.dot(&c.plane_point)
            });
            face_of.push(same.unwrap_or_else(|| {
                faces.push((i, Vector3::zeros(), Vector3::zeros()));
                faces.len() - 1
            }));
        }
        let mut m = Self {
            elements,
            face_of,
            faces,
            jac: JacobianScratch::default(),
            fixed_kin,
            anchors: vec![Vector3::zeros(); model.contacts.len()],
            pending_anchors: vec![Vector3::zeros(); model.contacts.len()],
            kin: vec![BodyKinematics::at_rest(crate::math::Pose::identity()); nb],
            wrench: vec![Wrench::default(); nb],
            springs: Vec::new(),
            contacts: Vec::new(),
            wheelrails: Vec::new(),
            speed: model.track.speed(0.0),
            distance: 0.0,
            effective_gravity: model.gravity,
            frame: FrameMotion::tangent(0.0),
            model,
            offsets,
            n_states: n,
        };
        // first evaluation sizes the per-element results
        let y0 = m.initial_state();
        m.kinematics(0.0, &y0);
        m.springs = m
            .model
            .springs
            .iter()
            .map(|s| s.forces(&m.kin[s.body_a], &m.kin[s.body_b]))
            .collect();
        m.contacts = m
            .model
            .contacts
            .iter()
            .enumerate()
            .map(|(i, c)| c.forces(&m.kin[c.point_body], &m.kin[c.plane_body], &m.anchors[i]))
            .collect();
        m.wheelrails = vec![WheelRailForces::default(); m.model.wheelrails.len()];
        m.evaluate(0.0, &y0);
        for (i, c) in m.model.contacts.iter().enumerate() {
            m.anchors[i] = m.contacts[i].anchor_in(&m.kin[c.plane_body]);
        }
        m
    }

    /// The state at t = 0 from the bodies' initial poses and velocities (relative to the track
    /// frame). On curved track the velocity states are absolute (see [`body_derivative`]):
    /// ũ = v + ω_F × r, w = Rᵀ(ω + ω_F).
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.n_states];
        let frame = self.model.layout.as_ref().map(|l| {
            let tr = &self.model.track;
            l.frame_motion(tr.distance(0.0), tr.speed(0.0), tr.frame_acceleration(0.0))
        });
        for (b, off) in self.model.bodies.iter().zip(&self.offsets) {
            if let (
                Motion::Free {
                    pose,
                    velocity,
                    angular_velocity,
                },
                Some(o),
            ) = (&b.motion, off)
            {
                let q = pose.rotation.quaternion();
                let (velocity, w_body) = match &frame {
                    Some(f) => (
                        velocity + f.omega.cross(&pose.position),
                        pose.rotation.inverse() * (angular_velocity + f.omega),
                    ),
                    None => (*velocity, pose.rotation.inverse() * angular_velocity),
                };
                y[*o..*o + 3].copy_from_slice(pose.position.as_slice());
                y[*o + 3..*o + 7].copy_from_slice(&[q.w, q.i, q.j, q.k]);
                y[*o + 7..*o + 10].copy_from_slice(velocity.as_slice());
                y[*o + 10..*o + 13].copy_from_slice(w_body.as_slice());
            }
        }
        y
    }

    /// stage 1: pose and velocity of every body
    fn kinematics(&mut self, t: f64, y: &[f64]) {
        // the track frame: its speed and fictitious acceleration
        self.speed = self.model.track.speed(t);
        self.distance = self.model.track.distance(t);
        let accel = self.model.track.frame_acceleration(t);
        let rotating = match &self.model.layout {
            None => {
                self.effective_gravity = self.model.gravity - Vector3::x() * accel;
                false
            }
            Some(l) => {
                // on curved track: the frame's turn and roll, gravity in its axes
                self.frame = l.frame_motion(self.distance, self.speed, accel);
                let r = l.orientation(self.distance);
                self.effective_gravity =
                    r.inverse() * self.model.gravity - self.frame.origin_acceleration;
                true
            }
        };
        let omega_f = self.frame.omega;
        for (i, b) in self.model.bodies.iter().enumerate() {
            self.kin[i] = match (&b.motion, self.offsets[i]) {
                (Motion::Free { .. }, Some(o)) => {
                    let q = UnitQuaternion::from_quaternion(Quaternion::new(
                        y[o + 3],
                        y[o + 4],
                        y[o + 5],
                        y[o + 6],
                    ));
                    let w_body = Vector3::new(y[o + 10], y[o + 11], y[o + 12]);
                    let rot = q.to_rotation_matrix().into_inner();
                    let position = Vector3::new(y[o], y[o + 1], y[o + 2]);
                    let mut velocity = Vector3::new(y[o + 7], y[o + 8], y[o + 9]);
                    let mut angular_velocity = rot * w_body;
                    if rotating {
                        // relative to the frame: v = ũ − ω_F × r, ω = R·w − ω_F
                        velocity -= omega_f.cross(&position);
                        angular_velocity -= omega_f;
                    }
                    BodyKinematics {
                        pose: crate::math::Pose {
                            position,
                            rotation: q,
                        },
                        velocity,
                        angular_velocity,
                        rotation: rot,
                    }
                }
                (Motion::Fixed { .. }, _) => self.fixed_kin[i],
                (Motion::Driven { driver }, _) => {
                    let s = driver.state(t);
                    BodyKinematics::new(s.pose, s.velocity, s.angular_velocity)
                }
                _ => unreachable!("free bodies always have a state offset"),
            };
            self.wrench[i] = Wrench::default();
        }
    }

    #[inline]
    fn apply(&mut self, body: usize, point: &Vector3<f64>, force: Vector3<f64>) {
        let c = self.kin[body].pose.position;
        let w = &mut self.wrench[body];
        w.force += force;
        w.moment += (point - c).cross(&force);
    }

    /// stage 2: coil-spring forces
    fn spring_forces(&mut self) {
        for i in 0..self.model.springs.len() {
            let s = &self.model.springs[i];
            let (a, b) = (s.body_a, s.body_b);
            let f = s.forces(&self.kin[a], &self.kin[b]);
            self.apply(b, &f.point, f.force_on_b);
            self.apply(a, &f.point, -f.force_on_b);
            self.wrench[b].moment += f.moment_on_b;
            self.wrench[a].moment -= f.moment_on_b;
            self.springs[i] = f;
        }
    }

    /// stage 3: point–plane contact forces (normal and friction)
    fn contact_forces(&mut self) {
        // each face's plane in world axes, once
        for (j, p0, n) in self.faces.iter_mut() {
            let c = &self.model.contacts[*j];
            (*p0, *n) = c.world_plane(&self.kin[c.plane_body]);
        }
        for i in 0..self.model.contacts.len() {
            let c = &self.model.contacts[i];
            let (p, q) = (c.point_body, c.plane_body);
            let (_, p0, n) = &self.faces[self.face_of[i]];
            let f = c.forces_on_plane(&self.kin[p], &self.kin[q], &self.anchors[i], p0, n);
            if f.mode != ContactMode::Open {
                self.apply(p, &f.point, f.force);
                self.apply(q, &f.point, -f.force);
            }
            self.contacts[i] = f;
        }
    }

    /// stage 4: wheel–rail forces (normal, creep, spin) on wheelsets and rails
    fn wheelrail_forces(&mut self) {
        for i in 0..self.model.wheelrails.len() {
            let w = &self.model.wheelrails[i];
            let (a, b) = (w.wheelset, w.rail);
            let f = self.wheelrail(i, &self.kin[a], &self.kin[b]);
            for p in f.points.iter().filter(|p| p.normal > 0.0) {
                self.apply(a, &p.point, p.force);
                self.apply(b, &p.point, -p.force);
                self.wrench[a].moment += p.moment;
                self.wrench[b].moment -= p.moment;
            }
            self.wheelrails[i] = f;
        }
    }

    /// Runs the force stages at (t, y); results are left in `kin`, `wrench`, `springs`,
    /// `contacts`, `wheelrails`.
    pub fn evaluate(&mut self, t: f64, y: &[f64]) {
        self.kinematics(t, y);
        self.spring_forces();
        self.contact_forces();
        self.wheelrail_forces();
    }

    /// Wheel–rail element `i` for wheelset kinematics `kw` and rail-body kinematics `kr`
    /// (track frame). On curved track the element works in the local track frame at the
    /// wheelset's own distance (its rails' section through the wheelset centre, at about
    /// s_f + x, moving at V): the wheelset's pose
    /// relative to that section, its velocity and angular velocity absolute less the section's
    /// V·x (the rails' material is at rest in the world, so it moves at −V·x − ω_L × p past
    /// the section, which the element takes as `rail_spin` = −ω_L); the rail body (fixed at
    /// the frame origin in every assembly) is read as the section itself. The forces come
    /// back into the track frame; Q, Y, shift and yaw stay in the local track's axes.
    fn wheelrail(&self, i: usize, kw: &BodyKinematics, kr: &BodyKinematics) -> WheelRailForces {
        let w = &self.model.wheelrails[i];
        let irr = self.model.irregularity.as_ref();
        let Some(layout) = &self.model.layout else {
            return w.forces_on(kw, kr, self.speed, irr, self.distance);
        };
        let c = kw.pose.position;
        let v = self.speed;
        // the rails' section through the wheelset centre: from s_f + x, two Newton steps onto
        // the foot point on the centre line (d(x_L)/ds = −(1 − κ·y_L))
        let mut x = c.x;
        let mut local = layout.local_track(self.distance, x, v);
        for _ in 0..2 {
            let c_l = local.rotation.inverse() * (c - local.origin);
            let k = layout.curvature_at(self.distance + x).0;
            x += c_l.x / (1.0 - k * c_l.y);
            local = layout.local_track(self.distance, x, v);
        }
        let (q, rt) = (local.rotation, local.rotation.inverse());
        let c_l = rt * (c - local.origin);
        // absolute velocity of the centre and angular velocity (frame axes)
        let omega_f = self.frame.omega;
        let v_abs = Vector3::x() * v + omega_f.cross(&c) + kw.velocity;
        let w_abs = kw.angular_velocity + omega_f;
        let kw_l = BodyKinematics::new(
            crate::math::Pose {
                position: c_l,
                rotation: rt * kw.pose.rotation,
            },
            rt * v_abs - Vector3::x() * v - local.omega.cross(&c_l),
            rt * w_abs - local.omega,
        );
        let mut f = w.forces_on_track(&kw_l, kr, v, irr, self.distance + x, -local.omega);
        for p in f.points.iter_mut() {
            p.point = local.origin + q * p.point;
            p.force = q * p.force;
            p.moment = q * p.moment;
        }
        f
    }

    /// "wheel-rail element 'name': …" for the first wheelset outside its contact table at the
    /// last evaluation, if any.
    pub fn wheelrail_outside(&self) -> Option<String> {
        let (w, f) = self
            .model
            .wheelrails
            .iter()
            .zip(&self.wheelrails)
            .find(|(_, f)| f.outside)?;
        let (lo, hi) = w.table.y_range();
        // the wheel whose shift from its own rail left the table (the left one if both did)
        let side = usize::from(f.rail_shift[0] >= lo && f.rail_shift[0] <= hi);
        let rails = if f.alignment != 0.0 || f.rail_shift[0] != f.rail_shift[1] {
            format!(
                " (at {:.4} mm, the rails' alignment {:.4} mm there)",
                f.lateral * 1e3,
                f.alignment * 1e3
            )
        } else {
            String::new()
        };
        Some(format!(
            "wheel-rail element '{}': the wheelset's lateral shift from its rails {:.4} mm{rails} \
             left its contact table's range [{:.4}, {:.4}] mm (derailed, or a table too narrow \
             for the motion) at its {} rail",
            w.name,
            f.rail_shift[side] * 1e3,
            lo * 1e3,
            hi * 1e3,
            ["left", "right"][side]
        ))
    }

    /// Wrenches (about each body's c.g., world) of element `e` on its two bodies for
    /// kinematics `ka`, `kb`.
    fn element_wrenches(
        &self,
        e: Element,
        ka: &BodyKinematics,
        kb: &BodyKinematics,
    ) -> (Wrench, Wrench) {
        let at = |k: &BodyKinematics, point: &Vector3<f64>, force: Vector3<f64>| Wrench {
            force,
            moment: (point - k.pose.position).cross(&force),
        };
        match e {
            Element::Spring(i) => {
                let f = self.model.springs[i].forces(ka, kb);
                let mut wb = at(kb, &f.point, f.force_on_b);
                let mut wa = at(ka, &f.point, -f.force_on_b);
                wb.moment += f.moment_on_b;
                wa.moment -= f.moment_on_b;
                (wa, wb)
            }
            Element::Contact(i) => {
                let f = self.model.contacts[i].forces(ka, kb, &self.anchors[i]);
                if f.mode == ContactMode::Open {
                    return (Wrench::default(), Wrench::default());
                }
                (at(ka, &f.point, f.force), at(kb, &f.point, -f.force))
            }
            Element::WheelRail(i) => {
                let f = self.wheelrail(i, ka, kb);
                let (mut wa, mut wb) = (Wrench::default(), Wrench::default());
                for p in f.points.iter().filter(|p| p.normal > 0.0) {
                    let (pa, pb) = (at(ka, &p.point, p.force), at(kb, &p.point, -p.force));
                    wa.force += pa.force;
                    wa.moment += pa.moment + p.moment;
                    wb.force += pb.force;
                    wb.moment += pb.moment - p.moment;
                }
                (wa, wb)
            }
        }
    }

    /// The sparsity of the equations of motion: two nodes per free body (pose: position and
    /// quaternion; velocities: linear and angular), the pose rows depending on the body's own
    /// states only, the velocity rows on every body it shares a spring or contact with.
    pub fn interaction_sparsity(&self) -> Sparsity {
        let mut nodes = Vec::new();
        let mut pairs = Vec::new();
        for &o in self.offsets.iter().flatten() {
            debug_assert_eq!(pose_node(o), nodes.len());
            nodes.push((o..o + 7).collect());
            nodes.push((o + 7..o + BODY_STATES).collect());
            let (p, v) = (pose_node(o), pose_node(o) + 1);
            pairs.extend([(p, v), (v, p)]);
        }
        for &(a, b, _) in &self.elements {
            if let (Some(ka), Some(kb)) = (self.offsets[a], self.offsets[b]) {
                for (r, c) in [(ka, kb), (kb, ka)] {
                    let row = pose_node(r) + 1;
                    pairs.extend([(row, pose_node(c)), (row, pose_node(c) + 1)]);
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        Sparsity { nodes, pairs }
    }

    /// ∂f/∂y by forward differences element by element: in each of 13 rounds the same state
    /// slot of every free body is perturbed, and every element is evaluated with one of its
    /// bodies perturbed and the other at the base state (twice when both are free). Each
    /// body's own rows come from its perturbed state and own wrench, its partners' velocity
    /// rows from the change of the shared elements' wrenches alone. Equal to a dense
    /// column-by-column difference to round-off; costs 13 rounds whatever the number of
    /// bodies. Returns the cost in f-evaluation equivalents.
    pub fn structured_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        scale: &[f64],
        jac: &mut BlockMatrix,
    ) -> u64 {
        let nb = self.model.bodies.len();
        let sqrt_eps = f64::EPSILON.sqrt();
        // base state: kinematics, element wrenches, total wrenches
        self.evaluate(t, y);
        let mut sc = std::mem::take(&mut self.jac);
        sc.kin_base.clone_from(&self.kin);
        sc.wrench_base.clone_from(&self.wrench);
        sc.element_base.clear();
        for &(a, b, e) in &self.elements {
            sc.element_base
                .push(self.element_wrenches(e, &sc.kin_base[a], &sc.kin_base[b]));
        }
        sc.y_pert.clear();
        sc.y_pert.extend_from_slice(y);
        sc.delta.resize(nb, 0.0);
        jac.clear();
        let mut element_evals = 0u64;
        let mut f_body = [0.0; BODY_STATES];
        for slot in 0..BODY_STATES {
            // perturb this slot of every free body
            for (b, off) in self.offsets.iter().enumerate() {
                if let Some(o) = off {
                    let j = o + slot;
                    let d = sqrt_eps * y[j].abs().max(scale[j]);
                    sc.y_pert[j] = y[j] + d;
                    sc.delta[b] = sc.y_pert[j] - y[j];
                }
            }
            self.kinematics(t, &sc.y_pert);
            sc.kin_pert.clone_from(&self.kin);
            sc.wrench_own.clone_from(&sc.wrench_base);
            // column node and position of this slot
            let (col_node, col_pos) = if slot < 7 { (0, slot) } else { (1, slot - 7) };
            for (ei, &(a, b, e)) in self.elements.iter().enumerate() {
                let (base_a, base_b) = sc.element_base[ei];
                for (moved, other) in [(a, b), (b, a)] {
                    if self.offsets[moved].is_none() {
                        continue;
                    }
                    // this element with `moved` perturbed and `other` at the base state
                    let (wa, wb) = if moved == a {
                        self.element_wrenches(e, &sc.kin_pert[a], &sc.kin_base[b])
                    } else {
                        self.element_wrenches(e, &sc.kin_base[a], &sc.kin_pert[b])
                    };
                    element_evals += 1;
                    let (w_moved, w_other, base_moved, base_other) = if moved == a {
                        (wa, wb, base_a, base_b)
                    } else {
                        (wb, wa, base_b, base_a)
                    };
                    let own = &mut sc.wrench_own[moved];
                    own.force += w_moved.force - base_moved.force;
                    own.moment += w_moved.moment - base_moved.moment;
                    // the partner's velocity rows: linear in the change of its wrench
                    if self.offsets[other].is_some() {
                        let body = &self.model.bodies[other];
                        let df = (w_other.force - base_other.force) / sc.delta[moved];
                        let dm = (w_other.moment - base_other.moment) / sc.delta[moved];
                        let dacc = df / body.mass;
                        let dalpha = sc.kin_base[other]
                            .rotation
                            .tr_mul(&dm)
                            .component_div(&body.inertia);
                        let (o_other, o_moved) = (self.offsets[other], self.offsets[moved]);
                        let row = pose_node(o_other.expect("free")) + 1;
                        let col = pose_node(o_moved.expect("free")) + col_node;
                        let ncols = if col_node == 0 { 7 } else { 6 };
                        let blk = jac.block_mut(row, col).expect("coupled pair");
                        for (r, v) in dacc.iter().chain(dalpha.iter()).enumerate() {
                            blk[r * ncols + col_pos] += v;
                        }
                    }
                }
            }
            // each body's own rows from its perturbed state and own wrench
            for (b, off) in self.offsets.iter().enumerate() {
                let Some(o) = *off else { continue };
                body_derivative(
                    &self.model.bodies[b],
                    &self.effective_gravity,
                    self.model.layout.is_some().then_some(&self.frame.omega),
                    &sc.y_pert[o..o + BODY_STATES],
                    &sc.kin_pert[b],
                    &sc.wrench_own[b],
                    &mut f_body,
                );
                let col = pose_node(o) + col_node;
                let ncols = if col_node == 0 { 7 } else { 6 };
                for (row_node, rows) in [(pose_node(o), 0..7), (pose_node(o) + 1, 7..13)] {
                    if let Some(blk) = jac.block_mut(row_node, col) {
                        for (r, i) in rows.enumerate() {
                            blk[r * ncols + col_pos] = (f_body[i] - f0[o + i]) / sc.delta[b];
                        }
                    }
                }
            }
            // back to the base state for the next slot
            for off in self.offsets.iter().flatten() {
                sc.y_pert[off + slot] = y[off + slot];
            }
        }
        self.jac = sc;
        // one evaluation for the base state, then the element evaluations in f equivalents
        let per_rhs = self.elements.len().max(1) as u64;
        1 + element_evals.div_ceil(per_rhs)
    }

    /// Power flowing into the mechanism from driven bodies (W): minus the power of the
    /// element forces acting on them.
    pub fn drive_power(&self) -> f64 {
        let mut p = 0.0;
        for (i, b) in self.model.bodies.iter().enumerate() {
            if let Motion::Driven { .. } = b.motion {
                let k = &self.kin[i];
                let w = &self.wrench[i];
                p -= w.force.dot(&k.velocity) + w.moment.dot(&k.angular_velocity);
            }
        }
        p
    }

    /// Power dissipated by contact damping and friction, by wheel–rail creep and normal
    /// damping, and by spring damping (W).
    pub fn dissipated_power(&self) -> f64 {
        self.springs.iter().map(|s| s.dissipation).sum::<f64>()
            + self.contacts.iter().map(|c| c.dissipation).sum::<f64>()
            + self.wheelrails.iter().map(|w| w.dissipation).sum::<f64>()
    }

    /// Power the rails' material delivers to the wheelsets through the wheel–rail contact
    /// forces (W; [`WheelRailForces::rail_power`]).
    pub fn rail_power(&self) -> f64 {
        self.wheelrails.iter().map(|w| w.rail_power).sum()
    }

    /// −V times the wheel–rail forces on the wheelsets along the track frame's x (W): the
    /// rate at which the rails change the wheelsets' momentum along the track, times −V
    /// ([`Q_RAIL_WORK_ALONG_X`]).
    pub fn rail_power_along_x(&self) -> f64 {
        let fx: f64 = self
            .wheelrails
            .iter()
            .flat_map(|w| w.points.iter().filter(|p| p.normal > 0.0))
            .map(|p| p.force.x)
            .sum();
        -self.speed * fx
    }

    /// Keeps the anchors proposed by the last evaluation (the final Newton iterate of the step
    /// just taken, which agrees with the accepted state to within the Newton tolerance), to be
    /// installed by [`Mechanism::accept_step`] once the step's output is written.
    pub fn hold_anchors(&mut self) {
        for (i, c) in self.model.contacts.iter().enumerate() {
            self.pending_anchors[i] = self.contacts[i].anchor_in(&self.kin[c.plane_body]);
        }
    }

    /// After an accepted step: installs the held anchors (the plastic part of the friction
    /// law: slipping contacts drag their anchors, open ones reset them) and renormalises the
    /// quaternions in `y`.
    pub fn accept_step(&mut self, y: &mut [f64]) {
        for o in self.offsets.iter().flatten() {
            let q = &mut y[o + 3..o + 7];
            let n = (q.iter().map(|v| v * v).sum::<f64>()).sqrt();
            q.iter_mut().for_each(|v| *v /= n);
        }
        self.anchors.copy_from_slice(&self.pending_anchors);
    }

    /// Name of the first body whose state is not finite, if any.
    pub fn non_finite_body(&self, y: &[f64]) -> Option<String> {
        for (b, off) in self.model.bodies.iter().zip(&self.offsets) {
            if let Some(o) = off {
                if y[*o..*o + BODY_STATES].iter().any(|v| !v.is_finite()) {
                    return Some(b.name.clone());
                }
            }
        }
        None
    }

    /// The body whose state vector holds state `i`, if any.
    pub fn body_of_state(&self, i: usize) -> Option<usize> {
        self.offsets
            .iter()
            .position(|o| o.is_some_and(|o| (o..o + BODY_STATES).contains(&i)))
    }

    /// The closed contact on `body` (as point or plane body) with the largest normal force at
    /// the last evaluation, if any.
    pub fn most_loaded_contact(&self, body: usize) -> Option<usize> {
        self.model
            .contacts
            .iter()
            .zip(&self.contacts)
            .enumerate()
            .filter(|(_, (c, f))| {
                (c.point_body == body || c.plane_body == body) && f.mode != ContactMode::Open
            })
            .max_by(|a, b| a.1 .1.normal.total_cmp(&b.1 .1.normal))
            .map(|(i, _)| i)
    }

    /// Kinetic energy of the free bodies (J).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for (i, b) in self.model.bodies.iter().enumerate() {
            if b.is_free() {
                let k = &self.kin[i];
                let w_body = k.pose.rotation.inverse() * k.angular_velocity;
                e += 0.5 * b.mass * k.velocity.norm_squared()
                    + 0.5 * w_body.component_mul(&b.inertia).dot(&w_body);
            }
        }
        e
    }

    /// Gravitational potential energy of the free bodies (J), zero at the world origin.
    pub fn gravity_energy(&self) -> f64 {
        let mut e = 0.0;
        for (i, b) in self.model.bodies.iter().enumerate() {
            if b.is_free() {
                e -= b.mass * self.model.gravity.dot(&self.kin[i].pose.position);
            }
        }
        e
    }

    /// Force and moment (world, about the c.g.) that the ground or actuator must apply to a
    /// fixed or driven body to keep it on its path; zero for free bodies.
    pub fn actuator_wrench(&self, t: f64, body: usize) -> Wrench {
        let b = &self.model.bodies[body];
        let w = &self.wrench[body];
        let g = self.effective_gravity * b.mass;
        if self.model.layout.is_some() && !b.is_free() {
            return self.actuator_wrench_turning(t, body);
        }
        match &b.motion {
            Motion::Free { .. } => Wrench::default(),
            Motion::Fixed { .. } => Wrench {
                force: -w.force - g,
                moment: -w.moment,
            },
            Motion::Driven { driver } => {
                let s = driver.state(t);
                let r = s.pose.rotation;
                let wb = r.inverse() * s.angular_velocity;
                let ab = r.inverse() * s.angular_acceleration;
                let i_wb = wb.component_mul(&b.inertia);
                let euler = r * (ab.component_mul(&b.inertia) + wb.cross(&i_wb));
                Wrench {
                    force: s.acceleration * b.mass - w.force - g,
                    moment: euler - w.moment,
                }
            }
        }
    }
}

impl Mechanism {
    /// [`Mechanism::actuator_wrench`] of a fixed or driven body in a turning track frame: the
    /// absolute acceleration of its path a + α_F × r + ω_F × (ω_F × r) + 2ω_F × v (less the
    /// origin's, which `effective_gravity` holds), and Euler's equations with the absolute
    /// angular velocity ω + ω_F, whose body-axes rate is Rᵀ(α + α_F) − (Rᵀω) × w_abs.
    fn actuator_wrench_turning(&self, t: f64, body: usize) -> Wrench {
        let b = &self.model.bodies[body];
        let w = &self.wrench[body];
        let k = &self.kin[body];
        let f = &self.frame;
        let (a_rel, alpha_rel) = match &b.motion {
            Motion::Driven { driver } => {
                let s = driver.state(t);
                (s.acceleration, s.angular_acceleration)
            }
            _ => (Vector3::zeros(), Vector3::zeros()),
        };
        let r = k.pose.position;
        let acc = a_rel
            + f.alpha.cross(&r)
            + f.omega.cross(&f.omega.cross(&r))
            + 2.0 * f.omega.cross(&k.velocity);
        let rt = k.rotation.transpose();
        let wb = rt * (k.angular_velocity + f.omega);
        let ab = rt * (alpha_rel + f.alpha) - (rt * k.angular_velocity).cross(&wb);
        let i_wb = wb.component_mul(&b.inertia);
        Wrench {
            force: (acc - self.effective_gravity) * b.mass - w.force,
            moment: k.rotation * (ab.component_mul(&b.inertia) + wb.cross(&i_wb)) - w.moment,
        }
    }
}

/// stage 4 for one free body: the 13 state derivatives (Newton–Euler, Euler's equations in
/// body axes) from its state `y` (13), kinematics and resultant element wrench.
///
/// On tangent track (`omega_f` None) the states are the position r, the orientation q, the
/// velocity v and the body-axes angular velocity w relative to the (translating) track frame.
/// On curved track the frame turns at ω_F (frame axes) and the velocity states are absolute:
/// ũ = u − V·x (the c.g.'s absolute velocity u less the frame origin's, frame axes) and w the
/// absolute angular velocity in body axes. Then ṙ = ũ − ω_F × r, q̇ = ½ q ⊗ (w − Rᵀω_F),
/// dũ/dt = F/m + g_F − a_O − ω_F × ũ (`gravity` = g_F − a_O), and Euler's equations for w
/// are the inertial ones: the centrifugal, Coriolis and Euler forces and the gyroscopic
/// terms of the turning frame all come from these few terms, and no state jumps where ω_F
/// does (the kink of a cant ramp). docs/model.md, "Track frame".
fn body_derivative(
    b: &Body,
    gravity: &Vector3<f64>,
    omega_f: Option<&Vector3<f64>>,
    y: &[f64],
    k: &BodyKinematics,
    w: &Wrench,
    out: &mut [f64; BODY_STATES],
) {
    let q = Quaternion::new(y[3], y[4], y[5], y[6]);
    let w_abs = Vector3::new(y[10], y[11], y[12]);
    let mut acc = w.force / b.mass + gravity;
    let mut w_body = w_abs;
    if let Some(om) = omega_f {
        // the turning frame: Coriolis-like −ω_F × ũ, the orientation relative to the frame
        acc -= om.cross(&Vector3::new(y[7], y[8], y[9]));
        w_body = k.rotation.tr_mul(&k.angular_velocity);
    }
    let w_body_rel = w_body;
    let w_body = w_abs;
    let tau_body = k.rotation.tr_mul(&w.moment);
    let gyro = w_body.cross(&w_body.component_mul(&b.inertia));
    let alpha = (tau_body - gyro).component_div(&b.inertia);
    // k.velocity is ũ − ω_F × r on curved track, (y7, y8, y9) on tangent track
    out[0..3].copy_from_slice(k.velocity.as_slice());
    out[3..7].copy_from_slice(&quaternion_rate(&q, &w_body_rel));
    out[7..10].copy_from_slice(acc.as_slice());
    out[10..13].copy_from_slice(alpha.as_slice());
}

impl OdeProblem for Mechanism {
    fn dim(&self) -> usize {
        self.n_states
    }

    fn n_quadratures(&self) -> usize {
        4
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64], dq: &mut [f64]) {
        self.evaluate(t, y);
        // stage 4: accelerations of the free bodies (Newton–Euler, Euler's equations in body axes)
        let mut f_body = [0.0; BODY_STATES];
        for (i, b) in self.model.bodies.iter().enumerate() {
            let Some(o) = self.offsets[i] else { continue };
            body_derivative(
                b,
                &self.effective_gravity,
                self.model.layout.is_some().then_some(&self.frame.omega),
                &y[o..o + BODY_STATES],
                &self.kin[i],
                &self.wrench[i],
                &mut f_body,
            );
            dy[o..o + BODY_STATES].copy_from_slice(&f_body);
        }
        // stage 5: powers for the energy balance
        dq[Q_DRIVE_WORK] = self.drive_power();
        dq[Q_DISSIPATED] = self.dissipated_power();
        dq[Q_RAIL_WORK] = self.rail_power();
        dq[Q_RAIL_WORK_ALONG_X] = self.rail_power_along_x();
    }

    fn sparsity(&self) -> Sparsity {
        self.interaction_sparsity()
    }

    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        f0: &[f64],
        scale: &[f64],
        jac: &mut BlockMatrix,
    ) -> Option<u64> {
        Some(self.structured_jacobian(t, y, f0, scale, jac))
    }

    fn tolerance_scale(&self) -> Vec<f64> {
        // atol multipliers: positions 1 (m), quaternion parts 10 (an orientation error acts
        // through a lever of about 0.1 m), velocities 100 /s, angular velocities 1000 /s. The
        // velocity scale is set by friction, not by the contact forces: sliding on the sloped
        // face runs at about the Stribeck velocity (1 mm/s), so velocity errors must stay well
        // below it. With 1000 /s the baseline's k_loading drifts by 7 % at the default rtol.
        let per_body = [
            1.0, 1.0, 1.0, 10.0, 10.0, 10.0, 10.0, 100.0, 100.0, 100.0, 1000.0, 1000.0, 1000.0,
        ];
        (0..self.n_states)
            .map(|i| per_body[i % BODY_STATES])
            .collect()
    }

    fn relative_scale(&self) -> Vec<f64> {
        // rtol on velocities only: positions and orientations depend on the origin
        (0..self.n_states)
            .map(|i| if i % BODY_STATES >= 7 { 1.0 } else { 0.0 })
            .collect()
    }
}
