//! # wedgerig-suspension
//!
//! The suspension template of wedgerig: one bogie's friction-wedge secondary suspension — four
//! wedges with their column-face, sloped-face, pocket-wall and column-guide contacts, the wedge
//! springs and the two bolster spring nests — added to an engine [`Model`] between a bolster
//! and two side frames that the caller owns. The rig (Python, `wedgerig.rig.build_rig`, through
//! the binding) and the FMU (`wedgerig-fmu`) both build their suspension with
//! [`add_suspension`], so the two cannot drift apart.
//!
//! Geometry of one wedge (variable-damping layout, paper Fig. 1a), in the x–z plane of the
//! front wedge (the rear wedges are mirrored in x): a right-triangular prism with its apex on
//! top. Column face from the apex down to C = apex + (h·tanγ, −h), outward normal (cosγ, sinγ);
//! sloped face from the apex down to S = apex + (−h·tanα, −h), outward normal (−cosα, sinα);
//! bottom face from S to C, seated on the wedge spring at its mid-point; the triangle's
//! centroid at the wedge's c.g. Column-face points A1..A4 and sloped-face points B1..B4 are the
//! corners of those faces at y = ±width/2; the pocket walls (clearance t_b) act on the B
//! points and the column guides (t_s) on the A points. At the reference geometry every spring
//! is unstressed and every contact just touches.
//!
//! Parameters come as scenario keys in scenario units ([`Params::from_keys`]), converted
//! exactly as the Python package converts them, so the model is the same to the last bit.

use nalgebra::{Matrix6, Vector3};

use wedgerig_engine::math::from_rotation_vector;
use wedgerig_engine::spring::eq5_stiffness;
use wedgerig_engine::{Body, Contact, ContactParams, FrictionLaw, Model, Pose, Spring};

/// the wedges: name and (front/rear, left/right) signs
pub const WEDGES: [(&str, f64, f64); 4] = [
    ("wedge_fl", 1.0, 1.0),
    ("wedge_fr", 1.0, -1.0),
    ("wedge_rl", -1.0, 1.0),
    ("wedge_rr", -1.0, -1.0),
];
/// the side frames: name and left/right sign
pub const SIDE_FRAMES: [(&str, f64); 2] = [("side_frame_l", 1.0), ("side_frame_r", -1.0)];
/// the contact interfaces of a wedge, in the order of [`BuiltWedge::contacts`]
pub const INTERFACES: [&str; 4] = ["column", "slope", "pocket_wall", "column_guide"];
/// smallest included angle α + γ of a wedge (deg)
pub const MIN_INCLUDED_ANGLE_DEG: f64 = 1.0;

/// Parameters that cannot build a suspension.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("key '{0}' is missing")]
    Missing(String),
    #[error("key 'layout' = {0:?} must be \"variable-damping\" or \"constant-damping\"")]
    Layout(String),
    #[error("key 'friction_law' = {0:?} must be \"stick-spring\" or \"regularized\"")]
    FrictionLaw(String),
}

/// The two layouts of paper Fig. 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Fig. 1a: wedge springs seated on the side frames
    VariableDamping,
    /// Fig. 1b: wedge springs seated on the bolster, preloaded
    ConstantDamping,
}

/// An eq. 5 coil spring in scenario units.
#[derive(Clone, Copy, Debug)]
pub struct SpringKeys {
    pub kxx_kn_per_m: f64,
    pub kyy_kn_per_m: f64,
    pub kzz_kn_per_m: f64,
    pub ktheta_knm_per_rad: f64,
    pub kbeta_knm_per_rad: f64,
    pub kpsi_knm_per_rad: f64,
    pub height_m: f64,
}

impl SpringKeys {
    /// the 6×6 stiffness (N/m, N·m/rad)
    pub fn matrix(&self) -> Matrix6<f64> {
        eq5_stiffness(
            self.kxx_kn_per_m * 1e3,
            self.kyy_kn_per_m * 1e3,
            self.kzz_kn_per_m * 1e3,
            self.ktheta_knm_per_rad * 1e3,
            self.kbeta_knm_per_rad * 1e3,
            self.kpsi_knm_per_rad * 1e3,
            self.height_m,
        )
    }
}

