//! a wheelset on track: coned wheels on knife-edge rails through an exact rigid contact table,
//! in the track frame — static wheel loads, free rolling, Klingel's kinematic oscillation,
//! the structured Jacobian, a ramped frame speed and a wheelset leaving its table.

mod common;

use common::*;
use nalgebra::{UnitQuaternion, Vector3};
use wedgerig_engine::integrator::{BlockMatrix, OdeProblem};
use wedgerig_engine::mechanism::Mechanism;
use wedgerig_engine::wheelrail::reference::ConesOnKnifeEdges;
use wedgerig_engine::wheelrail::{HertzEllipse, PolachParams};
use wedgerig_engine::{
    Body, ContactTable, CreepLaw, Model, Motion, Pose, SimErrorKind, Simulator, SolverSettings,
    TrackSpeed, WheelRail, WheelRailParams,
};

const R0: f64 = 0.46;
/// the knife edges at y = ±E_RAIL, the wheels' tape circles at ±E_WHEEL along the axle
const E_RAIL: f64 = 0.75;
const E_WHEEL: f64 = 0.75;
const LAMBDA: f64 = 0.05;
const MASS: f64 = 1500.0;
const INERTIA: [f64; 3] = [800.0, 100.0, 800.0];

const CONES: ConesOnKnifeEdges = ConesOnKnifeEdges {
    r0: R0,
    e_rail: E_RAIL,
    e_wheel: E_WHEEL,
    taper: LAMBDA,
};

fn cone_on_knife_edges(y: f64) -> (f64, f64, f64, f64) {
    CONES.rigid_contact(y)
}

fn table(step: f64, half_range: f64) -> ContactTable {
    CONES.table(step, half_range)
}

/// The drop of the wheelset below its rigid height at which each of two wheels carries half
/// the weight (m): the Hertz approach of N = m·g/(2 cos δ) along the normal, over cos δ.
fn static_drop() -> f64 {
    let p = WheelRailParams::steel();
    let cd = LAMBDA.atan().cos();
    let e = HertzEllipse::new(0.5 * cd / R0, 0.5 * p.max_curvature, p.e_star).unwrap();
    e.approach(MASS * G / (2.0 * cd)) / cd
}

fn wheelset_model(v: f64, y0: f64, drop: f64, law: CreepLaw) -> Model {
    let mut m = Model::new(Vector3::new(0.0, 0.0, -G));
    m.track = TrackSpeed::constant(v);
    let (phi, z, _, _) = cone_on_knife_edges(y0);
    let mut ws = Body::free(
        "wheelset",
        MASS,
        Vector3::from(INERTIA),
        Pose {
            position: Vector3::new(0.0, y0, z - drop),
            rotation: UnitQuaternion::from_scaled_axis(Vector3::new(phi, 0.0, 0.0)),
        },
    );
    let (_, z0, sl0, _) = cone_on_knife_edges(0.0);
    let r_centred = R0 + LAMBDA * (E_WHEEL - sl0);
    assert!((z0 - r_centred).abs() < 1e-12);
    if let Motion::Free {
        angular_velocity, ..
    } = &mut ws.motion
    {
        *angular_velocity = Vector3::new(0.0, v / r_centred, 0.0);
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
        table: table(1e-4, 0.012),
        params: WheelRailParams {
            creep_law: law,
            ..WheelRailParams::steel()
        },
        ellipses: Default::default(),
    });
    m
}

fn channel(sim: &Simulator, name: &str) -> Vec<f64> {
    let names = sim.channel_names();
    let j = names.iter().position(|n| n == name).expect(name);
    sim.samples()
        .chunks(names.len())
        .map(|row| row[j])
        .collect()
}

fn settings() -> SolverSettings {
    SolverSettings {
        rtol: 1e-6,
        atol: 1e-10,
        max_step: 2e-3,
        ..SolverSettings::default()
    }
}

#[test]
fn the_exact_table_of_the_test_has_the_coned_wheelsets_conicity() {
    // rigid roll φ = Δr/(2e) moves each contact along the cone: γ = Δr/2y = λe/(e − λr0)
    // to first order (docs/model.md, the contact geometry's checks)
    let y = 1e-4;
    let (_, _, sl, sr) = cone_on_knife_edges(y);
    let dr = LAMBDA * (E_WHEEL - sl) - LAMBDA * (E_WHEEL + sr);
    let gamma = dr / (2.0 * y);
    let want = LAMBDA * E_RAIL / (E_RAIL - LAMBDA * R0);
    assert!((gamma - want).abs() < 1e-4 * want, "{gamma} vs {want}");
}

