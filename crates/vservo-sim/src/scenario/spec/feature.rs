//! `[[feature]]`: the visual feature families and their keys.

use serde::{Deserialize, Deserializer, Serialize, Serializer, de};
use std::fmt;

/// Feature kinds (the `kind` of a [`FeatureFamily`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeatureKind {
    /// One image point `(x, y)` per point of a `points` target.
    Point,
    /// One image point in pixels `(u, v)` per point.
    PixelPoint,
    /// One polar point `(ρ, θ)` per point.
    Polar,
    /// One 3D point `X` (camera frame) per point.
    Point3d,
    /// `log(Z/Z*)` of one point of a `points` target (`point` index).
    Depth,
    /// One segment feature per segment of a `segments` target.
    Segment,
    /// One line `(ρ, θ)` per line of a `lines` target.
    Line,
    /// The vanishing point of two lines of a `lines` target.
    VanishingPoint,
    /// The signed distance `d` of a point of a `points` target to a line of
    /// a `lines` target.
    PointLineDistance,
    /// The angle `θa − θb` between two lines of a `lines` target.
    LineAngle,
    /// One point of a `points` target seen by a rig of rigidly attached
    /// cameras: `(x0, y0, x1, y1, ...)`.
    MultiCameraPoint,
    /// The ellipse `(xg, yg, n20, n11, n02)` of a `circle` or `sphere`.
    Ellipse,
    /// The sphere feature `(xg, yg, a)` of a `sphere`.
    Sphere,
    /// The two limb lines of a `cylinder`.
    Cylinder,
    /// Six moment features `(xn, yn, an, r1, r2, α)` of a `polygon` (region
    /// moments) or a `points` target (discrete moments); `(r1, r2)` is
    /// `(sx, sy)` or `(px, py)` after `invariants`.
    Moments,
    /// The first Fourier coefficients `(a0, a1, b1, …, aK, bK)` of the polar
    /// signature `ρ(θ)` of a `polygon` about its centre of gravity.
    PolarSignature,
    /// A translation from the pose: `translation = "cd_t_c" | "c_t_cd" | "c_t_o"`.
    Translation,
    /// θu of a rotation from the pose: `rotation = "cd_R_c" | "c_R_cd"`.
    ThetaU,
}

/// Which depth a point feature's interaction matrix uses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DepthSpec {
    /// The true current depth `Z` (default).
    #[default]
    Current,
    /// The desired depth `Z*`.
    Desired,
    /// A constant guess (m).
    Constant(f64),
}

impl Serialize for DepthSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Self::Current => s.serialize_str("current"),
            Self::Desired => s.serialize_str("desired"),
            Self::Constant(z) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("constant", z)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for DepthSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = DepthSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(r#""current", "desired" or { constant = Z } (m)"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<DepthSpec, E> {
                match v {
                    "current" => Ok(DepthSpec::Current),
                    "desired" => Ok(DepthSpec::Desired),
                    _ => Err(E::unknown_variant(v, &["current", "desired", "{ constant = Z }"])),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<DepthSpec, A::Error> {
                let key: String = map.next_key()?.ok_or_else(|| de::Error::missing_field("constant"))?;
                if key != "constant" {
                    return Err(de::Error::unknown_field(&key, &["constant"]));
                }
                let z: f64 = map.next_value()?;
                if map.next_key::<String>()?.is_some() {
                    return Err(de::Error::custom("depth table takes only `constant`"));
                }
                Ok(DepthSpec::Constant(z))
            }
        }
        d.deserialize_any(V)
    }
}

/// The segment parametrisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SegmentParamSpec {
    /// `(xc, yc, l, α)`.
    #[default]
    CentreLengthAngle,
    /// `(xc/l, yc/l, 1/l, α)`.
    Normalized,
}

/// The moment invariants used for `ωx, ωy`: `"symmetric"`,
/// `"non-symmetric"`, or two of Tahri & Chaumette's `c1 … c10` as
/// `["c4", "c6"]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InvariantsSpec {
    /// `(Px, Py)`, for non-symmetric objects.
    NonSymmetric,
    /// `(Sx, Sy)`, for centrally symmetric objects (default).
    #[default]
    Symmetric,
    /// Two invariants `(c_a, c_b)` of `c1 … c10`.
    Pair(vservo_core::feature::CInvariant, vservo_core::feature::CInvariant),
}