/// A contact law of one interface in scenario units.
#[derive(Clone, Copy, Debug)]
pub struct ContactKeys {
    pub stiffness_mn_per_m: f64,
    pub damping_kn_s_per_m: f64,
    pub mu_static: f64,
    pub mu_sliding: f64,
    pub stribeck_velocity_mm_per_s: f64,
    pub stribeck_exponent: f64,
    pub tangential_stiffness_mn_per_m: f64,
    pub tangential_damping_kn_s_per_m: f64,
}

impl ContactKeys {
    /// the engine's law (SI); `friction = false` zeroes both coefficients
    pub fn law(&self, friction: bool, law: FrictionLaw) -> ContactParams {
        ContactParams {
            stiffness: self.stiffness_mn_per_m * 1e6,
            damping: self.damping_kn_s_per_m * 1e3,
            mu_static: if friction { self.mu_static } else { 0.0 },
            mu_sliding: if friction { self.mu_sliding } else { 0.0 },
            stribeck_velocity: self.stribeck_velocity_mm_per_s * 1e-3,
            stribeck_exponent: self.stribeck_exponent,
            tangential_stiffness: self.tangential_stiffness_mn_per_m * 1e6,
            tangential_damping: self.tangential_damping_kn_s_per_m * 1e3,
            law,
        }
    }
}

/// Everything the suspension is built from: the scenario keys it uses, in scenario units.
#[derive(Clone, Debug)]
pub struct Params {
    pub layout: Layout,
    pub bolster_cg_height_m: f64,
    pub side_frame_cg_height_m: f64,
    pub side_frame_cg_lateral_m: f64,
    pub wedge_mass_kg: f64,
    pub wedge_inertia_kg_m2: [f64; 3],
    pub wedge_cg_height_m: f64,
    pub wedge_cg_longitudinal_m: f64,
    pub wedge_angle_deg: f64,
    pub wedge_toe_deg: f64,
    pub wedge_column_face_height_m: f64,
    pub wedge_width_m: f64,
    pub wedge_spring: SpringKeys,
    pub wedge_spring_preload_kn: f64,
    pub bolster_spring: SpringKeys,
    pub wedge_bolster: ContactKeys,
    pub wedge_side_frame: ContactKeys,
    pub clearance_wedge_bolster_mm: f64,
    pub clearance_wedge_side_frame_mm: f64,
}

impl Params {
    /// Parameters from scenario keys (`wedge.angle_deg`, ...; a vector key's components as
    /// `wedge.inertia_kg_m2[1]` .. `[3]`) looked up by `get`, and the layout.
    pub fn from_keys(get: &dyn Fn(&str) -> Option<f64>, layout: &str) -> Result<Self, ParamError> {
        let k = |key: &str| get(key).ok_or_else(|| ParamError::Missing(key.to_string()));
        let spring = |p: &str| -> Result<SpringKeys, ParamError> {
            Ok(SpringKeys {
                kxx_kn_per_m: k(&format!("{p}.kxx_kn_per_m"))?,
                kyy_kn_per_m: k(&format!("{p}.kyy_kn_per_m"))?,
                kzz_kn_per_m: k(&format!("{p}.kzz_kn_per_m"))?,
                ktheta_knm_per_rad: k(&format!("{p}.ktheta_knm_per_rad"))?,
                kbeta_knm_per_rad: k(&format!("{p}.kbeta_knm_per_rad"))?,
                kpsi_knm_per_rad: k(&format!("{p}.kpsi_knm_per_rad"))?,
                height_m: k(&format!("{p}.height_m"))?,
            })
        };
        let contact = |p: &str| -> Result<ContactKeys, ParamError> {
            Ok(ContactKeys {
                stiffness_mn_per_m: k(&format!("{p}.stiffness_mn_per_m"))?,
                damping_kn_s_per_m: k(&format!("{p}.damping_kn_s_per_m"))?,
                mu_static: k(&format!("{p}.mu_static"))?,
                mu_sliding: k(&format!("{p}.mu_sliding"))?,
                stribeck_velocity_mm_per_s: k(&format!("{p}.stribeck_velocity_mm_per_s"))?,
                stribeck_exponent: k(&format!("{p}.stribeck_exponent"))?,
                tangential_stiffness_mn_per_m: k(&format!("{p}.tangential_stiffness_mn_per_m"))?,
                tangential_damping_kn_s_per_m: k(&format!("{p}.tangential_damping_kn_s_per_m"))?,
            })
        };
        let layout = match layout {
            "variable-damping" => Layout::VariableDamping,
            "constant-damping" => Layout::ConstantDamping,
            other => return Err(ParamError::Layout(other.to_string())),
        };
        Ok(Self {
            layout,
            bolster_cg_height_m: k("bolster.cg_height_m")?,
            side_frame_cg_height_m: k("side_frame.cg_height_m")?,
            side_frame_cg_lateral_m: k("side_frame.cg_lateral_m")?,
            wedge_mass_kg: k("wedge.mass_kg")?,
            wedge_inertia_kg_m2: [
                k("wedge.inertia_kg_m2[1]")?,
                k("wedge.inertia_kg_m2[2]")?,
                k("wedge.inertia_kg_m2[3]")?,
            ],
            wedge_cg_height_m: k("wedge.cg_height_m")?,
            wedge_cg_longitudinal_m: k("wedge.cg_longitudinal_m")?,
            wedge_angle_deg: k("wedge.angle_deg")?,
            wedge_toe_deg: k("wedge.toe_deg")?,
            wedge_column_face_height_m: k("wedge.column_face_height_m")?,
            wedge_width_m: k("wedge.width_m")?,
            wedge_spring: spring("wedge_spring")?,
            wedge_spring_preload_kn: k("wedge_spring.preload_kn")?,
            bolster_spring: spring("bolster_spring")?,
            wedge_bolster: contact("contact.wedge_bolster")?,
            wedge_side_frame: contact("contact.wedge_side_frame")?,
            clearance_wedge_bolster_mm: k("clearance.wedge_bolster_mm")?,
            clearance_wedge_side_frame_mm: k("clearance.wedge_side_frame_mm")?,
        })
    }