#[test]
fn static_wheel_loads_sum_to_the_weight_and_mirror_left_right() {
    // released at rest at the Hertz approach of half the weight per wheel (a little off:
    // the contact frequency rings down) and settled: Q_l + Q_r = m·g, Q_l = Q_r, each wheel
    // pushing its rail outwards by Q·tan δ (the normals lean inwards)
    let mut sim = Simulator::new(
        wheelset_model(0.0, 0.0, static_drop(), CreepLaw::Linear),
        settings(),
        100.0,
    )
    .unwrap();
    sim.advance_to(0.5).unwrap();
    let last = |n: &str| *channel(&sim, n).last().unwrap();
    let (ql, qr) = (last("ws.l.q"), last("ws.r.q"));
    let w = MASS * G;
    assert!((ql + qr - w).abs() < 1e-6 * w, "Q {ql} + {qr} vs {w}");
    // left = right to 1e-5 of the weight, not to round-off: the blend of the table's two
    // rows has a kink at the grid row where the centred wheelset sits (element.rs,
    // BLEND_GRADIENT), which shifts its rest by a few µm
    assert!((ql - qr).abs() < 1e-5 * w, "Q {ql} vs {qr}");
    let (yl, yr) = (last("ws.l.y"), last("ws.r.y"));
    assert!((yl - ql * LAMBDA).abs() < 1e-4 * w && (yl - yr).abs() < 1e-4 * w);
    assert!((last("ws.l.l_v") - LAMBDA).abs() < 1e-6);
    // it stays centred to µm (the kink above) and unyawed
    assert!(
        last("wheelset.y").abs() < 1e-5 && last("ws.yaw").abs() < 1e-9,
        "y {} yaw {}",
        last("wheelset.y"),
        last("ws.yaw")
    );
}

#[test]
fn a_centred_wheelset_rolls_freely_at_the_track_speed() {
    // the frame runs at 10 m/s, the wheelset spins at V/r0: it stays at x = 0, its creepages
    // ξx, ξy and longitudinal creep forces vanish, its spin stays V/r0 (no braking)
    let v = 10.0;
    let mut sim = Simulator::new(
        wheelset_model(
            v,
            0.0,
            static_drop(),
            CreepLaw::Polach(PolachParams::constant(0.3)),
        ),
        settings(),
        100.0,
    )
    .unwrap();
    sim.advance_to(0.5).unwrap();
    let last = |n: &str| *channel(&sim, n).last().unwrap();
    for p in ["l1", "r1"] {
        assert!(last(&format!("ws.{p}.xi_x")).abs() < 1e-7, "{p}");
        assert!(last(&format!("ws.{p}.xi_y")).abs() < 1e-7, "{p}");
        assert!(last(&format!("ws.{p}.fx")).abs() < 1.0, "{p}");
    }
    assert!(last("wheelset.x").abs() < 1e-7 && last("wheelset.vx").abs() < 1e-6);
    let (_, _, sl0, _) = cone_on_knife_edges(0.0);
    let r = R0 + LAMBDA * (E_WHEEL - sl0);
    assert!((last("wheelset.wy") - v / r).abs() < 1e-6 * v / r);
}