impl InvariantsSpec {
    /// The core choice it stands for.
    pub fn choice(self) -> vservo_core::feature::InvariantChoice {
        use vservo_core::feature::InvariantChoice;
        match self {
            InvariantsSpec::NonSymmetric => InvariantChoice::NonSymmetric,
            InvariantsSpec::Symmetric => InvariantChoice::Symmetric,
            InvariantsSpec::Pair(a, b) => InvariantChoice::Pair(a, b),
        }
    }
}

const INVARIANT_WORDS: &[&str] = &["non-symmetric", "symmetric"];

impl Serialize for InvariantsSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            InvariantsSpec::NonSymmetric => s.serialize_str("non-symmetric"),
            InvariantsSpec::Symmetric => s.serialize_str("symmetric"),
            InvariantsSpec::Pair(a, b) => [a.name(), b.name()].serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for InvariantsSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = InvariantsSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"symmetric\", \"non-symmetric\" or two names among c1 … c10, like [\"c4\", \"c6\"]")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "non-symmetric" => Ok(InvariantsSpec::NonSymmetric),
                    "symmetric" => Ok(InvariantsSpec::Symmetric),
                    _ => Err(E::unknown_variant(v, INVARIANT_WORDS)),
                }
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut names = [vservo_core::feature::CInvariant::C1; 2];
                for (i, slot) in names.iter_mut().enumerate() {
                    let name: String = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                    *slot = vservo_core::feature::CInvariant::from_name(&name).ok_or_else(|| {
                        de::Error::custom(format!("unknown invariant `{name}`, expected one of c1 … c10"))
                    })?;
                }
                if seq.next_element::<String>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(InvariantsSpec::Pair(names[0], names[1]))
            }
        }
        d.deserialize_any(V)
    }
}

/// Translation feature kinds (`translation = ...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TranslationSpec {
    /// `cd_t_c`: position of the camera in the desired camera frame.
    #[serde(rename = "cd_t_c")]
    CdTc,
    /// `c_t_cd`: position of the desired camera in the camera frame.
    #[serde(rename = "c_t_cd")]
    CTcd,
    /// `c_t_o`: position of the object in the camera frame.
    #[serde(rename = "c_t_o")]
    CTo,
}

/// Rotation feature kinds (`rotation = ...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RotationSpec {
    /// θu of `cd_R_c`.
    #[serde(rename = "cd_R_c")]
    CdRc,
    /// θu of `c_R_cd`.
    #[serde(rename = "c_R_cd")]
    CRcd,
}

/// `[[feature]]`: one feature family applied to one target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    /// Index of the target it is measured on (default 0).
    #[serde(default, skip_serializing_if = "is_zero_usize")]
    pub target: usize,
    /// Components kept in the task, by name (for instance `["x"]`);
    /// default all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub select: Option<Vec<String>>,
    /// Priority level (default 0, the highest): with features on more
    /// than one level the run solves a strict-priority stack, level `i` in
    /// the null space of levels `0 … i−1`. Levels are contiguous from 0.
    #[serde(default, skip_serializing_if = "is_zero_usize")]
    pub level: usize,
    /// The family (`kind`) and its own keys.
    #[serde(flatten)]
    pub family: FeatureFamily,
}

