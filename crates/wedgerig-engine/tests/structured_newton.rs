//! the structured Newton matrix: the element-wise Jacobian against a dense difference
//! quotient, its cost against the colour count, and the block LU against the model's graph.

mod common;

use common::*;
use nalgebra::Vector3;
use wedgerig_engine::integrator::{BlockMatrix, OdeProblem};
use wedgerig_engine::mechanism::Mechanism;
use wedgerig_engine::{Body, Contact, Model, Pose, Spring};

/// A coupled chain: a driven base, three free blocks stacked on springs, each block also
/// touching the one below through a point–plane contact with friction (stuck), and a fourth
/// block hanging from the top one, all slightly moving and rotated so every term is active.
fn coupled_model() -> Model {
    let mut m = Model::new(Vector3::new(0.0, 0.0, -G));
    let base = m.add_body(Body::fixed(
        "base",
        1.0,
        Vector3::new(1.0, 1.0, 1.0),
        Pose::identity(),
    ));
    let mut below = base;
    let mut rng = 0.37f64;
    let mut next = || {
        rng = (rng * 3.7 + 0.11).fract();
        rng - 0.5
    };
    for i in 0..4 {
        let z = 0.3 * (i + 1) as f64;
        let mut b = Body::free(
            &format!("b{i}"),
            20.0 + 5.0 * i as f64,
            Vector3::new(0.5, 0.7, 0.9),
            Pose {
                position: Vector3::new(0.01 * next(), 0.01 * next(), z),
                rotation: nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(
                    0.02 * next(),
                    0.02 * next(),
                    0.02 * next(),
                )),
            },
        );
        if let wedgerig_engine::Motion::Free {
            velocity,
            angular_velocity,
            ..
        } = &mut b.motion
        {
            *velocity = Vector3::new(0.01 * next(), 0.01 * next(), 0.01 * next());
            *angular_velocity = Vector3::new(0.1 * next(), 0.1 * next(), 0.1 * next());
        }
        let id = m.add_body(b);
        m.add_spring(Spring {
            name: format!("s{i}"),
            body_a: below,
            body_b: id,
            frame_a: Pose::from_position(Vector3::new(0.0, 0.0, 0.15)),
            frame_b: Pose::from_position(Vector3::new(0.0, 0.0, -0.15)),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: wedgerig_engine::spring::eq5_stiffness(
                445e3, 445e3, 520e3, 11e3, 11e3, 4.5e3, 0.256,
            ),
        });
        // a corner of this block pressed into a plane on the body below
        m.add_contact(Contact {
            name: format!("c{i}"),
            point_body: id,
            point: Vector3::new(0.1, 0.05, -0.15),
            plane_body: below,
            plane_point: Vector3::new(0.0, 0.0, 0.15 + 2e-3),
            plane_normal: Vector3::z(),
            params: steel_contact(0.3, 0.25),
        });
        below = id;
    }
    m
}

fn dense_difference_jacobian(mech: &mut Mechanism, t: f64, y: &[f64], scale: &[f64]) -> Vec<f64> {
    let n = mech.dim();
    let nq = mech.n_quadratures();
    let (mut f0, mut f1, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; nq]);
    mech.rhs(t, y, &mut f0, &mut q);
    let mut d = vec![0.0; n * n];
    let mut yp = y.to_vec();
    for j in 0..n {
        let h = f64::EPSILON.sqrt() * y[j].abs().max(scale[j]);
        yp[j] = y[j] + h;
        let h = yp[j] - y[j];
        mech.rhs(t, &yp, &mut f1, &mut q);
        for i in 0..n {
            d[i * n + j] = (f1[i] - f0[i]) / h;
        }
        yp[j] = y[j];
    }
    d
}

