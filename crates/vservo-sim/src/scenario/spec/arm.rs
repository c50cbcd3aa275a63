//! `[robot] model`: a built-in arm by name, or any serial arm from its
//! Denavit–Hartenberg table.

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
}

/// `{ dh = [...] }` (the table form, read on its own for its errors).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhTable {
    dh: Vec<DhRowSpec>,
}

impl<'de> Deserialize<'de> for ArmSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ArmSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an arm model `ur5e` or `puma560`, or a DH table `{ dh = [ { a, alpha_deg, d }, ... ] }`")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ArmSpec, E> {
                match v {
                    "ur5e" => Ok(ArmSpec::Named(ArmModel::Ur5e)),
                    "puma560" => Ok(ArmSpec::Named(ArmModel::Puma560)),
                    other => Err(E::unknown_variant(other, &["ur5e", "puma560"])),
                }
            }
            fn visit_map<M: serde::de::MapAccess<'de>>(self, map: M) -> Result<ArmSpec, M::Error> {
                let t = DhTable::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(ArmSpec::Dh { dh: t.dh })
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
        }
    }

    /// The arm: a built-in model, or the table (degrees converted to
    /// radians), each joint with its limits.
    ///
    /// Errors: those of [`crate::SerialArm::new`] (no joint, more than 8,
    /// non-finite values, limits with `min > max`).
    pub fn build(&self) -> Result<crate::SerialArm, crate::SimError> {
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
        }
    }
}
