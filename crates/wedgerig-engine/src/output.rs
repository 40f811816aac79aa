//! output channels: names and one decimated sample of every channel.

use nalgebra::UnitQuaternion;

use crate::contact::ContactMode;
use crate::math::rotation_vector;
use crate::mechanism::{Mechanism, Q_DISSIPATED, Q_DRIVE_WORK, Q_RAIL_WORK, Q_RAIL_WORK_ALONG_X};

/// Channels of every body, in order, after the body name and a dot. Positions of the c.g. (m),
/// rotation vector from the initial orientation (rad), velocity (m/s), angular velocity
/// (rad/s), resultant element force and moment about the c.g. (N, N·m) and the actuator or
/// ground force and moment that keep a driven or fixed body on its path (zero for free bodies);
/// all world axes.
pub const BODY_CHANNELS: [&str; 24] = [
    "x", "y", "z", "rx", "ry", "rz", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "mx",
    "my", "mz", "act_fx", "act_fy", "act_fz", "act_mx", "act_my", "act_mz",
];
/// Channels of every spring: force on the top body (N, world).
pub const SPRING_CHANNELS: [&str; 3] = ["fx", "fy", "fz"];
/// Channels of every contact: normal force (N), friction magnitude (N), total force on the
/// point body (N, world), sliding speed (m/s), mode (0 open, 1 stick, 2 slip), penetration (m).
pub const CONTACT_CHANNELS: [&str; 8] = ["fn", "ft", "fx", "fy", "fz", "slip", "mode", "pen"];
/// Channels of every wheel–rail element, after its name and a dot: the wheelset's lateral
/// shift relative to the track (m), yaw (angle of attack, rad) and roll (rad); per wheel
/// (`l`, `r`) Q (vertical wheel load, N), Y (lateral force of the wheel on the rail towards
/// the field side, N) and L/V = Y/Q; per contact point (`l1`, `r1` first points, `l2`, `r2`
/// second points at the flange, zero while absent) the normal force N (N), the creep forces
/// Fx, Fy (N, contact frame) and spin moment Mz (N·m), the creepages ξx, ξy (–) and φ (1/m),
/// the elastic approach (m, negative when apart), the contact angle (rad) and the contact
/// positions on the wheel and rail profiles (m, profile frames).
pub fn wheelrail_channels() -> Vec<String> {
    let mut v: Vec<String> = ["y", "yaw", "roll"].iter().map(|s| s.to_string()).collect();
    for w in ["l", "r"] {
        v.extend(["q", "y", "l_v"].iter().map(|c| format!("{w}.{c}")));
    }
    for p in crate::wheelrail::element::POINT_NAMES {
        v.extend(WHEELRAIL_POINT_CHANNELS.iter().map(|c| format!("{p}.{c}")));
    }
    v
}
/// Channels of one wheel–rail contact point (see [`wheelrail_channels`]).
pub const WHEELRAIL_POINT_CHANNELS: [&str; 11] = [
    "fn", "fx", "fy", "mz", "xi_x", "xi_y", "phi", "pen", "angle", "wheel_y", "rail_y",
];
/// number of channels of one wheel–rail element
pub const WHEELRAIL_CHANNEL_COUNT: usize = 9 + 4 * WHEELRAIL_POINT_CHANNELS.len();

/// Global channels (J): kinetic and gravitational energy of the free bodies, elastic energy of
/// springs and contacts, work done by driven bodies, energy dissipated by contacts, work
/// done by the rails' material on the wheelsets.
pub const GLOBAL_CHANNELS: [&str; 8] = [
    "energy.kinetic",
    "energy.gravity",
    "energy.spring",
    "energy.contact",
    "work.drive",
    "work.dissipated",
    "work.rails",
    "work.rails_along_x",
];

/// All channel names of a mechanism, in sample order.
pub fn channel_names(m: &Mechanism) -> Vec<String> {
    let mut v = Vec::new();
    for b in &m.model.bodies {
        v.extend(BODY_CHANNELS.iter().map(|c| format!("{}.{c}", b.name)));
    }
    for s in &m.model.springs {
        v.extend(SPRING_CHANNELS.iter().map(|c| format!("{}.{c}", s.name)));
    }
    for c in &m.model.contacts {
        v.extend(CONTACT_CHANNELS.iter().map(|k| format!("{}.{k}", c.name)));
    }
    let wr = wheelrail_channels();
    for w in &m.model.wheelrails {
        v.extend(wr.iter().map(|k| format!("{}.{k}", w.name)));
    }
    v.extend(GLOBAL_CHANNELS.iter().map(|s| s.to_string()));
    v
}

