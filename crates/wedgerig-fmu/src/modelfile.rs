//! the model file: an engine [`Model`] as JSON text and back, bit for bit.
//!
//! The Python package builds the rig with its suspension template (`wedgerig.rig.build_rig`),
//! writes the engine model with [`to_json`] (through the binding) and adds an `"fmu"` section
//! (host bodies, wedges, parameters: see [`crate::spec`]); the FMU reads both back from its
//! resources. Numbers are written in shortest round-trip form, so a model read back is the
//! model written. Layout (SI units, world axes x forward, y left, z up):
//!
//! ```text
//! { "format": "wedgerig-model 1", "gravity": [gx, gy, gz],
//!   "bodies": [ { "name", "mass", "inertia": [3], "motion": { "kind": "free" | "fixed" |
//!                 "driven", "pose": { "position": [3], "rotation": [w, x, y, z] }, ... } } ],
//!   "springs": [ { "name", "body_a", "body_b", "frame_a": pose, "frame_b": pose,
//!                  "stiffness": [36, row-major] } ],
//!   "contacts": [ { "name", "point_body", "point", "plane_body", "plane_point",
//!                   "plane_normal", "stiffness", "damping", "mu_static", "mu_sliding",
//!                   "stribeck_velocity", "stribeck_exponent", "tangential_stiffness",
//!                   "tangential_damping", "regularization_velocity": null | v } ] }
//! ```

use nalgebra::{Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};
use serde_json::{json, Map, Value};

use wedgerig_engine::{
    Body, Contact, ContactParams, Driver, FrictionLaw, Model, Motion, Pose, Spring,
};

/// the `"format"` value this module writes and reads
pub const FORMAT: &str = "wedgerig-model 1";

/// A model file that cannot be read: where in the file and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FileError {
    /// not JSON at all
    #[error("the model file is not JSON: {0}")]
    Json(String),
    /// a field missing or of the wrong kind
    #[error("model file, {path}: {what}")]
    Field { path: String, what: String },
}

fn field(path: &str, what: &str) -> FileError {
    FileError::Field {
        path: path.to_string(),
        what: what.to_string(),
    }
}

fn vec3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn pose_json(p: &Pose) -> Value {
    let q = p.rotation.quaternion();
    json!({"position": vec3(&p.position), "rotation": [q.w, q.i, q.j, q.k]})
}

/// The model as JSON text (see the module docs).
pub fn to_json(model: &Model) -> String {
    let bodies: Vec<Value> = model
        .bodies
        .iter()
        .map(|b| {
            let motion = match &b.motion {
                Motion::Free {
                    pose,
                    velocity,
                    angular_velocity,
                } => json!({"kind": "free", "pose": pose_json(pose), "velocity": vec3(velocity),
                            "angular_velocity": vec3(angular_velocity)}),
                Motion::Fixed { pose } => json!({"kind": "fixed", "pose": pose_json(pose)}),
                Motion::Driven { driver } => json!({
                    "kind": "driven",
                    "pose": pose_json(&driver.reference),
                    "offset": driver.offset.as_slice(),
                    "ramp_time": driver.ramp_time,
                    "amplitude": driver.amplitude.as_slice(),
                    "frequency_hz": driver.frequency_hz,
                    "start_time": driver.start_time,
                }),
            };
            json!({"name": b.name, "mass": b.mass, "inertia": vec3(&b.inertia), "motion": motion})
        })
        .collect();
    let springs: Vec<Value> = model
        .springs
        .iter()
        .map(|s| {
            let k: Vec<f64> = (0..36).map(|i| s.stiffness[(i / 6, i % 6)]).collect();
            json!({"name": s.name, "body_a": s.body_a, "body_b": s.body_b,
                   "frame_a": pose_json(&s.frame_a), "frame_b": pose_json(&s.frame_b),
                   "stiffness": k})
        })
        .collect();
    let contacts: Vec<Value> = model
        .contacts
        .iter()
        .map(|c| {
            let p = &c.params;
            let reg = match p.law {
                FrictionLaw::StickSpring => Value::Null,
                FrictionLaw::Regularized { velocity } => json!(velocity),
            };
            json!({"name": c.name, "point_body": c.point_body, "point": vec3(&c.point),
                   "plane_body": c.plane_body, "plane_point": vec3(&c.plane_point),
                   "plane_normal": vec3(&c.plane_normal), "stiffness": p.stiffness,
                   "damping": p.damping, "mu_static": p.mu_static, "mu_sliding": p.mu_sliding,
                   "stribeck_velocity": p.stribeck_velocity,
                   "stribeck_exponent": p.stribeck_exponent,
                   "tangential_stiffness": p.tangential_stiffness,
                   "tangential_damping": p.tangential_damping,
                   "regularization_velocity": reg})
        })
        .collect();
    json!({"format": FORMAT, "gravity": vec3(&model.gravity), "bodies": bodies,
           "springs": springs, "contacts": contacts})
    .to_string()
}