#[test]
fn the_structured_jacobian_of_a_rolling_wheelset_equals_the_dense_one() {
    let mut mech = Mechanism::new(wheelset_model(
        10.0,
        2e-3,
        static_drop(),
        CreepLaw::Polach(PolachParams::constant(0.3)),
    ));
    let y = mech.initial_state();
    let n = mech.dim();
    let scale: Vec<f64> = mech.tolerance_scale().iter().map(|s| s * 1e-8).collect();
    let (mut f0, mut f1, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; mech.n_quadratures()]);
    mech.rhs(0.0, &y, &mut f0, &mut q);
    let mut dense = vec![0.0; n * n];
    let mut yp = y.clone();
    for j in 0..n {
        let h = f64::EPSILON.sqrt() * y[j].abs().max(scale[j]);
        yp[j] = y[j] + h;
        let h = yp[j] - y[j];
        mech.rhs(0.0, &yp, &mut f1, &mut q);
        for i in 0..n {
            dense[i * n + j] = (f1[i] - f0[i]) / h;
        }
        yp[j] = y[j];
    }
    let mut jac = BlockMatrix::new(&mech.sparsity());
    mech.rhs(0.0, &y, &mut f0, &mut q);
    mech.structured_jacobian(0.0, &y, &f0, &scale, &mut jac);
    let s = jac.to_dense();
    for i in 0..n {
        let row_max = (0..n)
            .map(|j| dense[i * n + j].abs())
            .fold(1e-300, f64::max);
        for j in 0..n {
            let (a, b) = (s[i * n + j], dense[i * n + j]);
            assert!((a - b).abs() <= 1e-6 * row_max, "J[{i},{j}] {a} vs {b}");
        }
    }
    // the creep forces make the lateral row depend on the lateral velocity (f22/V damping)
    assert!(dense[8 * n + 8] < -100.0, "∂v̇y/∂vy = {}", dense[8 * n + 8]);
}

/// Zero crossings (linear interpolation) of a sampled signal.
fn crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    (1..y.len())
        .filter(|&i| y[i - 1] * y[i] < 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]))
        .collect()
}

