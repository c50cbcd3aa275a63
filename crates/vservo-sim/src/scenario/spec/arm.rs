//! `[robot] model`: a built-in arm by name, any serial arm from its
//! Denavit–Hartenberg table, or the chain of a URDF file between two links.

use serde::{Deserialize, Serialize};

/// Built-in serial arm models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ArmModel {
    /// Universal Robots UR5e (standard DH).
    Ur5e,
    /// Unimation Puma 560 (Corke's standard DH).
    Puma560,
}

/// The arm of an `arm` or `eye-to-hand` robot: `model = "ur5e"` or
/// `model = { dh = [ { a = .., alpha_deg = .., d = .. }, ... ] }`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ArmSpec {
    /// A built-in model.
    Named(ArmModel),
    /// A standard DH table, base first (`(i−1)_m_i = Rz(θ) Tz(d) Tx(a)
    /// Rx(α)`, Corke's convention).
    Dh {
        /// One row per joint (1 to 8).
        dh: Vec<DhRowSpec>,
    },
    /// The joints of a URDF file on the path from link `base` to link
    /// `tip` ([`crate::robot::arm_from_urdf`]).
    Urdf {
        /// The file: a path relative to the scenario file's folder (or to
        /// the current folder for a scenario read from text), or
        /// `builtin:NAME` for a URDF shipped with vservo
        /// ([`super::super::builtin::urdf`]).
        urdf: String,
        /// The base link (the arm's fixed frame `f`).
        base: String,
        /// The tip link (the end-effector frame `e`).
        tip: String,
        /// The file's text, read when the scenario is loaded.
        #[serde(skip)]
        text: Option<UrdfText>,
    },
}

/// The text of a URDF file, shared by clones of a scenario (its `Debug`
/// gives its size, not the whole XML).
#[derive(Clone, PartialEq)]
pub struct UrdfText(pub std::sync::Arc<str>);

impl std::fmt::Debug for UrdfText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "UrdfText({} bytes)", self.0.len())
    }
}

/// `{ dh = [...] }` or `{ urdf, base, tip }` (the table forms, read on
/// their own for their errors).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmTable {
    dh: Option<Vec<DhRowSpec>>,
    urdf: Option<String>,
    base: Option<String>,
    tip: Option<String>,
}

impl<'de> Deserialize<'de> for ArmSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ArmSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "an arm model `ur5e` or `puma560`, a DH table `{ dh = [ { a, alpha_deg, d }, ... ] }` or a URDF chain `{ urdf, base, tip }`",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ArmSpec, E> {
                match v {
                    "ur5e" => Ok(ArmSpec::Named(ArmModel::Ur5e)),
                    "puma560" => Ok(ArmSpec::Named(ArmModel::Puma560)),
                    other => Err(E::unknown_variant(other, &["ur5e", "puma560"])),
                }
            }
            fn visit_map<M: serde::de::MapAccess<'de>>(self, map: M) -> Result<ArmSpec, M::Error> {
                use serde::de::Error;
                let t = ArmTable::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                match t {
                    ArmTable { dh: Some(dh), urdf: None, base: None, tip: None } => Ok(ArmSpec::Dh { dh }),
                    ArmTable { dh: None, urdf: Some(urdf), base: Some(base), tip: Some(tip) } => {
                        Ok(ArmSpec::Urdf { urdf, base, tip, text: None })
                    }
                    ArmTable { dh: Some(_), .. } => {
                        Err(M::Error::custom("a DH table `{ dh = [...] }` takes no urdf, base or tip"))
                    }
                    ArmTable { urdf: Some(_), .. } => Err(M::Error::custom(
                        "a URDF arm needs `{ urdf = \"file.urdf\", base = \"base_link\", tip = \"tool0\" }`",
                    )),
                    _ => Err(M::Error::custom(
                        "an arm table is `{ dh = [...] }` or `{ urdf = \"file.urdf\", base = \"base_link\", tip = \"tool0\" }`",
                    )),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The kind of a DH joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum JointKindSpec {
    /// `θ = q + theta_deg` (default).
    #[default]
    Revolute,
    /// `d = q + d`: the joint variable is a length (m).
    Prismatic,
}

/// One row of a DH table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DhRowSpec {
    /// Revolute (default) or prismatic.
    #[serde(default, skip_serializing_if = "is_revolute")]
    pub kind: JointKindSpec,
    /// Link length `a` (m).
    pub a: f64,
    /// Link twist `α` (°).
    pub alpha_deg: f64,
    /// Link offset `d` (m): constant for a revolute joint, added to `q`
    /// for a prismatic one.
    pub d: f64,
    /// Joint angle `θ` (°): the offset added to `q` for a revolute joint,
    /// constant for a prismatic one (default 0).
    #[serde(default)]
    pub theta_deg: f64,
    /// Position limits of `q` (° for a revolute joint, m for a prismatic
    /// one; default unlimited).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
}