    /// reference c.g. of the bolster (m, model axes)
    pub fn bolster_reference(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.bolster_cg_height_m)
    }

    /// reference c.g. of the side frame on side `sy` (+1 left, −1 right)
    pub fn side_frame_reference(&self, sy: f64) -> Vector3<f64> {
        Vector3::new(
            0.0,
            sy * self.side_frame_cg_lateral_m,
            self.side_frame_cg_height_m,
        )
    }

    /// Why these parameters cannot make a bogie's suspension, or None: a wedge that does not
    /// fit (see [`wedge_fit_problem`]), or a constant-damping wedge spring squeezed by its
    /// preload to more than its height. The key named first is the one to change.
    pub fn problem(&self) -> Option<(&'static str, f64, String)> {
        let fit = WedgeFit {
            angle_deg: self.wedge_angle_deg,
            toe_deg: self.wedge_toe_deg,
            column_face_height_m: self.wedge_column_face_height_m,
            cg_longitudinal_m: self.wedge_cg_longitudinal_m,
            cg_height_m: self.wedge_cg_height_m,
            width_m: self.wedge_width_m,
            side_frame_cg_lateral_m: self.side_frame_cg_lateral_m,
            spring_height_m: self.wedge_spring.height_m,
        };
        if let Some(why) = wedge_fit_problem(&fit) {
            return Some((
                "wedge.angle_deg",
                self.wedge_angle_deg,
                format!("cannot fit a bogie: {why}"),
            ));
        }
        let sp = &self.wedge_spring;
        let why = preload_problem(
            self.layout,
            self.wedge_spring_preload_kn,
            sp.kzz_kn_per_m,
            sp.height_m,
        );
        if let Some(why) = why {
            return Some(("wedge_spring.preload_kn", self.wedge_spring_preload_kn, why));
        }
        None
    }
}

/// Why a wedge spring cannot take its preload, or None: in the constant-damping layout the
/// bolster seat compresses it by preload/kzz at the reference geometry, which must stay below
/// its height (the scenario check and the FMU both ask this).
pub fn preload_problem(
    layout: Layout,
    preload_kn: f64,
    kzz_kn_per_m: f64,
    height_m: f64,
) -> Option<String> {
    let squeeze = preload_kn / kzz_kn_per_m;
    if layout != Layout::ConstantDamping || squeeze < height_m {
        return None;
    }
    Some(format!(
        "compresses the wedge spring by preload/kzz = {} kN / {} kN/m = {} m, not less than \
         its height H = {} m (wedge_spring.height_m): a coil spring cannot be compressed by \
         more than its length",
        fmt_g(preload_kn, 6),
        fmt_g(kzz_kn_per_m, 6),
        fmt_g(squeeze, 4),
        fmt_g(height_m, 6)
    ))
}

