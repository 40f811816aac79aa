//! rigid body and spring reference problems with known solutions.

mod common;
use common::*;
use nalgebra::{Vector3, Vector6};
use wedgerig_engine::spring::eq5_stiffness;
use wedgerig_engine::{Body, Driver, Model, Pose, Simulator, SolverSettings, Spring};

#[test]
fn free_tumbling_body_conserves_energy_and_angular_momentum() {
    // no gravity, asymmetric body spinning near its stable major axis with a wobble
    let mut m = Model::new(Vector3::zeros());
    let inertia = Vector3::new(2.0, 3.0, 5.0);
    let mut b = Body::free("b", 7.0, inertia, Pose::identity());
    let w0 = Vector3::new(0.3, 1.0, 4.0);
    if let wedgerig_engine::Motion::Free {
        angular_velocity, ..
    } = &mut b.motion
    {
        *angular_velocity = w0;
    }
    m.add_body(b);
    let settings = SolverSettings {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 1e-2,
        ..SolverSettings::default()
    };
    let mut sim = Simulator::new(m, settings, 50.0).unwrap();
    sim.advance_to(10.0).unwrap();
    let ke = channel(&sim, "energy.kinetic");
    let e0 = 0.5 * (inertia.component_mul(&w0)).dot(&w0);
    assert!((ke[0] - e0).abs() < 1e-12);
    // angular momentum in world axes: R·(I ω_body), with ω_world given: L = R I Rᵀ ω
    let y = sim.state();
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        y[3], y[4], y[5], y[6],
    ));
    let wb = Vector3::new(y[10], y[11], y[12]);
    let l_end = q * inertia.component_mul(&wb);
    let l0 = inertia.component_mul(&w0);
    let drift_e = (ke.last().unwrap() - e0).abs() / e0;
    let drift_l = (l_end - l0).norm() / l0.norm();
    assert!(drift_e < 1e-5, "energy drift {drift_e}");
    assert!(drift_l < 1e-5, "angular momentum drift {drift_l}");
    // the body did tumble: orientation far from the start
    let r_end = Vector3::new(
        *channel(&sim, "b.rx").last().unwrap(),
        *channel(&sim, "b.ry").last().unwrap(),
        *channel(&sim, "b.rz").last().unwrap(),
    );
    assert!(r_end.norm() > 0.5);
}

