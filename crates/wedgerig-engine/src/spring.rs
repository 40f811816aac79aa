//! coil-spring element: the 6×6 linear stiffness of paper eq. 5 between two body frames, with
//! an optional 6×6 linear damping (a bushing; zero for the paper's coil springs).

use nalgebra::{Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};

use crate::body::BodyKinematics;
use crate::math::{rotation_vector, Pose};

/// A linear 6-DoF spring between a frame on body A (the seat) and a frame on body B (the top).
///
/// The deformation d = (x, y, z, θ, β, ψ) is the displacement (m) and rotation vector (rad) of
/// B's frame relative to A's frame, in A-frame axes; it is zero when the two frames coincide
/// (the spring is unstressed then). The spring pushes back with the generalised force
/// −K·d on B's frame (force at B's frame origin, moment about it) and the opposite on A,
/// applied at the same world point, so momentum is conserved exactly.
///
/// With a damping matrix C the generalised force is −K·d − C·ḋ, ḋ the velocity of B's frame
/// relative to A's rigid motion at the same point (and the relative angular velocity), in
/// A-frame axes; it dissipates ḋᵀ·C·ḋ ≥ 0 (W).
///
/// Caveat: linear in d, as eq. 5 is; for rotations beyond a few degrees the moment is no longer
/// the exact gradient of ½dᵀKd, so the spring is only energy-consistent for small rotations
/// (mrad in the rig).
#[derive(Clone, Debug)]
pub struct Spring {
    /// name used in output channels and errors
    pub name: String,
    /// body index of the seat side
    pub body_a: usize,
    /// body index of the top side
    pub body_b: usize,
    /// seat frame in A's body coordinates
    pub frame_a: Pose,
    /// top frame in B's body coordinates
    pub frame_b: Pose,
    /// 6×6 stiffness, order (x, y, z, θ, β, ψ): N/m, N/rad, N·m/rad; symmetric positive definite
    pub stiffness: Matrix6<f64>,
    /// 6×6 damping, same order: N·s/m, N·s/rad, N·m·s/rad; symmetric positive semi-definite
    /// (zeros: a pure spring)
    pub damping: Matrix6<f64>,
    /// B spins in a bearing about its own body y axis (a wheelset's axle): B's frame then
    /// rides on the bearing housing, B's pose without that spin (the swing part of its
    /// orientation: yaw and roll of the axle kept, the spin angle taken out), its angular
    /// velocity less the spin, and the moment about the axle is not transmitted (to either
    /// body: the bearing turns freely). Caveat: give K no stiffness about the axle (the seat's
    /// pitch, slack): the dropped axle moment is otherwise work the energy ½dᵀKd does not
    /// see. A spring that spins with its wheelset (false) would wind up with the spin.
    pub free_spin_b: bool,
}

/// Forces of a spring at one instant.
#[derive(Clone, Copy, Debug)]
pub struct SpringForces {
    /// world position of B's frame origin, where both forces act (m)
    pub point: Vector3<f64>,
    /// force on B (N, world); A gets the negative
    pub force_on_b: Vector3<f64>,
    /// moment on B about `point` (N·m, world); A gets the negative
    pub moment_on_b: Vector3<f64>,
    /// elastic energy ½dᵀKd (J)
    pub energy: f64,
    /// deformation d in A-frame axes
    pub deformation: Vector6<f64>,
    /// power dissipated by the damping, ḋᵀ·C·ḋ (W)
    pub dissipation: f64,
}

/// The stiffness matrix of paper eq. 5 for a coil spring of height H (m), order
/// (x, y, z, θ, β, ψ), for z-up axes with the deformation measured at the spring top:
/// K[x,β] = K[β,x] = −kxx·H/2 and K[y,θ] = K[θ,y] = +kyy·H/2.
///
/// Two departures from the print: the paper swaps kxx and kyy in rows 4–5 (asymmetric unless
/// kxx = kyy, as in Table 1), and its coupling signs belong to its z-down axes. In z up, a coil
/// sheared +x with its top held level pushes the top with a +y moment (left free, the top
/// tilts towards +x like a cantilever's tip), which needs K[β,x] < 0.
pub fn eq5_stiffness(
    kxx: f64,
    kyy: f64,
    kzz: f64,
    ktheta: f64,
    kbeta: f64,
    kpsi: f64,
    height: f64,
) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    k[(0, 0)] = kxx;
    k[(1, 1)] = kyy;
    k[(2, 2)] = kzz;
    k[(3, 3)] = ktheta;
    k[(4, 4)] = kbeta;
    k[(5, 5)] = kpsi;
    k[(0, 4)] = -kxx * height / 2.0;
    k[(4, 0)] = -kxx * height / 2.0;
    k[(1, 3)] = kyy * height / 2.0;
    k[(3, 1)] = kyy * height / 2.0;
    k
}