/// Corner points of the front wedge relative to its c.g. (x, z in m) and its face normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WedgeGeometry {
    pub apex: [f64; 2],
    pub column_bottom: [f64; 2],
    pub slope_bottom: [f64; 2],
    pub column_normal: [f64; 2],
    pub slope_normal: [f64; 2],
}

impl WedgeGeometry {
    /// The triangle of the front wedge with its centroid at the origin (see the crate docs).
    pub fn new(alpha_deg: f64, toe_deg: f64, height_m: f64) -> Self {
        let (a, g, h) = (alpha_deg.to_radians(), toe_deg.to_radians(), height_m);
        let apex = [0.0, 0.0];
        let col = [h * g.tan(), -h];
        let slo = [-h * a.tan(), -h];
        let c = [
            (apex[0] + col[0] + slo[0]) / 3.0,
            (apex[1] + col[1] + slo[1]) / 3.0,
        ];
        let rel = |p: [f64; 2]| [p[0] - c[0], p[1] - c[1]];
        Self {
            apex: rel(apex),
            column_bottom: rel(col),
            slope_bottom: rel(slo),
            column_normal: [g.cos(), g.sin()],
            slope_normal: [-a.cos(), a.sin()],
        }
    }

    /// mid-point of the bottom face, where the wedge spring acts
    pub fn spring_seat(&self) -> [f64; 2] {
        [
            0.5 * (self.column_bottom[0] + self.slope_bottom[0]),
            self.column_bottom[1],
        ]
    }
}

/// A number as Python's `format(x, f".{precision}g")` writes it: `precision` significant
/// digits, trailing zeros dropped, scientific notation below 1e-4 or from 10^precision (the
/// scenario messages' style).
pub fn fmt_g(x: f64, precision: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let p = precision.max(1);
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').expect("formatted with an exponent");
    let exp: i32 = exp.parse().expect("an integer exponent");
    let trim = |t: String| -> String {
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    };
    if exp < -4 || exp >= p as i32 {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa.to_string()), exp.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        trim(format!("{x:.decimals$}"))
    }
}

/// The keys a wedge's fit depends on, in scenario units.
#[derive(Clone, Copy, Debug)]
pub struct WedgeFit {
    pub angle_deg: f64,
    pub toe_deg: f64,
    pub column_face_height_m: f64,
    pub cg_longitudinal_m: f64,
    pub cg_height_m: f64,
    pub width_m: f64,
    pub side_frame_cg_lateral_m: f64,
    pub spring_height_m: f64,
}

