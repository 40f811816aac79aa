//! curved track: the turning, rolling track frame against Newton's laws in the world, a body
//! held at rest in a canted curve against its hand forces, and a wheelset's contact against
//! the rails of its own local track.

mod common;

use common::*;
use nalgebra::{Matrix6, UnitQuaternion, Vector3};
use wedgerig_engine::mechanism::Mechanism;
use wedgerig_engine::wheelrail::reference::ConesOnKnifeEdges;
use wedgerig_engine::{
    Body, CreepLaw, Model, Motion, Pose, Simulator, SolverSettings, Spring, TrackLayout,
    TrackSpeed, WheelRail, WheelRailParams,
};

fn tight() -> SolverSettings {
    SolverSettings {
        rtol: 1e-9,
        atol: 1e-12,
        max_step: 2e-3,
        ..SolverSettings::default()
    }
}

/// tangent to 5 m, a 30 m clothoid with its cant ramp into a left curve of 150 m radius with
/// θ = −0.1 rad (150 mm over 1.5 m), 25 m of curve, a 20 m clothoid back to tangent
fn s_curve() -> TrackLayout {
    TrackLayout::new(
        &[5.0, 35.0, 60.0, 80.0],
        &[0.0, 1.0 / 150.0, 1.0 / 150.0, 0.0],
        &[0.0, -0.1, -0.1, 0.0],
    )
    .unwrap()
}

/// The world pose of the track frame at distance s (the world is the frame at s = 0).
fn frame_in_world(l: &TrackLayout, s: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let (x, y) = l.chord(0.0, s);
    (Vector3::new(x, y, 0.0), l.orientation(s))
}

#[test]
fn a_free_body_flies_newtons_parabola_in_the_world_through_a_canted_transition_and_curve() {
    // no element: in the world the c.g. follows X0 + U0·t + g·t²/2 and the angular momentum
    // R·I·w stays constant, whatever the frame does. 4 s at 20 m/s runs the frame over the
    // clothoids, the cant ramps (ω_F steps at their ends) and the curve
    let layout = s_curve();
    let v = 20.0;
    let mut m = Model::new(Vector3::new(0.0, 0.0, -G));
    m.track = TrackSpeed::constant(v);
    m.layout = Some(layout.clone());
    let inertia = Vector3::new(1.0, 2.0, 3.5);
    let r0 = Vector3::new(3.0, 0.5, 1.0);
    let (v0, w0) = (Vector3::new(0.3, -0.2, 4.0), Vector3::new(0.5, 2.0, -1.0));
    let q0 = UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.2, 0.3));
    let mut body = Body::free(
        "b",
        2.0,
        inertia,
        Pose {
            position: r0,
            rotation: q0,
        },
    );
    if let Motion::Free {
        velocity,
        angular_velocity,
        ..
    } = &mut body.motion
    {
        *velocity = v0;
        *angular_velocity = w0;
    }
    m.add_body(body);
    let mut sim = Simulator::new(m, tight(), 10.0).unwrap();
    // at t = 0 the frame is the world (tangent, no cant): absolute velocity V·x + v0
    let u0 = Vector3::x() * v + v0;
    let l0 = q0 * (q0.inverse() * w0).component_mul(&inertia);
    let g = Vector3::new(0.0, 0.0, -G);
    for t in [1.0, 2.0, 3.0, 4.0] {
        sim.advance_to(t).unwrap();
        let y = sim.state();
        let (p, rf) = frame_in_world(&layout, v * t);
        let r = Vector3::new(y[0], y[1], y[2]);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(y[3], y[4], y[5], y[6]));
        let world = p + rf * r;
        let want = r0 + u0 * t + 0.5 * g * t * t;
        assert!((world - want).norm() < 1e-6, "t {t}: {world:?} vs {want:?}");
        // the velocity state ũ is the absolute velocity less V·x_F
        let u = rf * (Vector3::new(y[7], y[8], y[9]) + Vector3::x() * v);
        assert!((u - (u0 + g * t)).norm() < 1e-6, "t {t}: {u:?}");
        let w = Vector3::new(y[10], y[11], y[12]);
        let l = rf * q * w.component_mul(&inertia);
        assert!((l - l0).norm() < 1e-6 * l0.norm(), "t {t}: {l:?} vs {l0:?}");
    }
    // the frame did turn and roll: 4 s took it through the whole curve
    assert!(layout.heading_at(80.0) > 0.2 && layout.roll_at(50.0).0 == -0.1);
}