/// A feature family with the keys that belong to it; a key of another
/// family is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FeatureFamily {
    /// One image point `(x, y)` per point of a `points` target.
    Point {
        /// Depth used in `L`.
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
        /// The only point used (default: every point, in order).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<usize>,
    },
    /// One image point in pixels `(u, v)` per point.
    PixelPoint {
        /// Depth used in `L`.
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
        /// The only point used (default: every point, in order).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<usize>,
    },
    /// One polar point `(ρ, θ)` per point.
    Polar {
        /// Depth used in `L`.
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
        /// The only point used (default: every point, in order).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<usize>,
    },
    /// One 3D point `X` (camera frame) per point.
    Point3d {
        /// The only point used (default: every point, in order).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<usize>,
    },
    /// `log(Z/Z*)` of one point of a `points` target.
    Depth {
        /// The point (default 0).
        #[serde(default, skip_serializing_if = "is_zero_usize")]
        point: usize,
    },
    /// One segment feature per segment of a `segments` target.
    Segment {
        /// Parametrisation (default `centre-length-angle`).
        #[serde(default, skip_serializing_if = "is_default")]
        param: SegmentParamSpec,
        /// Depth of the end points used in `L`.
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
    },
    /// One line `(ρ, θ)` per line of a `lines` target.
    Line {},
    /// The vanishing point of two lines of a `lines` target (seed 000,
    /// corridor following): `(x, y)`, `(1/ρ, α)` or `(arctan 1/ρ, α)`.
    VanishingPoint {
        /// The form (default `cartesian`).
        #[serde(default, skip_serializing_if = "is_default")]
        form: vservo_core::feature::VanishingPointForm,
        /// The two lines of the target (default `[0, 1]`).
        #[serde(default = "first_two", skip_serializing_if = "is_first_two")]
        lines: [usize; 2],
    },
    /// The signed distance `d = x cos θ + y sin θ − ρ` (normalised units)
    /// of point `point` of the `points` target `target` to line `line` of
    /// the `lines` target `line_target` (seed 000, "Summary").
    PointLineDistance {
        /// Depth of the point used in `L`.
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
        /// The point of target `target` (default 0).
        #[serde(default, skip_serializing_if = "is_zero_usize")]
        point: usize,
        /// Index of the `lines` target holding the line (required).
        line_target: usize,
        /// The line of target `line_target` (default 0).
        #[serde(default, skip_serializing_if = "is_zero_usize")]
        line: usize,
    },
    /// The angle `θa − θb` (rad, wrapped to `(−π, π]`) between two lines
    /// of a `lines` target (seed 000, "Summary").
    LineAngle {
        /// The two lines `[a, b]` of the target (default `[0, 1]`).
        #[serde(default = "first_two", skip_serializing_if = "is_first_two")]
        lines: [usize; 2],
    },
    /// One point seen by the robot's camera (camera 0, the reference `c`
    /// whose screw is controlled) and by the cameras of `rig`, rigidly
    /// attached to it (seed 000, "Image point for a stereovision system"):
    /// `s = (x0, y0, x1, y1, ...)`, `L` stacks `L_xi · ci_V_c`.
    MultiCameraPoint {
        /// Depth used in each camera's block of `L` (`constant`: the same
        /// `Z` in every camera).
        #[serde(default, skip_serializing_if = "is_current_depth")]
        depth: DepthSpec,
        /// The only point used (default: every point, in order).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<usize>,
        /// The extra cameras, 1 to 7: `ci_m_c`, the pose of the reference
        /// camera in camera `i` (camera `i` sees a reference-frame point at
        /// `ci_m_c · c_p`), in any pose form.
        rig: Vec<super::PoseSpec>,
    },
    /// The ellipse `(xg, yg, n20, n11, n02)` of a `circle` or `sphere`.
    Ellipse {},
    /// The sphere feature `(xg, yg, a)` of a `sphere`.
    Sphere {},
    /// The two limb lines of a `cylinder`.
    Cylinder {},
    /// Six moment features `(xn, yn, an, r1, r2, α)` of a `polygon` (region
    /// moments) or a `points` target (discrete moments).
    Moments {
        /// `(r1, r2)`: `(sx, sy)` (default), `(px, py)`, or two of
        /// `c1 … c10` (`invariants = ["c4", "c6"]`).
        #[serde(default, skip_serializing_if = "is_default")]
        invariants: InvariantsSpec,
    },
    /// The polar signature of a `polygon` contour (seed 001, "planar
    /// object with complex shapes"; Collewet & Chaumette 2000):
    /// `(a0, a1, b1, …, aK, bK)`, the Fourier coefficients of `ρ(θ)`
    /// about the region's centre of gravity, sampled at `samples`
    /// directions. It does not see where the region is in the image: pair
    /// it with `moments` `select = ["xn", "yn"]` for a full task.
    PolarSignature {
        /// `K`, 1 to [`MAX_HARMONICS`] (default 4).
        #[serde(default = "default_harmonics", skip_serializing_if = "is_default_harmonics")]
        harmonics: usize,
        /// `N` directions, more than `2K` (no aliasing) and at most
        /// [`MAX_SIGNATURE_SAMPLES`] (default 64).
        #[serde(default = "default_signature_samples", skip_serializing_if = "is_default_signature_samples")]
        samples: usize,
    },
    /// A translation from the pose.
    Translation {
        /// Which translation.
        translation: TranslationSpec,
    },
    /// θu of a rotation from the pose.
    ThetaU {
        /// Which rotation.
        rotation: RotationSpec,
    },
}