/// Reads typed fields of one JSON object, naming the path of what is missing or wrong.
pub(crate) struct Obj<'a> {
    pub path: String,
    map: &'a Map<String, Value>,
}

impl<'a> Obj<'a> {
    pub fn new(v: &'a Value, path: &str) -> Result<Self, FileError> {
        let map = v
            .as_object()
            .ok_or_else(|| field(path, "must be an object"))?;
        Ok(Self {
            path: path.to_string(),
            map,
        })
    }

    fn at(&self, key: &str) -> String {
        format!("{}.{key}", self.path)
    }

    pub fn get(&self, key: &str) -> Result<&'a Value, FileError> {
        self.map
            .get(key)
            .ok_or_else(|| field(&self.at(key), "is missing"))
    }

    pub fn obj(&self, key: &str) -> Result<Obj<'a>, FileError> {
        Obj::new(self.get(key)?, &self.at(key))
    }

    pub fn f64(&self, key: &str) -> Result<f64, FileError> {
        self.get(key)?
            .as_f64()
            .ok_or_else(|| field(&self.at(key), "must be a number"))
    }

    pub fn usize(&self, key: &str) -> Result<usize, FileError> {
        self.get(key)?
            .as_u64()
            .map(|v| v as usize)
            .ok_or_else(|| field(&self.at(key), "must be a non-negative integer"))
    }

    pub fn str(&self, key: &str) -> Result<&'a str, FileError> {
        self.get(key)?
            .as_str()
            .ok_or_else(|| field(&self.at(key), "must be a string"))
    }

    pub fn array(&self, key: &str) -> Result<&'a Vec<Value>, FileError> {
        self.get(key)?
            .as_array()
            .ok_or_else(|| field(&self.at(key), "must be an array"))
    }

    pub fn numbers(&self, key: &str, n: usize) -> Result<Vec<f64>, FileError> {
        let a = self.array(key)?;
        let v: Option<Vec<f64>> = a.iter().map(Value::as_f64).collect();
        match v {
            Some(v) if v.len() == n => Ok(v),
            _ => Err(field(&self.at(key), &format!("must be {n} numbers"))),
        }
    }

    pub fn vec3(&self, key: &str) -> Result<Vector3<f64>, FileError> {
        Ok(Vector3::from_column_slice(&self.numbers(key, 3)?))
    }

    pub fn pose(&self, key: &str) -> Result<Pose, FileError> {
        let p = self.obj(key)?;
        let q = p.numbers("rotation", 4)?;
        // written from a unit quaternion: taken as is, so the bits survive
        let rotation = UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3]));
        Ok(Pose {
            position: p.vec3("position")?,
            rotation,
        })
    }
}

/// Parses JSON text, naming the position of a syntax error.
pub(crate) fn parse(text: &str) -> Result<Value, FileError> {
    serde_json::from_str(text).map_err(|e| FileError::Json(e.to_string()))
}

/// The model of JSON text written by [`to_json`] (other top-level keys are ignored).
pub fn from_json(text: &str) -> Result<Model, FileError> {
    model_from_value(&parse(text)?)
}