#[test]
fn a_coned_wheelset_released_off_centre_sways_at_klingels_wavelength() {
    // linear creep, 5 m/s, 2 mm off centre: Klingel's kinematic oscillation 2π√(r0·e/λ)
    // with the cone's taper λ, r0 and e the centred rolling radius and half contact distance.
    // Not the table's Δr conicity γ = λe/(e − λr0) (1.6 % shorter): the roll φ = γy/e that
    // raises Δr also moves the wheel's contact material sideways by r0·φ̇, so pure rolling
    // needs ψ = ẏ(1 + r0γ/e)/V, and (1 + r0γ/e)/γ = 1/λ exactly on knife edges
    // (docs/model.md). Inertia and gravitational stiffness shift it by < 0.2 % at this
    // speed (measured 16.525 m at 2.5, 5 and 10 m/s alike).
    let v = 5.0;
    let mut sim = Simulator::new(
        wheelset_model(v, 2e-3, static_drop(), CreepLaw::Linear),
        SolverSettings {
            rtol: 1e-5,
            atol: 1e-9,
            max_step: 5e-3,
            ..SolverSettings::default()
        },
        200.0,
    )
    .unwrap();
    sim.advance_to(5.0).unwrap();
    let t = sim.sample_times().to_vec();
    let y = channel(&sim, "wheelset.y");
    let c = crossings(&t, &y);
    assert!(c.len() >= 3, "{c:?}");
    let period = 2.0 * (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let measured = v * period;
    let (_, _, sl0, _) = cone_on_knife_edges(0.0);
    let r = R0 + LAMBDA * (E_WHEEL - sl0);
    let klingel = 2.0 * std::f64::consts::PI * (r * E_RAIL / LAMBDA).sqrt();
    assert!(
        (measured / klingel - 1.0).abs() < 0.003,
        "wavelength {measured} m vs Klingel {klingel} m"
    );
    // and the Δr conicity's prediction is off by the roll term
    let gamma = LAMBDA * E_RAIL / (E_RAIL - LAMBDA * R0);
    let by_delta_r = 2.0 * std::f64::consts::PI * (r * E_RAIL / gamma).sqrt();
    assert!(
        measured / by_delta_r - 1.0 > 0.012,
        "{measured} vs {by_delta_r}"
    );
}

#[test]
fn a_ramped_frame_speed_pushes_every_body_back_by_its_acceleration() {
    // a free body with no element in a frame accelerating at a: it accelerates at −a in the
    // frame (the fictitious force −m·a), x(t) = −a·t²/2 during the ramp
    let mut m = Model::new(Vector3::zeros());
    m.track = TrackSpeed {
        initial: 20.0,
        acceleration: -0.5,
        ramp_start: 0.0,
        ramp_end: 2.0,
    };
    m.add_body(Body::free(
        "b",
        10.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    let mut sim = Simulator::new(m, settings(), 10.0).unwrap();
    sim.advance_to(3.0).unwrap();
    let x = channel(&sim, "b.x");
    let vx = channel(&sim, "b.vx");
    // at t = 1 s and after the ramp (t = 3 s: coasting at +1 m/s from x = 1 m at 2 s); the
    // step that lands on the ramp's end sees the acceleration of after the jump at its end
    // point (as for a driver's breakpoint): an error of a few µm/s, once
    assert!((x[10] - 0.25).abs() < 1e-9, "{}", x[10]);
    assert!((vx[30] - 1.0).abs() < 1e-5 && (x[30] - 2.0).abs() < 1e-5);
}

#[test]
fn a_wheelset_pushed_off_its_table_stops_the_run_saying_so() {
    // a table of ±1 mm and a wheelset released 0.5 mm off centre at 10 m/s, moving
    // sideways at 50 mm/s: it sways past the table's edge and the run stops with OutOfTable
    // naming the element and the range
    let mut m = wheelset_model(10.0, 0.5e-3, static_drop(), CreepLaw::Linear);
    m.wheelrails[0].table = table(1e-4, 1e-3);
    if let Motion::Free { velocity, .. } = &mut m.bodies[0].motion {
        velocity.y = 0.05;
    }
    let mut sim = Simulator::new(m, settings(), 100.0).unwrap();
    let e = sim.advance_to(5.0).unwrap_err();
    match &e.kind {
        SimErrorKind::OutOfTable { what } => {
            assert!(
                what.contains("'ws'") && what.contains("1.0000] mm"),
                "{what}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_spinning_rotor_on_springs_whirls_at_the_gyroscopic_frequencies() {
    // a rotor (Ix = Iz, spin inertia Iy) spinning at Ω about its axle y, held at two points of
    // the axle (0, ±b, 0) by springs k in x, y, z (nothing resists the spin): its tilt modes
    // whirl at Ix·ω² ∓ Iy·Ω·ω − 2kb² = 0, ω± = (±IyΩ + √(Iy²Ω² + 8·Ix·k·b²))/(2Ix), forward
    // and backward. The world-axis linearisation has them; the body-axis one turns with the
    // spin and does not
    let (m, ix, iy, k, b, omega) = (1500.0, 800.0, 120.0, 1e6, 1.0, 20.0);
    let mut model = Model::new(Vector3::zeros());
    let mut rotor = Body::free("rotor", m, Vector3::new(ix, iy, ix), Pose::identity());
    if let Motion::Free {
        angular_velocity, ..
    } = &mut rotor.motion
    {
        *angular_velocity = Vector3::new(0.0, omega, 0.0);
    }
    let r = model.add_body(rotor);
    let g = model.add_body(Body::fixed(
        "frame",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    for side in [1.0, -1.0] {
        let at = Pose::from_position(Vector3::new(0.0, side * b, 0.0));
        let stiffness =
            nalgebra::Matrix6::from_diagonal(&nalgebra::Vector6::new(k, k, k, 1e-9, 1e-9, 1e-9));
        model.add_spring(wedgerig_engine::Spring {
            name: format!("box{side}"),
            body_a: g,
            body_b: r,
            frame_a: at,
            frame_b: at,
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness,
        });
    }
    let mut sim = Simulator::new(model, settings(), 100.0).unwrap();
    sim.advance_to(0.3).unwrap();
    let whirl = |a: Vec<f64>| {
        let a = nalgebra::DMatrix::from_row_slice(12, 12, &a);
        let mut f: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|l| l.im.abs())
            .filter(|w| *w > 1.0)
            .collect();
        f.sort_by(|a, b| a.total_cmp(b));
        f.dedup_by(|a, b| (*a - *b).abs() < 1e-6 * *b);
        f
    };
    let disc = (iy * omega).powi(2) + 8.0 * ix * k * b * b;
    let backward = (-iy * omega + disc.sqrt()) / (2.0 * ix);
    let forward = (iy * omega + disc.sqrt()) / (2.0 * ix);
    let world = whirl(sim.linearize_world().0);
    let has = |f: &[f64], w: f64| f.iter().any(|x| (x / w - 1.0).abs() < 1e-5);
    assert!(
        has(&world, backward) && has(&world, forward),
        "{world:?} vs {backward}, {forward}"
    );
    // translations: √(2k/m), untouched by the spin
    assert!(has(&world, (2.0 * k / m).sqrt()), "{world:?}");
    let body = whirl(sim.linearize().0);
    assert!(!(has(&body, backward) && has(&body, forward)), "{body:?}");
}