/// A steady left curve of radius `radius` with track roll `roll` everywhere, a body of mass
/// `mass` (inertia diag(1, 2, 30)) on a spring to the fixed rails at the frame origin,
/// released at rest relative to the frame at deflection `d` (m) and rotation `dr` (rad).
fn held_body(v: f64, radius: f64, roll: f64, d: Vector3<f64>, dr: Vector3<f64>) -> Model {
    let mut m = Model::new(Vector3::new(0.0, 0.0, -G));
    m.track = TrackSpeed::constant(v);
    m.layout = Some(TrackLayout::new(&[0.0], &[1.0 / radius], &[roll]).unwrap());
    let rails = m.add_body(Body::fixed(
        "rails",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    let mut body = Body::free(
        "b",
        100.0,
        Vector3::new(1.0, 2.0, 30.0),
        Pose {
            position: d,
            rotation: UnitQuaternion::from_scaled_axis(dr),
        },
    );
    // at rest relative to the frame
    if let Motion::Free { velocity, .. } = &mut body.motion {
        *velocity = Vector3::zeros();
    }
    let b = m.add_body(body);
    m.add_spring(Spring {
        name: "k".into(),
        body_a: rails,
        body_b: b,
        frame_a: Pose::identity(),
        frame_b: Pose::identity(),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: Matrix6::from_diagonal(&nalgebra::Vector6::new(1e5, 1e5, 1e5, 10.0, 10.0, 10.0)),
    });
    m
}

/// The spring's deflection and rotation that hold a body of mass m (inertia diag(1, 2, 30))
/// at rest relative to the frame in a steady curve (κ = 1/R, roll θ) at speed V, by hand:
/// the absolute acceleration of a point at rest at r is a_O + ω × (ω × r) with
/// a_O = κV²(0, cos θ, −sin θ) (towards the curve centre, horizontal) and ω = κV(0, sin θ,
/// cos θ) in frame axes; gravity there is −g(0, sin θ, cos θ); the body turns at ω, which in
/// its axes is Rᵀω, and Euler's equations need R·(Rᵀω × I·Rᵀω). The spring (100 kN/m,
/// 10 N·m/rad) must supply all of it at its own deflection d and rotation dr, a fixed point
/// found by iteration (the offset and the tilt are small corrections). Returns (d, dr, F) with
/// F the force at the frame origin (r = 0): m·a_O − m·g.
fn holding(v: f64, radius: f64, roll: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (m, k) = (100.0, 1.0 / radius);
    let inertia = Vector3::new(1.0, 2.0, 30.0);
    let (s, c) = roll.sin_cos();
    let a_o = k * v * v * Vector3::new(0.0, c, -s);
    let g = -G * Vector3::new(0.0, s, c);
    let w = k * v * Vector3::new(0.0, s, c);
    let (mut d, mut dr) = (Vector3::zeros(), Vector3::zeros());
    for _ in 0..50 {
        let f = m * (a_o + w.cross(&w.cross(&d)) - g);
        let r = UnitQuaternion::from_scaled_axis(dr);
        let wb = r.inverse() * w;
        let mo = r * wb.cross(&wb.component_mul(&inertia));
        (d, dr) = (-f / 1e5, -mo / 10.0);
    }
    (d, dr, m * (a_o - g))
}

#[test]
fn a_body_at_rest_in_a_canted_curve_needs_the_centripetal_force_and_stays_put() {
    // released at the deflection of the hand force (spring 100 kN/m, 10 N·m/rad), it stays
    // at rest: a wrong centrifugal, cant or gyroscopic term would set it swinging by its
    // error (2 mm for the centrifugal 200 N of this case, 1 mrad for the 0.01 N·m moment)
    for (v, radius, roll) in [
        (20.0, 300.0, -0.08),
        (30.0, 150.0, 0.0),
        (25.0, 600.0, 0.12),
    ] {
        let (d, dr, _) = holding(v, radius, roll);
        let mut sim = Simulator::new(held_body(v, radius, roll, d, dr), tight(), 50.0).unwrap();
        sim.advance_to(1.0).unwrap();
        let y = sim.state();
        let r = Vector3::new(y[0], y[1], y[2]);
        assert!((r - d).norm() < 1e-9, "{v} {radius} {roll}: {r:?} vs {d:?}");
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(y[3], y[4], y[5], y[6]));
        assert!(
            (q.scaled_axis() - dr).norm() < 1e-6 * dr.norm().max(1e-3),
            "{:?} vs {dr:?}",
            q.scaled_axis()
        );
    }
}

#[test]
fn at_the_balancing_speed_the_cant_carries_the_centripetal_force() {
    // V² = g·R·tan|θ| (≈ g·R·h/G for small θ): no lateral force in the track plane, the
    // body's weight and centrifugal force add to m·g/cos θ along the track's normal
    let (radius, roll) = (400.0, -0.1_f64);
    let v = (G * radius * roll.abs().tan()).sqrt();
    let (d, dr, f) = holding(v, radius, roll);
    assert!(f.y.abs() < 1e-12 * f.z, "{f:?}");
    assert!((f.z - 100.0 * G / roll.cos()).abs() < 1e-9 * f.z);
    // the engine agrees: held at the hand deflection, the spring's force on the body is the
    // hand force (with the offset's centripetal part, 1e-6 of it here)
    let mech = Mechanism::new(held_body(v, radius, roll, d, dr));
    let spring = mech.springs[0].force_on_b;
    assert!((spring - f).norm() < 1e-5 * f.norm(), "{spring:?} vs {f:?}");
    // and the body's acceleration relative to the frame is zero (the derivative of ũ is
    // α_F × r = 0 in a steady curve)
    let mut mech = mech;
    let y = mech.initial_state();
    let (mut dy, mut dq) = (vec![0.0; y.len()], vec![0.0; mech.n_quadratures()]);
    use wedgerig_engine::integrator::OdeProblem;
    mech.rhs(0.0, &y, &mut dy, &mut dq);
    assert!(dy[7..13].iter().all(|a| a.abs() < 1e-9), "{:?}", &dy[7..13]);
    // the small-angle form of the balancing speed, √(g·R·h/G) with h/G = sin|θ|, is 0.25 %
    // slower at this cant
    let v_small = (G * radius * roll.abs().sin()).sqrt();
    assert!((v / v_small - 1.0 - 0.0025).abs() < 2e-4, "{}", v / v_small);
}

const CONES: ConesOnKnifeEdges = ConesOnKnifeEdges {
    r0: 0.46,
    e_rail: 0.75,
    e_wheel: 0.75,
    taper: 0.05,
};

/// a wheelset on cones over knife edges (the tests' exact table) at x, seated on its local
/// track: the model, and the wheelset's pose relative to the local track (shift y, drop
/// 0.1 mm under the rigid height) and its spin V/r0 about the axle
fn wheelset_on_curve(layout: TrackLayout, v: f64, x: f64, y: f64, law: CreepLaw) -> Model {
    let mut m = Model::new(Vector3::new(0.0, 0.0, -G));
    m.track = TrackSpeed::constant(v);
    let local = layout.local_track(0.0, x, v);
    let f = layout.frame_motion(0.0, v, 0.0);
    m.layout = Some(layout);
    let (phi, z, _, _) = CONES.rigid_contact(y);
    let q_l = UnitQuaternion::from_scaled_axis(Vector3::new(phi, 0.0, 0.0));
    let c_l = Vector3::new(0.0, y, z - 1e-4);
    // in the frame: on the local section, moving with it (absolute velocity V along the
    // local rails, turning with the section), spinning at V/r0 about its axle
    let position = local.origin + local.rotation * c_l;
    let rotation = local.rotation * q_l;
    let (_, _, sl0, _) = CONES.rigid_contact(0.0);
    let r = 0.46 + 0.05 * (0.75 - sl0);
    let v_abs = local.rotation * Vector3::x() * v + local.rotation * local.omega.cross(&c_l);
    let velocity = v_abs - Vector3::x() * v - f.omega.cross(&position);
    let angular_velocity =
        local.rotation * local.omega - f.omega + rotation * Vector3::new(0.0, v / r, 0.0);
    let mut ws = Body::free(
        "wheelset",
        1500.0,
        Vector3::new(800.0, 100.0, 800.0),
        Pose { position, rotation },
    );
    if let Motion::Free {
        velocity: v0,
        angular_velocity: w0,
        ..
    } = &mut ws.motion
    {
        *v0 = velocity;
        *w0 = angular_velocity;
    }
    let ws = m.add_body(ws);
    let rail = m.add_body(Body::fixed(
        "rails",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    m.add_wheelrail(WheelRail {
        name: "ws".into(),
        wheelset: ws,
        rail,
        table: CONES.table(1e-4, 0.012),
        params: WheelRailParams {
            creep_law: law,
            ..WheelRailParams::steel()
        },
        ellipses: Default::default(),
    });
    m
}

#[test]
fn a_centred_wheelset_in_a_curve_creeps_by_the_rails_length_difference() {
    // centred, yawed with the local track, spinning at V/r0: the inner (left) rail's material
    // runs at V(1 − κe), the outer at V(1 + κe), so ξx = −κe on the left wheel and +κe on the
    // right (the wheel's surface running backwards faster than the inner rail); the lateral
    // creepage is zero, and the spin gains κ·cos δ (the wheelset turns at κV with the track)
    let (radius, v) = (300.0, 20.0);
    let layout = TrackLayout::new(&[0.0], &[1.0 / radius], &[0.0]).unwrap();
    let mech = Mechanism::new(wheelset_on_curve(layout, v, 0.0, 0.0, CreepLaw::Linear));
    let w = &mech.wheelrails[0];
    let (l, r) = (&w.points[0], &w.points[1]);
    let ke = 0.75 / radius;
    assert!((l.creep.xi_x + ke).abs() < 1e-6 * ke, "{}", l.creep.xi_x);
    assert!((r.creep.xi_x - ke).abs() < 1e-6 * ke, "{}", r.creep.xi_x);
    assert!(l.creep.xi_y.abs() < 1e-9 && r.creep.xi_y.abs() < 1e-9);
    let cd = 0.05_f64.atan().cos();
    let sd = 0.05_f64.atan().sin();
    let phi_l = -sd / 0.46 + cd / radius;
    let phi_r = sd / 0.46 + cd / radius;
    // ξ and φ to the first order of the small roll and of κ·y
    assert!(
        (l.creep.phi - phi_l).abs() < 1e-3 * phi_l.abs(),
        "{} vs {phi_l}",
        l.creep.phi
    );
    assert!(
        (r.creep.phi - phi_r).abs() < 1e-3 * phi_r.abs(),
        "{} vs {phi_r}",
        r.creep.phi
    );
    // the longitudinal creep forces turn the wheelset into the curve (positive yaw moment)
    assert!(l.creep_force.fx > 0.0 && r.creep_force.fx < 0.0);
    // it is where pure rolling is not: the shift y = −κ·e·r0/λ (outwards) would cancel ξx
    assert!(w.yaw.abs() < 1e-12 && w.lateral.abs() < 1e-12);
}

#[test]
fn a_wheelset_on_its_local_track_far_from_the_frame_origin_sees_what_one_at_the_origin_sees() {
    // the wagon's wheelsets sit up to 8 m from the frame origin: there the curve is
    // x²/2R away and turned by x/R. Placed on its own rails at its own distance, a wheelset
    // sees the forces, creepages and shift of one at the origin, to round-off — with cant
    // and a shift from the centre line
    for (radius, roll) in [(300.0, 0.0), (150.0, -0.1), (600.0, 0.08)] {
        let layout = TrackLayout::new(&[0.0], &[1.0 / radius], &[roll]).unwrap();
        let at = |x: f64| {
            let law = CreepLaw::Polach(wedgerig_engine::wheelrail::PolachParams::constant(0.3));
            let mech = Mechanism::new(wheelset_on_curve(layout.clone(), 20.0, x, -2.03e-3, law));
            mech.wheelrails[0]
        };
        let (a, b) = (at(0.0), at(7.3 + 0.86));
        assert!(
            (a.lateral - b.lateral).abs() < 1e-12 && (a.yaw - b.yaw).abs() < 1e-10,
            "{} {} {} {}",
            a.lateral,
            b.lateral,
            a.yaw,
            b.yaw
        );
        for k in 0..2 {
            let (p, q) = (&a.points[k], &b.points[k]);
            let n = p.normal;
            assert!(
                (p.normal - q.normal).abs() < 1e-7 * n,
                "{k}: {} {}",
                p.normal,
                q.normal
            );
            assert!(
                (p.force_track - q.force_track).norm() < 1e-7 * n,
                "{k}: {:?} {:?} {:?} {:?}",
                p.force_track,
                q.force_track,
                p.creep,
                q.creep
            );
            for (u, w) in [
                (p.creep.xi_x, q.creep.xi_x),
                (p.creep.xi_y, q.creep.xi_y),
                (p.creep.phi, q.creep.phi),
            ] {
                assert!((u - w).abs() < 1e-9, "{radius} {roll} {k}: {u} vs {w}");
            }
        }
        // and it is really far out: the curve there is 0.1 m from the frame's tangent
        let off = layout.local_track(0.0, 8.16, 20.0).origin;
        assert!((off.y - 8.16_f64.powi(2) / (2.0 * radius) * roll.cos()).abs() < 1e-3);
    }
}

#[test]
fn left_and_right_curves_mirror_a_wheelset_to_round_off() {
    // the same wheelset, shifted 1 mm outwards of a left curve and 1 mm outwards of the
    // mirrored right curve (cant mirrored too): Q, Y, ξx swap sides, ξy, φ and the lateral
    // forces change sign with the sides swapped
    let law = CreepLaw::Polach(wedgerig_engine::wheelrail::PolachParams::constant(0.3));
    let run = |sign: f64| {
        let layout = TrackLayout::new(&[0.0], &[sign / 400.0], &[-sign * 0.06]).unwrap();
        let mech = Mechanism::new(wheelset_on_curve(layout, 20.0, 4.0, -sign * 1.03e-3, law));
        mech.wheelrails[0]
    };
    let (l, r) = (run(1.0), run(-1.0));
    assert!((l.lateral + r.lateral).abs() < 1e-15 && (l.yaw + r.yaw).abs() < 1e-12);
    for side in 0..2 {
        let (ql, yl, _) = l.wheel_totals(side);
        let (qr, yr, _) = r.wheel_totals(1 - side);
        assert!((ql - qr).abs() < 1e-9 * ql, "Q {ql} {qr}");
        assert!((yl - yr).abs() < 1e-9 * ql, "Y {yl} {yr}");
        let (p, q) = (&l.points[side], &r.points[1 - side]);
        assert!((p.creep.xi_x - q.creep.xi_x).abs() < 1e-12);
        assert!((p.creep.xi_y + q.creep.xi_y).abs() < 1e-12);
        assert!((p.creep.phi + q.creep.phi).abs() < 1e-9);
    }
}

#[test]
fn a_wheelset_swaying_through_mirrored_canted_curves_mirrors_sample_by_sample() {
    // released 1 mm outwards at 10 m/s into a left curve and into the mirrored right curve
    // (transition, cant ramp, curve of 2 km), free, linear creep: the two runs mirror each
    // other to the integrator's tolerance (their step sequences part at round-off: sums of
    // three and more terms are not mirror-exact), the element itself to round-off (above)
    let run = |sign: f64| {
        let layout =
            TrackLayout::new(&[2.0, 12.0], &[0.0, sign / 2000.0], &[0.0, -sign * 0.05]).unwrap();
        let m = wheelset_on_curve(layout, 10.0, 0.0, -sign * 1.03e-3, CreepLaw::Linear);
        let settings = SolverSettings {
            rtol: 1e-7,
            atol: 1e-11,
            max_step: 2e-3,
            ..SolverSettings::default()
        };
        let mut sim = Simulator::new(m, settings, 100.0).unwrap();
        sim.advance_to(2.0).unwrap();
        let names = sim.channel_names().to_vec();
        let col = |n: &str| {
            let j = names.iter().position(|c| c == n).unwrap();
            sim.samples()
                .chunks(names.len())
                .map(|r| r[j])
                .collect::<Vec<f64>>()
        };
        (
            col("wheelset.y"),
            col("ws.yaw"),
            col("ws.l.q"),
            col("ws.r.q"),
            col("ws.l.y"),
            col("ws.r.y"),
        )
    };
    let (a, b) = (run(1.0), run(-1.0));
    let w = 1500.0 * G;
    let worst = |u: &[f64], v: &[f64], s: f64| {
        u.iter()
            .zip(v)
            .fold(0.0_f64, |m, (p, q)| m.max((p - s * q).abs()))
    };
    let (dy, dyaw) = (worst(&a.0, &b.0, -1.0), worst(&a.1, &b.1, -1.0));
    let dq = worst(&a.2, &b.3, 1.0).max(worst(&a.3, &b.2, 1.0));
    let dl = worst(&a.4, &b.5, 1.0).max(worst(&a.5, &b.4, 1.0));
    // 1e-8 m of a few mm; the wheel loads ring at the contact resonance after the release
    // (lightly damped, 100 Hz), where the parted step sequences show most: 2e-4 of the weight
    assert!(dy < 2e-8 && dyaw < 1e-8, "{dy} {dyaw}");
    assert!(dq < 5e-4 * w && dl < 1e-4 * w, "{dq} {dl}");
    // it did curve: the wheelset moved outwards by mm
    assert!(a.0.iter().fold(0.0_f64, |m, v| m.max(v.abs())) > 1e-3);
}