/// mass on an eq. 5 spring hanging from ground, gravity off, released from a vertical offset
fn mass_on_spring(offset: f64) -> Model {
    let mut m = Model::new(Vector3::zeros());
    let g = m.add_body(Body::fixed(
        "ground",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    let b = m.add_body(Body::free(
        "mass",
        100.0,
        Vector3::new(2.0, 2.0, 2.0),
        Pose::from_position(Vector3::new(0.0, 0.0, offset)),
    ));
    m.add_spring(Spring {
        name: "s".into(),
        body_a: g,
        body_b: b,
        frame_a: Pose::identity(),
        frame_b: Pose::identity(),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: eq5_stiffness(445e3, 445e3, 520e3, 11e3, 11e3, 4.5e3, 0.256),
    });
    m
}

#[test]
fn mass_on_coil_spring_oscillates_at_sqrt_kzz_over_m() {
    let mut sim = Simulator::new(
        mass_on_spring(0.001),
        SolverSettings {
            rtol: 1e-7,
            atol: 1e-11,
            ..SolverSettings::default()
        },
        20000.0,
    )
    .unwrap();
    sim.advance_to(1.0).unwrap();
    let t = sim.sample_times().to_vec();
    let z = channel(&sim, "mass.z");
    // upward zero crossings, linearly interpolated
    let mut cross = Vec::new();
    for i in 1..z.len() {
        if z[i - 1] < 0.0 && z[i] >= 0.0 {
            cross.push(t[i - 1] + (t[i] - t[i - 1]) * (-z[i - 1]) / (z[i] - z[i - 1]));
        }
    }
    let f = (cross.len() - 1) as f64 / (cross.last().unwrap() - cross[0]);
    let expected = (520e3f64 / 100.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (f - expected).abs() < 1e-4 * expected,
        "f = {f}, expected {expected}"
    );
    // no rocking is excited by a pure vertical offset
    assert!(channel(&sim, "mass.x").iter().all(|x| x.abs() < 1e-12));
}

#[test]
fn trbdf2_converges_at_second_order_and_counts_its_steps() {
    // fixed steps: error control switched off by a huge tolerance, h = max_step
    let exact = |t: f64| 0.001 * ((520e3f64 / 100.0).sqrt() * t).cos();
    let mut errs = Vec::new();
    let hs = [4e-4, 2e-4, 1e-4, 5e-5];
    for &h in &hs {
        let settings = SolverSettings {
            rtol: 1e6,
            atol: 1e6,
            max_step: h,
            initial_step: h,
            ..SolverSettings::default()
        };
        let mut sim = Simulator::new(mass_on_spring(0.001), settings, 10.0).unwrap();
        sim.advance_to(0.2).unwrap();
        let z = sim.state()[2];
        errs.push((z - exact(0.2)).abs());
        let st = sim.stats();
        // pinned statistics: exactly 0.2/h steps, none rejected, one Jacobian (linear problem)
        assert_eq!(st.steps, (0.2 / h).round() as u64, "steps at h = {h}");
        assert_eq!(st.rejected_steps, 0);
        assert_eq!(st.newton_failures, 0);
        assert_eq!(st.jacobian_evaluations, 1);
    }
    // least-squares slope of log(error) against log(h)
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>();
    assert!((slope - 2.0).abs() < 0.1, "order {slope}, errors {errs:?}");
}

#[test]
fn block_pushed_through_a_spring_traces_the_coulomb_loop() {
    // a driven pusher moves x = A sin(2π f t); a spring k joins it to a block resting on
    // ground with μ0 = μ∞ = μ. Quasi-static: the spring force sticks between ±μN over a
    // driver travel of 2μN/k, then slides at ±μN: the loop area is 4·μN·(A − μN/k).
    let mu = 0.3;
    let (m, block) = block_on_ramp(0.0, steel_contact(mu, mu));
    let mut m = m;
    let a = 0.01;
    let k = 1e5;
    let mut drv = Driver::hold(Pose::from_position(Vector3::new(0.0, 0.0, 0.05)));
    drv.amplitude = Vector6::new(a, 0.0, 0.0, 0.0, 0.0, 0.0);
    drv.frequency_hz = 0.5;
    let pusher = m.add_body(Body::driven(
        "pusher",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        drv,
    ));
    m.add_spring(Spring {
        name: "s".into(),
        body_a: pusher,
        body_b: block,
        frame_a: Pose::identity(),
        frame_b: Pose::identity(),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: diagonal_stiffness([k, k, 1.0, 1.0, 1.0, 1.0]),
    });
    let settings = SolverSettings {
        rtol: 1e-5,
        atol: 1e-9,
        ..SolverSettings::default()
    };
    let mut sim = Simulator::new(m, settings, 100.0).unwrap();
    sim.advance_to(2.0).unwrap();
    let w1 = sim.work()[0];
    sim.advance_to(4.0).unwrap();
    let w2 = sim.work()[0];
    let n = 10.0 * G;
    let expected = 4.0 * mu * n * (a - mu * n / k);
    let per_cycle = w2 - w1;
    assert!(
        (per_cycle - expected).abs() < 0.01 * expected,
        "loop area {per_cycle} J, expected {expected} J"
    );
}

#[test]
fn a_run_that_cannot_go_on_says_when_and_keeps_its_output() {
    // min_step = max_step forbids any step reduction: the stiff impact at contact must fail
    let (m, _) = block_on_ramp(0.3, steel_contact(0.3, 0.25));
    let settings = SolverSettings {
        rtol: 1e-9,
        atol: 1e-14,
        max_step: 1e-3,
        min_step: 1e-3,
        initial_step: 1e-3,
        ..SolverSettings::default()
    };
    let mut sim = Simulator::new(m, settings, 1000.0).unwrap();
    let err = sim.advance_to(1.0).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("simulation stopped at t ="), "{msg}");
    assert!(msg.contains("minimum"), "{msg}");
    assert!(err.time < 1.0);
    // samples up to the failure are there, and the same error comes back
    assert!(!sim.sample_times().is_empty());
    assert!(*sim.sample_times().last().unwrap() <= err.time + 1e-12);
    assert_eq!(sim.advance_to(1.0).unwrap_err(), err);
}

#[test]
fn bad_models_are_refused_before_any_work() {
    let mut m = mass_on_spring(0.0);
    m.bodies[1].mass = -1.0;
    let e = Simulator::new(m, SolverSettings::default(), 100.0)
        .err()
        .unwrap();
    assert!(e.to_string().contains("mass -1 kg must be > 0"), "{e}");
    let mut m = mass_on_spring(0.0);
    m.springs[0].stiffness = eq5_stiffness(445e3, 445e3, 520e3, 11e3, 1e3, 4.5e3, 0.256);
    let e = Simulator::new(m, SolverSettings::default(), 100.0)
        .err()
        .unwrap();
    assert!(e.to_string().contains("not positive definite"), "{e}");
    // a spring named as a body: both would own the channel "mass.fx"
    let mut m = mass_on_spring(0.0);
    m.springs[0].name = "mass".into();
    let e = Simulator::new(m, SolverSettings::default(), 100.0)
        .err()
        .unwrap();
    assert!(
        e.to_string()
            .contains("output channel 'mass.fx' is named twice"),
        "{e}"
    );
}

#[test]
fn a_run_cut_into_wall_clock_slices_gives_the_same_result_bit_for_bit() {
    let settings = SolverSettings {
        rtol: 1e-6,
        atol: 1e-10,
        ..SolverSettings::default()
    };
    let mut whole = Simulator::new(mass_on_spring(0.001), settings, 100.0).unwrap();
    whole.advance_to(0.5).unwrap();
    let mut sliced = Simulator::new(mass_on_spring(0.001), settings, 100.0).unwrap();
    // a deadline already passed: no step taken, not reached
    let past = std::time::Instant::now();
    assert!(!sliced.advance_until(0.5, Some(past)).unwrap());
    assert_eq!(sliced.time(), 0.0);
    // then slices of a few microseconds of wall time each
    let mut calls = 0;
    while !sliced
        .advance_for(0.5, std::time::Duration::from_micros(50))
        .unwrap()
    {
        calls += 1;
    }
    assert!(calls > 1, "the run should have needed several slices");
    assert_eq!(sliced.state(), whole.state());
    assert_eq!(sliced.samples(), whole.samples());
    assert_eq!(sliced.stats(), whole.stats());
}

#[test]
fn the_stall_guard_stops_a_run_stuck_at_the_minimum_step_and_names_the_body() {
    // min_step = max_step = 1 µs: every step is "at the minimum"
    let settings = SolverSettings {
        max_step: 1e-6,
        min_step: 1e-6,
        initial_step: 1e-6,
        stall_steps: 300,
        ..SolverSettings::default()
    };
    let mut sim = Simulator::new(mass_on_spring(0.001), settings, 1e4).unwrap();
    let err = sim.advance_to(1.0).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err.kind, wedgerig_engine::SimErrorKind::Stalled { .. }),
        "{msg}"
    );
    assert!(msg.contains("300 consecutive steps"), "{msg}");
    assert!(msg.contains("body 'mass'"), "{msg}");
    // it stopped after exactly 300 steps of 1 µs, and kept its output
    assert!((err.time - 300e-6).abs() < 1e-12, "{}", err.time);
    assert_eq!(sim.stats().steps, 300);
    assert!(*sim.sample_times().last().unwrap() <= err.time + 1e-12);
}