/// Why a wedge cannot fit a bogie, or None if it fits. The template places the wedge triangle
/// with its centroid at the c.g.; the side-frame column plane passes through the apex, the
/// bolster pocket plane along the sloped face, and the front and rear wedges are mirror
/// images about the bolster centre (x = 0). So:
///
/// - the included angle α + γ at the apex must be ≥ 1°, else the faces cross (or the wedge is
///   a sliver);
/// - the sloped face must end on its own side of the bolster centre: its bottom corner at
///   x > 0, where the bolster between the front and rear pockets still has width;
/// - the wedge spring (height H) must stand between the wedge's bottom face and the rail;
/// - the left and right wedges (width w at y = ±cg_lateral) must not overlap at y = 0.
///
/// The scenario checks (`wedgerig.rig.wedge_fit_problem`) and the FMU both ask this.
pub fn wedge_fit_problem(f: &WedgeFit) -> Option<String> {
    let g_ = |x: f64| fmt_g(x, 6);
    let (alpha, toe, h) = (f.angle_deg, f.toe_deg, f.column_face_height_m);
    let (a, g) = (alpha.to_radians(), toe.to_radians());
    if alpha + toe < MIN_INCLUDED_ANGLE_DEG {
        return Some(format!(
            "the included angle α + γ = {}° + {}° at the wedge's apex is less than {}°: its \
             sloped face would cross (or lie on) its column face",
            g_(alpha),
            g_(toe),
            g_(MIN_INCLUDED_ANGLE_DEG)
        ));
    }
    let geo = WedgeGeometry::new(alpha, toe, h);
    let slope_len = h / a.cos();
    let bottom_len = h * (a.tan() + g.tan());
    let x_slope = f.cg_longitudinal_m + geo.slope_bottom[0];
    if x_slope <= 0.0 {
        // the largest α that fits with the other keys as they are
        let tan_max = (3.0 * f.cg_longitudinal_m / h - g.tan()) / 2.0;
        let hint = if tan_max > 0.0 {
            format!(
                "; with this column face, toe and c.g. α must be < {:.1}°",
                tan_max.atan().to_degrees()
            )
        } else {
            String::new()
        };
        return Some(format!(
            "a wedge with a {} m column face at α = {}° has a sloped face {} m long (h/cos α) \
             and a bottom face {} m long (h·(tan α + tan γ)); with its c.g. at x = {} m its \
             sloped face would reach x = {} m, past the bolster centre (x = 0) into the \
             opposite wedge's pocket, leaving the bolster no width between its pockets{hint}",
            g_(h),
            g_(alpha),
            fmt_g(slope_len, 4),
            fmt_g(bottom_len, 4),
            g_(f.cg_longitudinal_m),
            fmt_g(x_slope, 4)
        ));
    }
    let z_bottom = f.cg_height_m + geo.column_bottom[1];
    if z_bottom <= f.spring_height_m {
        return Some(format!(
            "the wedge's bottom face is {} m above the rail (c.g. height {} m less a third of \
             the {} m column face): no room for the {} m wedge spring under it, above the rail",
            fmt_g(z_bottom, 4),
            g_(f.cg_height_m),
            g_(h),
            g_(f.spring_height_m)
        ));
    }
    if f.width_m / 2.0 >= f.side_frame_cg_lateral_m {
        return Some(format!(
            "a wedge {} m wide at y = ±{} m would overlap the other side's wedge at the bogie \
             centre (width/2 must be < the side frames' lateral position)",
            g_(f.width_m),
            g_(f.side_frame_cg_lateral_m)
        ));
    }
    None
}

/// The host bodies the suspension acts between (indices in the model) and how they are
/// placed: their reference c.g.s are [`Params::bolster_reference`] and
/// [`Params::side_frame_reference`].
#[derive(Clone, Copy, Debug)]
pub struct Hosts {
    pub bolster: usize,
    /// left, right
    pub side_frames: [usize; 2],
}

/// Where a suspension goes: its bogie centre (m, model axes: the reference positions of the
/// hosts and wedges are relative to it) and the prefix of every name it adds (empty in the
/// rig, e.g. `"bogie1."` in a wagon).
#[derive(Clone, Debug, Default)]
pub struct Placement {
    pub origin: Vector3<f64>,
    pub prefix: String,
}

/// What [`add_suspension`] added for one wedge.
#[derive(Clone, Debug)]
pub struct BuiltWedge {
    pub name: String,
    /// body index
    pub body: usize,
    /// reference c.g. (m, model axes)
    pub reference: Vector3<f64>,
    /// (name, index) of its contacts per interface, in the order of [`INTERFACES`]
    pub contacts: [Vec<(String, usize)>; 4],
}