pub(crate) fn model_from_value(v: &Value) -> Result<Model, FileError> {
    let top = Obj::new(v, "model")?;
    let format = top.str("format")?;
    if format != FORMAT {
        return Err(field(
            "model.format",
            &format!("is {format:?}; this build reads {FORMAT:?}"),
        ));
    }
    let mut model = Model::new(top.vec3("gravity")?);
    for (i, b) in top.array("bodies")?.iter().enumerate() {
        let b = Obj::new(b, &format!("model.bodies[{i}]"))?;
        let (name, mass, inertia) = (b.str("name")?, b.f64("mass")?, b.vec3("inertia")?);
        let m = b.obj("motion")?;
        let pose = m.pose("pose")?;
        let body = match m.str("kind")? {
            "free" => {
                let mut body = Body::free(name, mass, inertia, pose);
                body.motion = Motion::Free {
                    pose,
                    velocity: m.vec3("velocity")?,
                    angular_velocity: m.vec3("angular_velocity")?,
                };
                body
            }
            "fixed" => Body::fixed(name, mass, inertia, pose),
            "driven" => {
                let mut d = Driver::hold(pose);
                d.offset = Vector6::from_column_slice(&m.numbers("offset", 6)?);
                d.ramp_time = m.f64("ramp_time")?;
                d.amplitude = Vector6::from_column_slice(&m.numbers("amplitude", 6)?);
                d.frequency_hz = m.f64("frequency_hz")?;
                d.start_time = m.f64("start_time")?;
                Body::driven(name, mass, inertia, d)
            }
            other => {
                return Err(field(
                    &m.at("kind"),
                    &format!("is {other:?}; must be \"free\", \"fixed\" or \"driven\""),
                ))
            }
        };
        model.add_body(body);
    }
    for (i, s) in top.array("springs")?.iter().enumerate() {
        let s = Obj::new(s, &format!("model.springs[{i}]"))?;
        let k = s.numbers("stiffness", 36)?;
        model.add_spring(Spring {
            name: s.str("name")?.to_string(),
            body_a: s.usize("body_a")?,
            body_b: s.usize("body_b")?,
            frame_a: s.pose("frame_a")?,
            frame_b: s.pose("frame_b")?,
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: Matrix6::from_row_slice(&k),
        });
    }
    for (i, c) in top.array("contacts")?.iter().enumerate() {
        let c = Obj::new(c, &format!("model.contacts[{i}]"))?;
        let law = match c.get("regularization_velocity")? {
            Value::Null => FrictionLaw::StickSpring,
            _ => FrictionLaw::Regularized {
                velocity: c.f64("regularization_velocity")?,
            },
        };
        // the normal was normalised when the model was built: kept as written
        let normal = c.vec3("plane_normal")?;
        model.contacts.push(Contact {
            name: c.str("name")?.to_string(),
            point_body: c.usize("point_body")?,
            point: c.vec3("point")?,
            plane_body: c.usize("plane_body")?,
            plane_point: c.vec3("plane_point")?,
            plane_normal: normal,
            params: ContactParams {
                stiffness: c.f64("stiffness")?,
                damping: c.f64("damping")?,
                mu_static: c.f64("mu_static")?,
                mu_sliding: c.f64("mu_sliding")?,
                stribeck_velocity: c.f64("stribeck_velocity")?,
                stribeck_exponent: c.f64("stribeck_exponent")?,
                tangential_stiffness: c.f64("tangential_stiffness")?,
                tangential_damping: c.f64("tangential_damping")?,
                law,
            },
        });
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_survives_the_file_bit_for_bit() {
        let mut m = Model::new(Vector3::new(0.0, 0.0, -9.81));
        let r = UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.2, 0.3));
        let pose = Pose {
            position: Vector3::new(0.1, 1.0 / 3.0, -2.5e-7),
            rotation: r,
        };
        let a = m.add_body(Body::fixed(
            "ground",
            1.0,
            Vector3::new(1.0, 2.0, 3.0),
            pose,
        ));
        let mut d = Driver::hold(pose);
        d.amplitude[2] = -0.005;
        d.frequency_hz = 5.47;
        let b = m.add_body(Body::driven("drv", 2.0, Vector3::new(1.0, 1.0, 1.0), d));
        let c = m.add_body(Body::free("w", 21.6, Vector3::new(0.1, 0.2, 0.3), pose));
        m.add_spring(Spring {
            name: "s".into(),
            body_a: a,
            body_b: c,
            frame_a: pose,
            frame_b: Pose::identity(),
            damping: nalgebra::Matrix6::zeros(),
            free_spin_b: false,
            stiffness: Matrix6::from_fn(|i, j| (i * 6 + j) as f64 * 0.1 + 1.0 / 7.0),
        });
        let params = ContactParams {
            stiffness: 8.29e6,
            damping: 6.98e3,
            mu_static: 0.5,
            mu_sliding: 0.4,
            stribeck_velocity: 1e-3,
            stribeck_exponent: 1.0,
            tangential_stiffness: 8.29e6,
            tangential_damping: 6.98e3,
            law: FrictionLaw::Regularized { velocity: 1e-4 },
        };
        m.add_contact(Contact {
            name: "c".into(),
            point_body: c,
            point: Vector3::new(0.1, 0.2, 0.3),
            plane_body: b,
            plane_point: Vector3::zeros(),
            plane_normal: Vector3::new(1.0, 2.0, 2.0),
            params,
        });
        let text = to_json(&m);
        let back = from_json(&text).unwrap();
        // written again, the text is the same: every number survived exactly
        assert_eq!(to_json(&back), text);
        assert_eq!(back.contacts[0].plane_normal, m.contacts[0].plane_normal);
        assert_eq!(back.bodies[0].motion_pose(), m.bodies[0].motion_pose());
        // a broken file names the field
        let bad = text.replace("\"mass\":21.6", "\"mass\":\"heavy\"");
        let e = from_json(&bad).unwrap_err().to_string();
        assert!(
            e.contains("model.bodies[2].mass") && e.contains("number"),
            "{e}"
        );
    }

    trait MotionPose {
        fn motion_pose(&self) -> Pose;
    }
    impl MotionPose for Body {
        fn motion_pose(&self) -> Pose {
            match &self.motion {
                Motion::Fixed { pose } | Motion::Free { pose, .. } => *pose,
                Motion::Driven { driver } => driver.reference,
            }
        }
    }
}