#[test]
fn the_stall_guard_stops_a_run_slower_than_its_floor_within_one_window() {
    // a floor no run can meet (1e9 simulated s per wall s) over 50 ms windows
    let settings = SolverSettings {
        stall_min_rate: 1e9,
        stall_window: 0.05,
        max_step: 1e-5,
        ..SolverSettings::default()
    };
    let (m, _) = block_on_ramp(0.1, steel_contact(0.3, 0.25));
    let mut sim = Simulator::new(m, settings, 1000.0).unwrap();
    let wall = std::time::Instant::now();
    let err = sim.advance_to(100.0).unwrap_err();
    assert!(wall.elapsed().as_secs_f64() < 1.0);
    let msg = err.to_string();
    assert!(msg.contains("below the floor of 1.0e9 s/s"), "{msg}");
    // the block is the only free body; its most loaded contact is one of its corners
    assert!(msg.contains("body 'block', contact 'c"), "{msg}");
    assert!(err.time > 0.0 && err.time < 100.0);
}

#[test]
fn the_linearised_mass_on_a_coil_spring_is_its_stiffness_over_its_inertia() {
    // at rest at the spring's unstressed pose: ż = A·z with A = [[0, I], [−M⁻¹K, 0]] in the
    // minimal coordinates (x, y, z, φx, φy, φz, vx, …, ωz)
    let k = eq5_stiffness(445e3, 445e3, 520e3, 11e3, 11e3, 4.5e3, 0.256);
    let mut sim = Simulator::new(mass_on_spring(0.0), SolverSettings::default(), 10.0).unwrap();
    let (a, names) = sim.linearize();
    assert_eq!(names.len(), 12);
    assert_eq!(names[2], "mass.z");
    assert_eq!(names[11], "mass.wz");
    let inertia = [100.0, 100.0, 100.0, 2.0, 2.0, 2.0];
    for i in 0..6 {
        for j in 0..12 {
            let (top, bottom) = (a[i * 12 + j], a[(6 + i) * 12 + j]);
            // kinematic rows: the velocities
            let want_top = if j == 6 + i { 1.0 } else { 0.0 };
            assert!((top - want_top).abs() < 1e-6, "A[{i},{j}] = {top}");
            // dynamic rows: −K/m, the eq. 5 couplings included
            let want_bottom = if j < 6 { -k[(i, j)] / inertia[i] } else { 0.0 };
            let tol = 1e-6 * (k[(i, i)] / inertia[i]);
            assert!(
                (bottom - want_bottom).abs() < tol,
                "A[{},{j}] = {bottom}, want {want_bottom}",
                6 + i
            );
        }
    }
}