impl FeatureFamily {
    /// Its kind.
    pub fn kind(&self) -> FeatureKind {
        match self {
            FeatureFamily::Point { .. } => FeatureKind::Point,
            FeatureFamily::PixelPoint { .. } => FeatureKind::PixelPoint,
            FeatureFamily::Polar { .. } => FeatureKind::Polar,
            FeatureFamily::Point3d { .. } => FeatureKind::Point3d,
            FeatureFamily::Depth { .. } => FeatureKind::Depth,
            FeatureFamily::Segment { .. } => FeatureKind::Segment,
            FeatureFamily::Line {} => FeatureKind::Line,
            FeatureFamily::VanishingPoint { .. } => FeatureKind::VanishingPoint,
            FeatureFamily::PointLineDistance { .. } => FeatureKind::PointLineDistance,
            FeatureFamily::LineAngle { .. } => FeatureKind::LineAngle,
            FeatureFamily::MultiCameraPoint { .. } => FeatureKind::MultiCameraPoint,
            FeatureFamily::Ellipse {} => FeatureKind::Ellipse,
            FeatureFamily::Sphere {} => FeatureKind::Sphere,
            FeatureFamily::Cylinder {} => FeatureKind::Cylinder,
            FeatureFamily::Moments { .. } => FeatureKind::Moments,
            FeatureFamily::PolarSignature { .. } => FeatureKind::PolarSignature,
            FeatureFamily::Translation { .. } => FeatureKind::Translation,
            FeatureFamily::ThetaU { .. } => FeatureKind::ThetaU,
        }
    }

    /// The depth choice of the families that have one.
    pub fn depth(&self) -> DepthSpec {
        match self {
            FeatureFamily::Point { depth, .. }
            | FeatureFamily::PixelPoint { depth, .. }
            | FeatureFamily::Polar { depth, .. }
            | FeatureFamily::Segment { depth, .. }
            | FeatureFamily::PointLineDistance { depth, .. }
            | FeatureFamily::MultiCameraPoint { depth, .. } => *depth,
            _ => DepthSpec::Current,
        }
    }

    /// The point index of the families that take one (`None`: every point).
    pub fn point(&self) -> Option<usize> {
        match self {
            FeatureFamily::Point { point, .. }
            | FeatureFamily::PixelPoint { point, .. }
            | FeatureFamily::Polar { point, .. }
            | FeatureFamily::Point3d { point }
            | FeatureFamily::MultiCameraPoint { point, .. } => *point,
            FeatureFamily::Depth { point } | FeatureFamily::PointLineDistance { point, .. } => Some(*point),
            _ => None,
        }
    }
}

impl FeatureSpec {
    /// The kind of its family.
    pub fn kind(&self) -> FeatureKind {
        self.family.kind()
    }
}

fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
}

/// The most harmonics a `polar-signature` feature takes.
pub const MAX_HARMONICS: usize = 8;
/// The most directions a `polar-signature` feature samples.
pub const MAX_SIGNATURE_SAMPLES: usize = 1024;

fn default_harmonics() -> usize {
    4
}

fn is_default_harmonics(k: &usize) -> bool {
    *k == default_harmonics()
}

fn default_signature_samples() -> usize {
    64
}

fn is_default_signature_samples(n: &usize) -> bool {
    *n == default_signature_samples()
}

fn first_two() -> [usize; 2] {
    [0, 1]
}

fn is_first_two(l: &[usize; 2]) -> bool {
    *l == [0, 1]
}

fn is_zero_usize(x: &usize) -> bool {
    *x == 0
}

fn is_current_depth(d: &DepthSpec) -> bool {
    *d == DepthSpec::Current
}