#[test]
fn the_structured_jacobian_equals_the_dense_difference_quotient() {
    let mut mech = Mechanism::new(coupled_model());
    let y = mech.initial_state();
    let n = mech.dim();
    assert_eq!(n, 4 * 13);
    let scale = mech
        .tolerance_scale()
        .iter()
        .map(|s| s * 1e-8)
        .collect::<Vec<_>>();
    let dense = dense_difference_jacobian(&mut mech, 0.0, &y, &scale);
    let mut f0 = vec![0.0; n];
    let mut q = vec![0.0; mech.n_quadratures()];
    mech.rhs(0.0, &y, &mut f0, &mut q);
    // the contacts are closed and stick, so friction terms are in the Jacobian
    let closed = mech
        .contacts
        .iter()
        .filter(|c| c.mode == wedgerig_engine::contact::ContactMode::Stick)
        .count();
    assert!(closed >= 2, "{closed} contacts stick");
    let mut jac = BlockMatrix::new(&mech.sparsity());
    let evals = mech.structured_jacobian(0.0, &y, &f0, &scale, &mut jac);
    let structured = jac.to_dense();
    // entry by entry, relative to the size of the entry's row
    for i in 0..n {
        let row_max = (0..n)
            .map(|j| dense[i * n + j].abs())
            .fold(1e-300, f64::max);
        for j in 0..n {
            let (a, b) = (structured[i * n + j], dense[i * n + j]);
            assert!(
                (a - b).abs() <= 1e-6 * row_max,
                "J[{i},{j}] = {a} structured, {b} dense (row max {row_max})"
            );
        }
    }
    // every dense entry outside the pattern is exactly zero (the sparsity is right)
    let loc = jac.locate();
    for i in 0..n {
        for j in 0..n {
            if !jac.is_structural(loc[i].0, loc[j].0) {
                assert_eq!(dense[i * n + j], 0.0, "({i},{j}) outside the pattern");
            }
        }
    }
    // the cost is bounded by the 13 state slots of a body (twice, for the two sides of each
    // element), not by the 52 states
    assert!(evals <= 1 + 2 * 13, "{evals} f evaluations");
}

#[test]
fn the_jacobian_cost_does_not_grow_with_the_number_of_bodies() {
    // the same chain, 4 and then 16 blocks: still one structured round per state slot
    let mut costs = Vec::new();
    for blocks in [4usize, 16] {
        let mut m = coupled_model();
        // extend with further blocks on springs (no new kinds of element)
        for i in 4..blocks {
            let below = m.bodies.len() - 1;
            let id = m.add_body(Body::free(
                &format!("b{i}"),
                20.0,
                Vector3::new(0.5, 0.7, 0.9),
                Pose::from_position(Vector3::new(0.0, 0.0, 0.3 * (i + 1) as f64)),
            ));
            m.add_spring(Spring {
                name: format!("s{i}"),
                body_a: below,
                body_b: id,
                frame_a: Pose::from_position(Vector3::new(0.0, 0.0, 0.15)),
                frame_b: Pose::from_position(Vector3::new(0.0, 0.0, -0.15)),
                damping: nalgebra::Matrix6::zeros(),
                free_spin_b: false,
                stiffness: diagonal_stiffness([1e5, 1e5, 1e5, 1e3, 1e3, 1e3]),
            });
        }
        let mut mech = Mechanism::new(m);
        let y = mech.initial_state();
        let n = mech.dim();
        let (mut f0, mut q) = (vec![0.0; n], vec![0.0; mech.n_quadratures()]);
        mech.rhs(0.0, &y, &mut f0, &mut q);
        let scale = vec![1e-8; n];
        let mut jac = BlockMatrix::new(&mech.sparsity());
        costs.push(mech.structured_jacobian(0.0, &y, &f0, &scale, &mut jac));
    }
    assert!(costs[1] <= 27 && costs[0] <= 27, "{costs:?}");
}

#[test]
fn the_cpr_coloured_jacobian_agrees_and_needs_more_colours_on_a_chain() {
    use wedgerig_engine::integrator::sparse::{coloured_jacobian, cpr_colours};
    let mut mech = Mechanism::new(coupled_model());
    let y = mech.initial_state();
    let n = mech.dim();
    let scale = vec![1e-8; n];
    let (mut f0, mut q) = (vec![0.0; n], vec![0.0; mech.n_quadratures()]);
    mech.rhs(0.0, &y, &mut f0, &mut q);
    let mut structured = BlockMatrix::new(&mech.sparsity());
    mech.structured_jacobian(0.0, &y, &f0, &scale, &mut structured);
    let mut cpr = BlockMatrix::new(&mech.sparsity());
    let colours = cpr_colours(&cpr);
    let evals = coloured_jacobian(
        |yp, fp| mech.rhs(0.0, yp, fp, &mut q),
        &y,
        &f0,
        &scale,
        &colours,
        &mut cpr,
    );
    let (a, b) = (structured.to_dense(), cpr.to_dense());
    let big = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, z) in a.iter().zip(&b) {
        assert!((x - z).abs() <= 1e-6 * big, "{x} vs {z}");
    }
    // a chain of four: a body's columns touch the rows of its neighbours, so bodies two
    // apart share no row and can share colours — fewer than 52, more than 13
    assert!(evals > 13 && evals < 52, "{evals} colours");
}