/// Adds the four wedges (free bodies, starting at rest, lowered by `drop` m along their
/// [`Params::drop_direction`] when the bolster starts that far below its reference height),
/// their contacts with the bolster and the side frames, the wedge springs and the two bolster
/// spring nests to `model`, at `placement` (the hosts' reference c.g.s shifted by its origin).
/// `friction = false` zeroes every friction coefficient; `law` is the friction law of every
/// contact. Returns what it added per wedge.
pub fn add_suspension(
    model: &mut Model,
    p: &Params,
    hosts: Hosts,
    placement: &Placement,
    drop: f64,
    friction: bool,
    law: FrictionLaw,
) -> Vec<BuiltWedge> {
    let geo = WedgeGeometry::new(
        p.wedge_angle_deg,
        p.wedge_toe_deg,
        p.wedge_column_face_height_m,
    );
    let half_w = 0.5 * p.wedge_width_m;
    let law_b = p.wedge_bolster.law(friction, law);
    let law_s = p.wedge_side_frame.law(friction, law);
    let t_b = p.clearance_wedge_bolster_mm * 1e-3;
    let t_s = p.clearance_wedge_side_frame_mm * 1e-3;
    let k_wedge = p.wedge_spring.matrix();
    let k_nest = p.bolster_spring.matrix();
    let seat_z = p.wedge_cg_height_m + geo.spring_seat()[1];
    let origin = placement.origin;
    let prefix = placement.prefix.as_str();
    let bolster_cg = origin + p.bolster_reference();
    let at = |position: Vector3<f64>| Pose {
        position,
        rotation: from_rotation_vector(&Vector3::zeros()),
    };
    let mut built = Vec::new();
    for (wname, sx, sy) in WEDGES {
        let cg = origin
            + Vector3::new(
                sx * p.wedge_cg_longitudinal_m,
                sy * p.side_frame_cg_lateral_m,
                p.wedge_cg_height_m,
            );
        let wname = format!("{prefix}{wname}");
        let tan_g = p.wedge_toe_deg.to_radians().tan();
        let start = cg + Vector3::new(sx * drop * tan_g, 0.0, -drop);
        let inertia = Vector3::from(p.wedge_inertia_kg_m2);
        let iw = model.add_body(Body::free(&wname, p.wedge_mass_kg, inertia, at(start)));
        let side = hosts.side_frames[if sy > 0.0 { 0 } else { 1 }];
        let side_cg = origin + p.side_frame_reference(sy);
        let local = |xz: [f64; 2], y: f64| Vector3::new(sx * xz[0], y, xz[1]);
        let world = |pl: &Vector3<f64>| cg + pl;
        let col_n = Vector3::new(sx * geo.column_normal[0], 0.0, geo.column_normal[1]);
        let slo_n = Vector3::new(sx * geo.slope_normal[0], 0.0, geo.slope_normal[1]);
        let apex_w = world(&local(geo.apex, 0.0));
        let mut names: [Vec<(String, usize)>; 4] = Default::default();
        let mut contact = |names: &mut Vec<(String, usize)>,
                           name: String,
                           point: Vector3<f64>,
                           plane_body: usize,
                           plane_point: Vector3<f64>,
                           plane_normal: Vector3<f64>,
                           params: ContactParams| {
            let i = model.add_contact(Contact {
                name: name.clone(),
                point_body: iw,
                point,
                plane_body,
                plane_point,
                plane_normal,
                params,
            });
            names.push((name, i));
        };
        let a_pts = [
            local(geo.apex, half_w),
            local(geo.apex, -half_w),
            local(geo.column_bottom, half_w),
            local(geo.column_bottom, -half_w),
        ];
        // column face A1..A4 against the side-frame column plane (normal out of the column)
        for (k, pt) in a_pts.iter().enumerate() {
            let name = format!("{wname}.A{}", k + 1);
            contact(
                &mut names[0],
                name,
                *pt,
                side,
                apex_w - side_cg,
                -col_n,
                law_s,
            );
        }
        // sloped face B1..B4 against the bolster pocket plane (normal out of the bolster)
        let b_pts = [
            local(geo.apex, half_w),
            local(geo.apex, -half_w),
            local(geo.slope_bottom, half_w),
            local(geo.slope_bottom, -half_w),
        ];
        for (k, pt) in b_pts.iter().enumerate() {
            let name = format!("{wname}.B{}", k + 1);
            let plane = apex_w - bolster_cg;
            contact(
                &mut names[1],
                name,
                *pt,
                hosts.bolster,
                plane,
                -slo_n,
                law_b,
            );
        }
        // clearances: pocket walls on the B points, column guides on the A points
        let walls = [
            (&b_pts, hosts.bolster, bolster_cg, t_b, law_b, 2, "Wb"),
            (&a_pts, side, side_cg, t_s, law_s, 3, "Ws"),
        ];
        for (pts, body, reference, gap, law, slot, tag) in walls {
            for (k, pt) in pts.iter().enumerate() {
                let side_sign = if pt.y > 0.0 { 1.0 } else { -1.0 };
                let wall = world(pt) + Vector3::new(0.0, side_sign * gap, 0.0);
                let name = format!("{wname}.{tag}{}", k + 1);
                let normal = Vector3::new(0.0, -side_sign, 0.0);
                contact(
                    &mut names[slot],
                    name,
                    *pt,
                    body,
                    wall - reference,
                    normal,
                    law,
                );
            }
        }
        // wedge spring to the middle of the bottom face: from the side-frame seat (variable
        // damping), or from a bolster seat squeezed by preload/kzz at the reference geometry
        // so that its force rides with the bolster (constant damping)
        let top_local = local(geo.spring_seat(), 0.0);
        let (seat_body, seat_ref) = match p.layout {
            Layout::ConstantDamping => {
                let squeeze = p.wedge_spring_preload_kn / p.wedge_spring.kzz_kn_per_m;
                (hosts.bolster, bolster_cg - Vector3::new(0.0, 0.0, squeeze))
            }
            Layout::VariableDamping => (side, side_cg),
        };
        model.add_spring(Spring {
            name: format!("{wname}.spring"),
            body_a: seat_body,
            body_b: iw,
            frame_a: at(world(&top_local) - seat_ref),
            frame_b: at(top_local),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: k_wedge,
        });
        built.push(BuiltWedge {
            name: wname,
            body: iw,
            reference: cg,
            contacts: names,
        });
    }
    // bolster spring nests, one per side frame, tops at the spring-seat height
    for (k, (name, sy)) in SIDE_FRAMES.iter().enumerate() {
        let top = origin + Vector3::new(0.0, sy * p.side_frame_cg_lateral_m, seat_z);
        model.add_spring(Spring {
            name: format!("{prefix}{name}.nest"),
            body_a: hosts.side_frames[k],
            body_b: hosts.bolster,
            frame_a: at(top - (origin + p.side_frame_reference(*sy))),
            frame_b: at(top - bolster_cg),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: k_nest,
        });
    }
    built
}