/// Which channels a run records: the columns of the full channel list, and which groups of
/// values must be computed for them.
#[derive(Clone, Debug)]
pub struct OutputPlan {
    /// every channel: write the full row directly
    full: bool,
    /// per body, the 8 vector groups of [`BODY_CHANNELS`] (position, rotation, velocity,
    /// angular velocity, force, moment, actuator force, actuator moment)
    body: Vec<[bool; 8]>,
    spring: Vec<bool>,
    contact: Vec<bool>,
    wheelrail: Vec<bool>,
    global: bool,
    /// indices into the full row, in output order
    columns: Vec<usize>,
    /// the full row, filled only where needed
    scratch: Vec<f64>,
}

impl OutputPlan {
    /// Every channel of `m`.
    pub fn all(m: &Mechanism) -> Self {
        let n = channel_names(m).len();
        Self {
            full: true,
            body: vec![[true; 8]; m.model.bodies.len()],
            spring: vec![true; m.model.springs.len()],
            contact: vec![true; m.model.contacts.len()],
            wheelrail: vec![true; m.model.wheelrails.len()],
            global: true,
            columns: (0..n).collect(),
            scratch: Vec::new(),
        }
    }

    /// The channels called `names` (in that order), or the first unknown name.
    pub fn select(m: &Mechanism, names: &[String]) -> Result<Self, String> {
        let all = channel_names(m);
        let index: std::collections::HashMap<&str, usize> = all
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let nb = m.model.bodies.len();
        let ns = m.model.springs.len();
        let nc = m.model.contacts.len();
        let nw = m.model.wheelrails.len();
        let mut plan = Self {
            full: false,
            body: vec![[false; 8]; nb],
            spring: vec![false; ns],
            contact: vec![false; nc],
            wheelrail: vec![false; nw],
            global: false,
            columns: Vec::with_capacity(names.len()),
            scratch: vec![0.0; all.len()],
        };
        let (b_end, s_end) = (
            nb * BODY_CHANNELS.len(),
            nb * BODY_CHANNELS.len() + ns * SPRING_CHANNELS.len(),
        );
        let c_end = s_end + nc * CONTACT_CHANNELS.len();
        let w_end = c_end + nw * WHEELRAIL_CHANNEL_COUNT;
        for name in names {
            let &j = index
                .get(name.as_str())
                .ok_or_else(|| format!("no output channel called '{name}'"))?;
            plan.columns.push(j);
            if j < b_end {
                let (b, k) = (j / BODY_CHANNELS.len(), j % BODY_CHANNELS.len());
                plan.body[b][k / 3] = true;
            } else if j < s_end {
                plan.spring[(j - b_end) / SPRING_CHANNELS.len()] = true;
            } else if j < c_end {
                plan.contact[(j - s_end) / CONTACT_CHANNELS.len()] = true;
            } else if j < w_end {
                plan.wheelrail[(j - c_end) / WHEELRAIL_CHANNEL_COUNT] = true;
            } else {
                plan.global = true;
            }
        }
        plan.full = plan.columns.len() == all.len()
            && plan.columns.iter().enumerate().all(|(i, &j)| i == j);
        Ok(plan)
    }

    /// number of recorded channels
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// whether no channel is recorded
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
}

/// Appends one sample at (t, y, q) of the channels of `plan` to `out`; `r0` are the initial
/// orientations. Only the groups the plan needs are computed.
pub fn write_planned_sample(
    m: &mut Mechanism,
    t: f64,
    y: &[f64],
    q: &[f64],
    r0: &[UnitQuaternion<f64>],
    plan: &mut OutputPlan,
    out: &mut Vec<f64>,
) {
    if plan.full {
        write_sample(m, t, y, q, r0, out);
        return;
    }
    if plan.columns.is_empty() {
        // no channel asked for: only the sample time is kept
        return;
    }
    m.evaluate(t, y);
    let row = &mut plan.scratch;
    let mut j = 0;
    for (i, r0i) in r0.iter().enumerate() {
        let groups = plan.body[i];
        if groups.iter().any(|g| *g) {
            for (g, v) in body_groups(m, t, i, r0i, &groups).iter().enumerate() {
                if groups[g] {
                    row[j + 3 * g..j + 3 * g + 3].copy_from_slice(v.as_slice());
                }
            }
        }
        j += BODY_CHANNELS.len();
    }
    for (s, &needed) in m.springs.iter().zip(&plan.spring) {
        if needed {
            row[j..j + 3].copy_from_slice(s.force_on_b.as_slice());
        }
        j += SPRING_CHANNELS.len();
    }
    for (c, &needed) in m.contacts.iter().zip(&plan.contact) {
        if needed {
            row[j..j + CONTACT_CHANNELS.len()].copy_from_slice(&contact_row(c));
        }
        j += CONTACT_CHANNELS.len();
    }
    for (w, &needed) in m.wheelrails.iter().zip(&plan.wheelrail) {
        if needed {
            row[j..j + WHEELRAIL_CHANNEL_COUNT].copy_from_slice(&wheelrail_row(w));
        }
        j += WHEELRAIL_CHANNEL_COUNT;
    }
    if plan.global {
        row[j..j + GLOBAL_CHANNELS.len()].copy_from_slice(&global_row(m, q));
    }
    out.extend(plan.columns.iter().map(|&c| row[c]));
}

