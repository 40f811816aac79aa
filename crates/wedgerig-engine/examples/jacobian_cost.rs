//! Cost of one Jacobian of a star of coupled bodies (N arms around a hub, each arm a body on
//! a spring with a point–plane contact to the hub): the element-wise structured differences
//! of the mechanism against Curtis–Powell–Reid coloured differences of the whole right-hand
//! side. Run: `cargo run --release -p wedgerig-engine --example jacobian_cost`.

use std::time::Instant;

use nalgebra::Vector3;
use wedgerig_engine::contact::{ContactParams, FrictionLaw};
use wedgerig_engine::integrator::sparse::{coloured_jacobian, cpr_colours};
use wedgerig_engine::integrator::{BlockMatrix, OdeProblem};
use wedgerig_engine::mechanism::Mechanism;
use wedgerig_engine::spring::eq5_stiffness;
use wedgerig_engine::{Body, Contact, Model, Pose, Spring};

fn star(arms: usize) -> Model {
    let mut m = Model::new(Vector3::new(0.0, 0.0, -9.81));
    let ground = m.add_body(Body::fixed(
        "ground",
        1.0,
        Vector3::repeat(1.0),
        Pose::identity(),
    ));
    let hub = m.add_body(Body::free(
        "hub",
        600.0,
        Vector3::new(300.0, 10.0, 300.0),
        Pose::from_position(Vector3::new(0.0, 0.0, 0.7)),
    ));
    let k = eq5_stiffness(445e3, 445e3, 520e3, 11e3, 11e3, 4.5e3, 0.256);
    m.add_spring(Spring {
        name: "hub_spring".into(),
        body_a: ground,
        body_b: hub,
        frame_a: Pose::from_position(Vector3::new(0.0, 0.0, 0.45)),
        frame_b: Pose::from_position(Vector3::new(0.0, 0.0, -0.25)),
        damping: nalgebra::Matrix6::zeros(),
        free_spin_b: false,
        stiffness: k,
    });
    let params = ContactParams {
        stiffness: 58e6,
        damping: 6.98e3,
        mu_static: 0.3,
        mu_sliding: 0.25,
        stribeck_velocity: 1e-3,
        stribeck_exponent: 1.0,
        tangential_stiffness: 58e6,
        tangential_damping: 6.98e3,
        law: FrictionLaw::StickSpring,
    };
    for a in 0..arms {
        let x = a as f64 * 0.3;
        let arm = m.add_body(Body::free(
            &format!("arm{a}"),
            21.6,
            Vector3::new(0.08, 0.1, 0.1),
            Pose::from_position(Vector3::new(x, 0.5, 0.55)),
        ));
        m.add_spring(Spring {
            name: format!("s{a}"),
            body_a: ground,
            body_b: arm,
            frame_a: Pose::from_position(Vector3::new(x, 0.5, 0.4)),
            frame_b: Pose::from_position(Vector3::new(0.0, 0.0, -0.15)),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: k,
        });
        for (i, dx) in [-0.05, 0.05].iter().enumerate() {
            m.add_contact(Contact {
                name: format!("c{a}.{i}"),
                point_body: arm,
                point: Vector3::new(*dx, 0.0, 0.05),
                plane_body: hub,
                plane_point: Vector3::new(x, 0.5, -0.1 - 1e-5),
                plane_normal: -Vector3::z(),
                params,
            });
        }
    }
    m
}

fn main() {
    println!("| arms | states | CPR colours | CPR (µs) | element-wise rounds | element-wise (µs) | ratio |");
    println!("|---|---|---|---|---|---|---|");
    for arms in [1usize, 2, 4, 8, 16, 32] {
        let mut mech = Mechanism::new(star(arms));
        let y = mech.initial_state();
        let n = mech.dim();
        let scale = mech.tolerance_scale();
        let (mut f0, mut q) = (vec![0.0; n], vec![0.0; 2]);
        mech.rhs(0.0, &y, &mut f0, &mut q);
        let mut jac = BlockMatrix::new(&mech.sparsity());
        let colours = cpr_colours(&jac);
        let reps = 200;
        let t = Instant::now();
        let mut n_colours = 0;
        for _ in 0..reps {
            n_colours = coloured_jacobian(
                |yp, fp| mech.rhs(0.0, yp, fp, &mut q),
                &y,
                &f0,
                &scale,
                &colours,
                &mut jac,
            );
        }
        let cpr = t.elapsed().as_secs_f64() / reps as f64;
        let t = Instant::now();
        for _ in 0..reps {
            mech.structured_jacobian(0.0, &y, &f0, &scale, &mut jac);
        }
        let elem = t.elapsed().as_secs_f64() / reps as f64;
        println!(
            "| {arms} | {n} | {n_colours} | {:.1} | 13 | {:.1} | {:.1}× |",
            cpr * 1e6,
            elem * 1e6,
            cpr / elem
        );
    }
}