#[cfg(test)]
mod tests {
    use super::*;
    use wedgerig_engine::body::BodyKinematics;
    use wedgerig_engine::Motion;

    /// Table 1–3 values, as in defaults.toml
    fn keys(key: &str) -> Option<f64> {
        Some(match key {
            "bolster.cg_height_m" => 0.701,
            "side_frame.cg_height_m" => 0.48,
            "side_frame.cg_lateral_m" => 1.0,
            "wedge.mass_kg" => 21.6,
            "wedge.inertia_kg_m2[1]" => 0.1,
            "wedge.inertia_kg_m2[2]" => 0.2,
            "wedge.inertia_kg_m2[3]" => 0.15,
            "wedge.cg_height_m" => 0.55,
            "wedge.cg_longitudinal_m" => 0.3,
            "wedge.angle_deg" => 45.0,
            "wedge.toe_deg" => 1.0,
            "wedge.column_face_height_m" => 0.2,
            "wedge.width_m" => 0.16,
            "wedge_spring.preload_kn" => 3.64,
            "clearance.wedge_bolster_mm" => 10.0,
            "clearance.wedge_side_frame_mm" => 50.0,
            k if k.ends_with("_kn_per_m") => 300.0,
            k if k.ends_with("_knm_per_rad") => 10.0,
            k if k.ends_with("height_m") => 0.25,
            k if k.ends_with("stiffness_mn_per_m") => 8.29,
            k if k.ends_with("damping_kn_s_per_m") => 6.98,
            k if k.ends_with("mu_static") => 0.5,
            k if k.ends_with("mu_sliding") => 0.4,
            k if k.ends_with("stribeck_velocity_mm_per_s") => 1.0,
            k if k.ends_with("stribeck_exponent") => 1.0,
            _ => return None,
        })
    }

    fn build(layout: &str) -> (Model, Params, Vec<BuiltWedge>) {
        let p = Params::from_keys(&keys, layout).unwrap();
        let mut m = Model::new(Vector3::new(0.0, 0.0, -9.81));
        let one = Vector3::new(1.0, 1.0, 1.0);
        let b = m.add_body(Body::fixed(
            "bolster",
            1.0,
            one,
            Pose::from_position(p.bolster_reference()),
        ));
        let l = m.add_body(Body::fixed(
            "l",
            1.0,
            one,
            Pose::from_position(p.side_frame_reference(1.0)),
        ));
        let r = m.add_body(Body::fixed(
            "r",
            1.0,
            one,
            Pose::from_position(p.side_frame_reference(-1.0)),
        ));
        let hosts = Hosts {
            bolster: b,
            side_frames: [l, r],
        };
        let w = add_suspension(
            &mut m,
            &p,
            hosts,
            &Placement::default(),
            0.0,
            true,
            FrictionLaw::StickSpring,
        );
        (m, p, w)
    }