/// The 8 vector groups of [`BODY_CHANNELS`] of body `i`; the rotation vector and the actuator
/// wrench only where `groups` asks for them (zero otherwise).
fn body_groups(
    m: &Mechanism,
    t: f64,
    i: usize,
    r0: &UnitQuaternion<f64>,
    groups: &[bool; 8],
) -> [nalgebra::Vector3<f64>; 8] {
    let k = m.kin[i];
    let w = m.wrench[i];
    let a = if groups[6] || groups[7] {
        m.actuator_wrench(t, i)
    } else {
        crate::mechanism::Wrench::default()
    };
    let r = if groups[1] {
        rotation_vector(&(k.pose.rotation * r0.inverse()))
    } else {
        nalgebra::Vector3::zeros()
    };
    [
        k.pose.position,
        r,
        k.velocity,
        k.angular_velocity,
        w.force,
        w.moment,
        a.force,
        a.moment,
    ]
}

fn contact_row(c: &crate::contact::ContactForces) -> [f64; 8] {
    let mode = match c.mode {
        ContactMode::Open => 0.0,
        ContactMode::Stick => 1.0,
        ContactMode::Slip => 2.0,
    };
    [
        c.normal,
        c.friction.norm(),
        c.force.x,
        c.force.y,
        c.force.z,
        c.slip_speed,
        mode,
        c.penetration,
    ]
}

fn wheelrail_row(w: &crate::wheelrail::WheelRailForces) -> [f64; WHEELRAIL_CHANNEL_COUNT] {
    let mut row = [0.0; WHEELRAIL_CHANNEL_COUNT];
    row[..3].copy_from_slice(&[w.lateral, w.yaw, w.roll]);
    for side in 0..2 {
        let (q, y, lv) = w.wheel_totals(side);
        row[3 + 3 * side..6 + 3 * side].copy_from_slice(&[q, y, lv]);
    }
    let n = WHEELRAIL_POINT_CHANNELS.len();
    for (k, p) in w.points.iter().enumerate() {
        if p.present {
            row[9 + k * n..9 + (k + 1) * n].copy_from_slice(&[
                p.normal,
                p.creep_force.fx,
                p.creep_force.fy,
                p.creep_force.mz,
                p.creep.xi_x,
                p.creep.xi_y,
                p.creep.phi,
                p.penetration,
                p.angle,
                p.wheel_y,
                p.rail_y,
            ]);
        }
    }
    row
}

fn global_row(m: &Mechanism, q: &[f64]) -> [f64; GLOBAL_CHANNELS.len()] {
    let spring_energy: f64 = m.springs.iter().map(|s| s.energy).sum();
    let contact_energy: f64 = m.contacts.iter().map(|c| c.energy).sum::<f64>()
        + m.wheelrails.iter().map(|w| w.energy).sum::<f64>();
    [
        m.kinetic_energy(),
        m.gravity_energy(),
        spring_energy,
        contact_energy,
        q[Q_DRIVE_WORK],
        q[Q_DISSIPATED],
        q[Q_RAIL_WORK],
        q[Q_RAIL_WORK_ALONG_X],
    ]
}

/// Appends one sample at (t, y, q) to `out`; `r0` are the initial orientations.
pub fn write_sample(
    m: &mut Mechanism,
    t: f64,
    y: &[f64],
    q: &[f64],
    r0: &[UnitQuaternion<f64>],
    out: &mut Vec<f64>,
) {
    m.evaluate(t, y);
    for (i, r0i) in r0.iter().enumerate() {
        for v in body_groups(m, t, i, r0i, &[true; 8]) {
            out.extend_from_slice(v.as_slice());
        }
    }
    for s in &m.springs {
        out.extend_from_slice(s.force_on_b.as_slice());
    }
    for c in &m.contacts {
        out.extend_from_slice(&contact_row(c));
    }
    for w in &m.wheelrails {
        out.extend_from_slice(&wheelrail_row(w));
    }
    out.extend_from_slice(&global_row(m, q));
}