/// Why `k` is not a valid stiffness (not finite, not symmetric, or not positive definite), or
/// None if it is one.
pub fn stiffness_problem(k: &Matrix6<f64>) -> Option<String> {
    if k.iter().any(|v| !v.is_finite()) {
        return Some("has non-finite entries".into());
    }
    let scale = k.amax().max(1e-300);
    if (k - k.transpose()).amax() > 1e-12 * scale {
        return Some("is not symmetric".into());
    }
    if k.cholesky().is_none() {
        // find the leading minor that fails, to say why
        for n in 1..=6 {
            let m = k.view((0, 0), (n, n)).into_owned();
            if m.determinant() <= 0.0 {
                return Some(format!(
                    "is not positive definite (leading {n}×{n} minor has determinant {:.4e} ≤ 0)",
                    m.determinant()
                ));
            }
        }
        return Some("is not positive definite".into());
    }
    None
}

/// Why `c` is not a valid damping (not finite, not symmetric, or not positive semi-definite),
/// or None if it is one.
pub fn damping_problem(c: &Matrix6<f64>) -> Option<String> {
    if c.iter().any(|v| !v.is_finite()) {
        return Some("has non-finite entries".into());
    }
    let scale = c.amax().max(1e-300);
    if (c - c.transpose()).amax() > 1e-12 * scale {
        return Some("is not symmetric".into());
    }
    let least = c.symmetric_eigenvalues().min();
    if least < -1e-12 * scale {
        return Some(format!(
            "is not positive semi-definite (least eigenvalue {least:.4e} < 0)"
        ));
    }
    None
}

/// The orientation `q` without its twist about the body's own y axis (swing–twist
/// decomposition q = swing·twist, twist about body y, swing about an axis ⊥ y): the pose of a
/// bearing housing on a spinning axle. Identity for a pure spin; the axle's direction
/// (q·ŷ = swing·ŷ) is kept.
pub fn without_spin(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let (w, y) = (q.w, q.j);
    let n = (w * w + y * y).sqrt();
    if n < 1e-12 {
        // the axle turned upside down: no unique twist (never for a wheelset on its rails)
        return *q;
    }
    let twist = UnitQuaternion::new_unchecked(Quaternion::new(w / n, 0.0, y / n, 0.0));
    q * twist.inverse()
}