    fn kin(m: &Model, b: usize) -> BodyKinematics {
        match &m.bodies[b].motion {
            Motion::Fixed { pose } | Motion::Free { pose, .. } => BodyKinematics::at_rest(*pose),
            Motion::Driven { driver } => BodyKinematics::at_rest(driver.reference),
        }
    }

    #[test]
    fn at_the_reference_every_contact_just_touches_or_keeps_its_clearance() {
        let (m, p, wedges) = build("variable-damping");
        assert!(m.validate().is_ok());
        assert_eq!(
            (m.bodies.len(), m.contacts.len(), m.springs.len()),
            (7, 64, 6)
        );
        for w in &wedges {
            for (slot, contacts) in w.contacts.iter().enumerate() {
                for (name, i) in contacts {
                    let c = &m.contacts[*i];
                    let point = kin(&m, c.point_body).to_world(&c.point);
                    let (p0, n) = c.world_plane(&kin(&m, c.plane_body));
                    let gap = (point - p0).dot(&n);
                    // faces touch; walls and guides stand off by their clearance
                    let expect = match slot {
                        0 | 1 => 0.0,
                        2 => p.clearance_wedge_bolster_mm * 1e-3,
                        _ => p.clearance_wedge_side_frame_mm * 1e-3,
                    };
                    assert!((gap - expect).abs() < 1e-12, "{name}: {gap}");
                }
            }
            // the column face leans by the toe angle γ: its normal (−cosγ, 0, −sinγ) front
            let sx = if w.name.starts_with("wedge_f") {
                1.0
            } else {
                -1.0
            };
            let n = m.contacts[w.contacts[0][0].1].plane_normal;
            let g = p.wedge_toe_deg.to_radians();
            assert!((n - Vector3::new(-sx * g.cos(), 0.0, -g.sin())).norm() < 1e-15);
        }
    }

    #[test]
    fn at_the_reference_every_spring_is_unstressed_or_preloaded() {
        for layout in ["variable-damping", "constant-damping"] {
            let (m, p, _) = build(layout);
            for s in &m.springs {
                let a = kin(&m, s.body_a).to_world(&s.frame_a.position);
                let b = kin(&m, s.body_b).to_world(&s.frame_b.position);
                // constant damping: the wedge springs' bolster seat sits preload/kzz above
                // their top, compressing them by that much (their preload)
                let squeeze = if layout == "constant-damping" && s.name.ends_with(".spring") {
                    p.wedge_spring_preload_kn / p.wedge_spring.kzz_kn_per_m
                } else {
                    0.0
                };
                assert!(
                    ((b - a).z + squeeze).abs() < 1e-12,
                    "{}: {}",
                    s.name,
                    (b - a).z
                );
                assert!((b - a).xy().norm() < 1e-12, "{}", s.name);
            }
        }
    }

    #[test]
    fn numbers_read_as_in_the_scenario_messages() {
        // Python: f"{x:g}", f"{x:.4g}"
        for (x, p, text) in [
            (45.0, 6, "45"),
            (0.2, 6, "0.2"),
            (114.5916, 4, "114.6"),
            (-0.01234567, 4, "-0.01235"),
            (1e-5, 6, "1e-05"),
            (1234567.0, 6, "1.23457e+06"),
            (100000.0, 6, "100000"),
            (0.0001, 4, "0.0001"),
        ] {
            assert_eq!(fmt_g(x, p), text);
        }
    }

    #[test]
    fn a_wedge_that_cannot_fit_is_named() {
        // tan α_max = (3·x_cg/h − tan γ)/2 = (4.5 − 0.017)/2: α up to 65.9°
        let wide = |k: &str| {
            if k == "wedge.angle_deg" {
                Some(66.0)
            } else {
                keys(k)
            }
        };
        let p = Params::from_keys(&wide, "variable-damping").unwrap();
        let (key, value, why) = p.problem().unwrap();
        assert_eq!((key, value), ("wedge.angle_deg", 66.0));
        assert!(why.contains("past the bolster centre"), "{why}");
        let ok = |k: &str| {
            if k == "wedge.angle_deg" {
                Some(65.8)
            } else {
                keys(k)
            }
        };
        assert!(Params::from_keys(&ok, "variable-damping")
            .unwrap()
            .problem()
            .is_none());
        let e = Params::from_keys(&keys, "no-damping").unwrap_err();
        assert!(e.to_string().contains("'layout'"));
    }
}