fn is_revolute(k: &JointKindSpec) -> bool {
    *k == JointKindSpec::Revolute
}

impl ArmSpec {
    /// Its name in summaries (`ur5e`, `puma560`, or `DH table (n joints)`).
    pub fn name(&self) -> String {
        match self {
            ArmSpec::Named(ArmModel::Ur5e) => "ur5e".into(),
            ArmSpec::Named(ArmModel::Puma560) => "puma560".into(),
            ArmSpec::Dh { dh } => format!("DH table ({} joints)", dh.len()),
            ArmSpec::Urdf { urdf, base, tip, .. } => format!("URDF {urdf} ({base} → {tip})"),
        }
    }

    /// Reads the URDF file of a `{ urdf = ... }` model into the spec:
    /// `builtin:NAME` from the URDFs shipped with vservo, else the path
    /// relative to `dir` (the scenario file's folder; the current folder
    /// when `None`). Other models are left as they are.
    ///
    /// Errors: the reason, for the key `robot.model.urdf`.
    pub fn load_files(&mut self, dir: Option<&std::path::Path>) -> Result<(), String> {
        let ArmSpec::Urdf { urdf, text, .. } = self else { return Ok(()) };
        if let Some(name) = urdf.strip_prefix("builtin:") {
            let t = super::super::builtin::urdf(name).ok_or_else(|| {
                format!(
                    "no built-in URDF `{name}` (built in: {})",
                    super::super::builtin::URDFS.map(|(n, _)| n).join(", ")
                )
            })?;
            *text = Some(UrdfText(t.into()));
            return Ok(());
        }
        let path = match dir {
            Some(d) => d.join(&*urdf),
            None => std::path::PathBuf::from(&*urdf),
        };
        let t = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        *text = Some(UrdfText(t.into()));
        Ok(())
    }

    /// The arm: a built-in model, or the table (degrees converted to
    /// radians), each joint with its limits.
    ///
    /// Errors: those of [`crate::SerialArm::new`] (no joint, more than 8,
    /// non-finite values, limits with `min > max`) and of
    /// [`crate::robot::arm_from_urdf`].
    pub fn build(&self) -> Result<crate::SerialArm, crate::SimError> {
        use crate::SimError;
        use crate::robot::{DhJoint, JointLimit, SerialArm};
        let deg = std::f64::consts::PI / 180.0;
        match self {
            ArmSpec::Named(ArmModel::Ur5e) => Ok(SerialArm::ur5e()),
            ArmSpec::Named(ArmModel::Puma560) => Ok(SerialArm::puma560()),
            ArmSpec::Dh { dh } => {
                let joints = dh
                    .iter()
                    .map(|r| {
                        let (j, scale) = match r.kind {
                            JointKindSpec::Revolute => {
                                (DhJoint::revolute(r.a, r.alpha_deg * deg, r.d, r.theta_deg * deg), deg)
                            }
                            JointKindSpec::Prismatic => {
                                (DhJoint::prismatic(r.a, r.alpha_deg * deg, r.theta_deg * deg, r.d), 1.0)
                            }
                        };
                        match r.limits {
                            Some([lo, hi]) => Ok(j.with_limit(JointLimit::new(lo * scale, hi * scale)?)),
                            None => Ok(j),
                        }
                    })
                    .collect::<Result<Vec<_>, crate::SimError>>()?;
                SerialArm::new("DH arm", &joints)
            }
            ArmSpec::Urdf { base, tip, text: Some(text), .. } => crate::robot::arm_from_urdf(&text.0, base, tip),
            ArmSpec::Urdf { .. } => {
                // Built in code, never loaded: read it now (current folder).
                let mut loaded = self.clone();
                loaded.load_files(None).map_err(|_| SimError::InvalidParameter {
                    what: "URDF arm",
                    reason: "the URDF file cannot be read (paths are relative to the scenario file's folder)",
                })?;
                loaded.build()
            }
        }
    }

    /// [`build`](Self::build), then the joints set to `q0` (° for revolute
    /// joints, m for prismatic ones, the scenario's units) and, when
    /// given, the speed limits (°/s or m/s).
    ///
    /// Errors: those of [`build`](Self::build), a wrong count or a value
    /// outside the joint limits.
    pub fn build_at(&self, q0: &[f64], speeds: Option<&[f64]>) -> Result<crate::SerialArm, crate::SimError> {
        let mut arm = self.build()?;
        let si = |values: &[f64], arm: &crate::SerialArm| -> Vec<f64> {
            values
                .iter()
                .zip(arm.joints())
                .map(|(v, j)| if j.kind() == crate::robot::JointKind::Prismatic { *v } else { v.to_radians() })
                .collect()
        };
        if let Some(v) = speeds {
            let v = si(v, &arm);
            arm.set_max_velocities(&v)?;
        }
        let q = si(q0, &arm);
        use crate::robot::Robot;
        arm.set_joint_positions(&q)?;
        Ok(arm)
    }
}