impl Spring {
    /// Forces for the kinematics of body A (`ka`) and body B (`kb`).
    pub fn forces(&self, ka: &BodyKinematics, kb: &BodyKinematics) -> SpringForces {
        // world frames of seat and top (a top on a bearing: on B's pose without its spin)
        let fa = ka.pose.compose(&self.frame_a);
        let (fb, omega_b, axle) = if self.free_spin_b {
            let housing = Pose {
                position: kb.pose.position,
                rotation: without_spin(&kb.pose.rotation),
            };
            let axle = housing.rotation * Vector3::y();
            let omega = kb.angular_velocity - axle * axle.dot(&kb.angular_velocity);
            (housing.compose(&self.frame_b), omega, Some(axle))
        } else {
            (kb.pose.compose(&self.frame_b), kb.angular_velocity, None)
        };
        // deformation in seat axes
        let dt = fa.rotation.inverse() * (fb.position - fa.position);
        let dr = rotation_vector(&(fa.rotation.inverse() * fb.rotation));
        let d = Vector6::new(dt.x, dt.y, dt.z, dr.x, dr.y, dr.z);
        // generalised restoring force (elastic, then damping at the deformation rate), back to
        // world axes
        let mut g = self.stiffness * d;
        let mut dissipation = 0.0;
        if self.damping.iter().any(|c| *c != 0.0) {
            let rt = fa.rotation.inverse();
            let vb = kb.velocity + omega_b.cross(&(fb.position - kb.pose.position));
            let dv = rt * (vb - ka.point_velocity(&fb.position));
            let dw = rt * (omega_b - ka.angular_velocity);
            let rate = Vector6::new(dv.x, dv.y, dv.z, dw.x, dw.y, dw.z);
            let gd = self.damping * rate;
            dissipation = rate.dot(&gd);
            g += gd;
        }
        let force_on_b = -(fa.rotation * Vector3::new(g[0], g[1], g[2]));
        let mut moment_on_b = -(fa.rotation * Vector3::new(g[3], g[4], g[5]));
        // the bearing carries no moment about its axle
        if let Some(a) = axle {
            moment_on_b -= a * a.dot(&moment_on_b);
        }
        SpringForces {
            point: fb.position,
            force_on_b,
            moment_on_b,
            energy: 0.5 * d.dot(&(self.stiffness * d)),
            deformation: d,
            dissipation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wedge_k() -> Matrix6<f64> {
        eq5_stiffness(445e3, 445e3, 520e3, 11e3, 11e3, 4.5e3, 0.256)
    }

    #[test]
    fn eq5_matrix_is_reproduced_and_spd() {
        let k = wedge_k();
        assert_eq!(k[(0, 4)], -445e3 * 0.128);
        assert_eq!(k[(1, 3)], 445e3 * 0.128);
        assert_eq!(k[(2, 2)], 520e3);
        assert!(stiffness_problem(&k).is_none());
    }

    #[test]
    fn non_pd_is_refused_with_reason() {
        // k_beta below kxx·H²/4 makes the x-β block indefinite
        let k = eq5_stiffness(445e3, 445e3, 520e3, 11e3, 5e3, 4.5e3, 0.256);
        let why = stiffness_problem(&k).unwrap();
        assert!(why.contains("positive definite"), "{why}");
    }

    #[test]
    fn vertical_deflection_gives_kzz_force() {
        let s = Spring {
            name: "s".into(),
            body_a: 0,
            body_b: 1,
            frame_a: Pose::identity(),
            frame_b: Pose::identity(),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: wedge_k(),
        };
        let ka = BodyKinematics::at_rest(Pose::identity());
        let kb = BodyKinematics::at_rest(Pose::from_position(Vector3::new(0.0, 0.0, -0.01)));
        let f = s.forces(&ka, &kb);
        assert!((f.force_on_b.z - 5200.0).abs() < 1e-9);
        assert!((f.energy - 0.5 * 520e3 * 1e-4).abs() < 1e-9);
        // shear +x with the top held level: restoring force −kxx·x, and the top plate is
        // pushed with +kxx·H/2·x about y, the way a cantilever's tip wants to tilt
        let kb = BodyKinematics::at_rest(Pose::from_position(Vector3::new(0.002, 0.0, 0.0)));
        let f = s.forces(&ka, &kb);
        assert!((f.force_on_b.x + 890.0).abs() < 1e-9);
        assert!((f.moment_on_b.y - 445e3 * 0.128 * 0.002).abs() < 1e-9);
        // shear +y: the top wants to tilt towards +y, a rotation about −x
        let kb = BodyKinematics::at_rest(Pose::from_position(Vector3::new(0.0, 0.002, 0.0)));
        let f = s.forces(&ka, &kb);
        assert!((f.moment_on_b.x + 445e3 * 0.128 * 0.002).abs() < 1e-9);
    }

    #[test]
    fn a_sheared_spring_left_free_to_tilt_tilts_its_top_with_the_shear() {
        // minimum of ½dᵀKd over β for a fixed shear x: β* = −K[β,x]·x / kβ, which must tilt
        // the top towards +x (positive rotation about y)
        let k = wedge_k();
        let x = 0.002;
        let beta = -k[(4, 0)] * x / k[(4, 4)];
        assert!(beta > 0.0);
        assert!((beta - 445e3 * 0.128 * x / 11e3).abs() < 1e-12);
    }

    fn pad(free_spin_b: bool) -> Spring {
        // an adapter pad: stiff along x, y, z and in roll and yaw, slack in pitch (the axle)
        let k = Matrix6::from_diagonal(&Vector6::new(5e6, 4e6, 2e8, 2e5, 1.0, 3e5));
        Spring {
            name: "pad".into(),
            body_a: 0,
            body_b: 1,
            frame_a: Pose::from_position(Vector3::new(0.0, 0.98, 0.0)),
            frame_b: Pose::from_position(Vector3::new(0.0, 0.98, 0.0)),
            damping: Matrix6::from_diagonal(&Vector6::new(2e4, 2e4, 2e4, 1e3, 0.0, 1e3)),
            free_spin_b,
            stiffness: k,
        }
    }

    #[test]
    fn without_spin_takes_out_the_spin_and_keeps_the_axle() {
        // a swing (yaw 3 mrad about an axis in the x-z plane: no y part) then any spin
        let swing = UnitQuaternion::from_scaled_axis(Vector3::new(0.002, 0.0, 0.003));
        for spin in [0.0, 0.7, 3.0, -2.5, 50.0, 1234.5] {
            let q = swing * UnitQuaternion::from_scaled_axis(Vector3::y() * spin);
            let h = without_spin(&q);
            assert!(
                h.angle_to(&swing) < 1e-12,
                "spin {spin}: {}",
                h.angle_to(&swing)
            );
            // the axle's direction is the wheelset's
            assert!((h * Vector3::y() - q * Vector3::y()).norm() < 1e-12);
        }
    }

    #[test]
    fn a_pad_on_a_spinning_axle_acts_as_on_a_still_one_and_passes_no_axle_moment() {
        // the wheelset shifted, lifted, yawed and rolled against the side frame, moving and
        // spinning at 54 rad/s (90 km/h): the pad's force, moment and energy do not depend on
        // the spin angle, the spin rate is not damped, and there is no moment about the axle
        let ka = BodyKinematics::at_rest(Pose::identity());
        let yaw_roll = UnitQuaternion::from_scaled_axis(Vector3::new(0.004, 0.0, -0.003));
        let pos = Vector3::new(0.001, -0.002, 0.0005);
        let v = Vector3::new(0.01, -0.02, 0.003);
        let w_swing = Vector3::new(0.05, 0.0, -0.02);
        let at = |spin: f64, rate: f64| {
            let q = yaw_roll * UnitQuaternion::from_scaled_axis(Vector3::y() * spin);
            let axle = q * Vector3::y();
            BodyKinematics::new(
                Pose {
                    position: pos,
                    rotation: q,
                },
                v,
                w_swing + axle * rate,
            )
        };
        let s = pad(true);
        let still = s.forces(&ka, &at(0.0, 0.0));
        for (spin, rate) in [(0.8, 54.0), (2.0, -54.0), (400.0, 54.0)] {
            let kb = at(spin, rate);
            let f = s.forces(&ka, &kb);
            assert!((f.force_on_b - still.force_on_b).norm() < 1e-6 * still.force_on_b.norm());
            assert!((f.moment_on_b - still.moment_on_b).norm() < 1e-6 * still.moment_on_b.norm());
            assert!((f.energy - still.energy).abs() < 1e-9 * still.energy);
            assert!((f.dissipation - still.dissipation).abs() < 1e-9 * still.dissipation);
            let axle = kb.pose.rotation * Vector3::y();
            assert!(f.moment_on_b.dot(&axle).abs() < 1e-9 * f.moment_on_b.norm());
        }
        // by hand, shifted only and spinning: 1 mm along x against 5 MN/m, 0.5 mm up against
        // 200 MN/m, −2 mm along y against 4 MN/m; the spin damps nothing
        let q = UnitQuaternion::from_scaled_axis(Vector3::y() * 2.0);
        let kb = BodyKinematics::new(
            Pose {
                position: pos,
                rotation: q,
            },
            Vector3::zeros(),
            Vector3::y() * 54.0,
        );
        let f = s.forces(&ka, &kb);
        assert!((f.force_on_b - Vector3::new(-5e3, 8e3, -1e5)).norm() < 1e-6);
        assert!(f.moment_on_b.norm() < 1e-6 && f.dissipation.abs() < 1e-9);
        // the same pad turning with its wheelset's spin reads the yaw and roll through the
        // spin angle (0.8 rad turns them into each other): its moment is wrong
        let wound = pad(false).forces(&ka, &at(0.8, 54.0));
        assert!((wound.moment_on_b - still.moment_on_b).norm() > 0.1 * still.moment_on_b.norm());
    }
}