#[test]
fn the_linearisation_maps_rotations_right_at_any_orientation() {
    // a body of isotropic inertia on an isotropic spring whose seat carries the body's own
    // (arbitrary) orientation q0, so it is unstressed there: in minimal coordinates
    // φ̇ = ω and ω̇ = −(k_r/I)·φ, v̇ = −(k/m)·x, whatever q0 is. A wrong quaternion map
    // (δq = ½ q0⊗(0, δφ), δφ = 4·Gᵀ·δq) breaks these entries away from the identity.
    let q0 = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.5, 0.7));
    let (k, kr, m, i) = (2e5, 3e3, 50.0, 1.5);
    let mut model = Model::new(Vector3::zeros());
    let g = model.add_body(Body::fixed(
        "ground",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    let pos = Vector3::new(0.1, -0.2, 0.4);
    let b = model.add_body(Body::free(
        "mass",
        m,
        Vector3::repeat(i),
        Pose {
            position: pos,
            rotation: q0,
        },
    ));
    model.add_spring(Spring {
        name: "s".into(),
        body_a: g,
        body_b: b,
        frame_a: Pose {
            position: pos,
            rotation: q0,
        },
        frame_b: Pose::identity(),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: diagonal_stiffness([k, k, k, kr, kr, kr]),
    });
    let mut sim = Simulator::new(model, SolverSettings::default(), 10.0).unwrap();
    let (a, _) = sim.linearize();
    for r in 0..12 {
        for c in 0..12 {
            let want = match (r, c) {
                (0..=5, _) if c == r + 6 => 1.0,
                (6..=8, _) if c == r - 6 => -k / m,
                (9..=11, _) if c == r - 6 => -kr / i,
                _ => 0.0,
            };
            let scale = if r >= 9 {
                kr / i
            } else if r >= 6 {
                k / m
            } else {
                1.0
            };
            assert!(
                (a[r * 12 + c] - want).abs() < 1e-6 * scale,
                "A[{r},{c}] = {}, want {want}",
                a[r * 12 + c]
            );
        }
    }
}

#[test]
fn mass_on_a_spring_follows_a_base_prescribed_step_by_step() {
    // base (driven) accelerates uniformly, x_b = ½·a·t², handed to the simulator one 1 ms
    // interval at a time as a Hermite path from its pose and velocity at both ends (as an FMU
    // host does); a mass on a spring k to it, at rest at t = 0. With u = x − x_b:
    // ü = −ω²·u − a, so u(t) = (a/ω²)(cos ωt − 1), and the work done by the base equals the
    // mass's kinetic plus the spring's elastic energy.
    use wedgerig_engine::driver::{HermitePath, PathPoint};
    let (mass, k, a): (f64, f64, f64) = (2.0, 800.0, 3.0);
    let w: f64 = (k / mass).sqrt();
    let mut m = Model::new(Vector3::zeros());
    let base = m.add_body(Body::driven(
        "base",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Driver::hold(Pose::identity()),
    ));
    let body = m.add_body(Body::free(
        "mass",
        mass,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    m.add_spring(Spring {
        name: "k".into(),
        body_a: base,
        body_b: body,
        frame_a: Pose::identity(),
        frame_b: Pose::identity(),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: diagonal_stiffness([k, k, k, 10.0, 10.0, 10.0]),
    });
    let point = |t: f64| PathPoint {
        time: t,
        pose: Pose::from_position(Vector3::new(0.5 * a * t * t, 0.0, 0.0)),
        velocity: Vector3::new(a * t, 0.0, 0.0),
        angular_velocity: Vector3::zeros(),
    };
    let mut sim = Simulator::new(m, tight(), 10.0).unwrap();
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for n in 0..500 {
        let (t0, t1) = (n as f64 * h, (n + 1) as f64 * h);
        let path = HermitePath {
            start: point(t0),
            end: point(t1),
        };
        sim.set_driver_path(base, path).unwrap();
        sim.advance_to(t1).unwrap();
        let x = sim.state()[0];
        let u_exact = a / (w * w) * ((w * t1).cos() - 1.0);
        worst = worst.max((x - 0.5 * a * t1 * t1 - u_exact).abs());
    }
    // amplitude a/ω² = 7.5 mm; the integrator's own error at these tolerances is 2.4e-7 m
    // (measured: the same with one path over the whole 0.5 s), the 500 restarts add none
    assert!(worst < 1e-6, "largest error {worst} m");
    let y = sim.state();
    let u = y[0] - 0.5 * a * 0.25;
    let energy = 0.5 * mass * y[7] * y[7] + 0.5 * k * u * u;
    let work = sim.work()[0];
    assert!((work - energy).abs() < 1e-5 * energy, "{work} vs {energy}");
    // a free body cannot be prescribed
    assert!(sim
        .set_driver_path(
            body,
            HermitePath {
                start: point(0.5),
                end: point(0.6),
            }
        )
        .is_err());
}

#[test]
fn a_damped_spring_decays_at_its_damping_ratio_and_its_dissipation_closes_the_energy() {
    // the mass on the coil spring with a vertical damper c = 2ζ√(k·m), ζ = 0.05: successive
    // upward peaks fall by exp(−2πζ/√(1 − ζ²)), and kinetic + elastic + dissipated energy
    // stays the release's ½·k·z0²
    let (k, mass, zeta, z0): (f64, f64, f64, f64) = (520e3, 100.0, 0.05, 1e-3);
    let mut model = mass_on_spring(z0);
    let mut c = nalgebra::Matrix6::zeros();
    c[(2, 2)] = 2.0 * zeta * (k * mass).sqrt();
    model.springs[0].damping = c;
    let mut sim = Simulator::new(
        model,
        SolverSettings {
            rtol: 1e-8,
            atol: 1e-12,
            ..SolverSettings::default()
        },
        20000.0,
    )
    .unwrap();
    sim.advance_to(0.6).unwrap();
    let z = channel(&sim, "mass.z");
    let peaks: Vec<f64> = (1..z.len() - 1)
        .filter(|&i| z[i] > z[i - 1] && z[i] >= z[i + 1] && z[i] > 0.0)
        .map(|i| z[i])
        .collect();
    assert!(peaks.len() >= 5, "{peaks:?}");
    let want = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    for w in peaks.windows(2).take(4) {
        let ratio = w[1] / w[0];
        assert!((ratio - want).abs() < 2e-3 * want, "{ratio} vs {want}");
    }
    let e0 = 0.5 * k * z0 * z0;
    let kin = channel(&sim, "energy.kinetic");
    let el = channel(&sim, "energy.spring");
    let diss = channel(&sim, "work.dissipated");
    for i in (0..kin.len()).step_by(97) {
        let total = kin[i] + el[i] + diss[i];
        assert!(
            (total - e0).abs() < 1e-4 * e0,
            "sample {i}: {total} vs {e0}"
        );
    }
    assert!(diss[diss.len() - 1] > 0.9 * e0);
}

#[test]
fn a_damping_matrix_that_is_not_positive_semi_definite_is_refused() {
    let mut model = mass_on_spring(0.0);
    let mut c = nalgebra::Matrix6::zeros();
    c[(1, 1)] = -1.0;
    model.springs[0].damping = c;
    let err = Simulator::new(model, SolverSettings::default(), 100.0)
        .err()
        .unwrap();
    let text = err.to_string();
    assert!(
        text.contains("damping matrix is not positive semi-definite"),
        "{text}"
    );
}
