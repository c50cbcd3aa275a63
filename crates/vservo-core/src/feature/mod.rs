//! Visual features `s` and their interaction matrices `L_s`, with
//! `ṡ = L_s v` for the camera screw `v = (v, ω)` expressed in the camera
//! frame (seed 000, "The interaction matrix").
//!
//! Every family is a plain value type built either from measurements (what
//! a tracker gives, plus a depth estimate where `L_s` needs one) or from the
//! matching 3D primitive seen from a pose `c_m_o` (for simulation). Each
//! implements [`VisualFeature`], the object-safe interface a control task
//! stacks; each also offers typed, fixed-size accessors for direct use.
//!
//! The catalogue, with sources and the test proving each matrix, is in
//! `docs/features.md`.

mod cylinder;
mod ellipse;
mod estimated;
mod generic;
mod line;
mod line_relations;
mod moments;
mod omni;
mod pixel;
mod point;
mod polar;
mod polar_signature;
mod pose3d;
mod segment;
mod sphere;
mod stereo;
mod vanishing_point;

pub use cylinder::*;
pub use ellipse::*;
pub use estimated::*;
pub use generic::*;
pub use line::*;
pub use line_relations::*;
pub use moments::*;
pub use omni::*;
pub use pixel::*;
pub use point::PointFeature;
pub use polar::*;
pub use polar_signature::*;
pub use pose3d::{DepthFeature, Point3dFeature, ThetaUFeature, ThetaUKind, TranslationFeature, TranslationKind};
pub use segment::*;
pub use sphere::*;
pub use stereo::*;
pub use vanishing_point::*;

use nalgebra::{Dyn, MatrixViewMut, U1, U6};

/// A mutable `k x 6` view into a caller-owned interaction-matrix buffer.
/// Features write their rows into it without allocating.
pub type InteractionViewMut<'a> = MatrixViewMut<'a, f64, Dyn, U6, U1, Dyn>;

/// The common interface of all visual features, used by control tasks.
///
/// Implementations write into caller-owned buffers so that a control
/// iteration performs no heap allocation.
pub trait VisualFeature {
    /// Number of components `k` of `s`.
    fn dim(&self) -> usize;

    /// Writes the current value `s` into `out` (`out.len() == dim()`).
    fn value(&self, out: &mut [f64]);

    /// Writes the interaction matrix `L_s` (`dim() x 6`) into `out`.
    fn interaction(&self, out: InteractionViewMut<'_>);

    /// True when component `i` is an angle (radians): its error is wrapped
    /// to `(−π, π]` and its numerical derivative is taken modulo `2π`.
    fn is_angle(&self, _i: usize) -> bool {
        false
    }

    /// Short names of the components, used in reports and CSV headers
    /// (for instance `["x", "y"]`). May be shorter than [`dim`](Self::dim)
    /// for features of unbounded size: [`component_name`](Self::component_name)
    /// names every component.
    fn component_names(&self) -> &'static [&'static str];

    /// The name of component `i`: by default entry `i` of
    /// [`component_names`](Self::component_names) (empty past its end).
    /// Features of any size override it (a [`GenericFeature`] names its
    /// components `s0`, `s1`, ... `s{k−1}` for every `k`).
    fn component_name(&self, i: usize) -> ComponentName {
        ComponentName::word(self.component_names().get(i).copied().unwrap_or(""))
    }

    /// Writes the error `s − s*` into `out`, given the desired value `s*`
    /// (`desired.len() == out.len() == dim()`). Angle components are
    /// wrapped to `(−π, π]`. Families whose error is not a plain difference
    /// (θu of `c*R_c` has `s* = 0` by construction) override this.
    fn error(&self, desired: &[f64], out: &mut [f64]) {
        self.value(out);
        subtract_desired(out, desired, |i| self.is_angle(i));
    }
}

/// `out ← out − desired`, with the components for which `is_angle` holds
/// wrapped to `(−π, π]`: the plain error of [`VisualFeature::error`].
fn subtract_desired(out: &mut [f64], desired: &[f64], is_angle: impl Fn(usize) -> bool) {
    for (i, (o, d)) in out.iter_mut().zip(desired).enumerate() {
        *o -= d;
        if is_angle(i) {
            *o = wrap_angle(*o);
        }
    }
}

/// The name of one component of a feature, for reports and CSV headers: a
/// fixed word (`"x"`, `"theta"`) or a prefix followed by an index
/// (`"s40"`), so that features of any size are named without a table.
/// Displays as the word, or the prefix then the index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComponentName {
    base: &'static str,
    index: Option<usize>,
}

impl ComponentName {
    /// A fixed word.
    pub const fn word(word: &'static str) -> Self {
        Self { base: word, index: None }
    }

    /// `prefix` followed by `index` (`indexed("s", 40)` displays `s40`).
    pub const fn indexed(prefix: &'static str, index: usize) -> Self {
        Self { base: prefix, index: Some(index) }
    }

    /// The word, or the prefix of an indexed name.
    pub const fn base(&self) -> &'static str {
        self.base
    }

    /// The index of an indexed name.
    pub const fn index(&self) -> Option<usize> {
        self.index
    }
}

impl core::fmt::Display for ComponentName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.index {
            None => f.pad(self.base),
            Some(i) => f.pad(&format!("{}{i}", self.base)),
        }
    }
}

/// The size `K` of a [`FixedFeature`] as a type: implemented for
/// `nalgebra::Const<K>`, whose associated types are `[f64; K]`,
/// `SMatrix<f64, K, 6>` and `[&'static str; K]`. (Stable Rust cannot write
/// `[f64; Self::K]` in a trait, hence this indirection.)
pub trait FixedDim: 'static {
    /// The number of components `K`.
    const K: usize;
    /// `[f64; K]`: the value `s`.
    type Values: AsRef<[f64]>;
    /// `SMatrix<f64, K, 6>`: the interaction matrix `L_s`.
    type Matrix;
    /// `[&'static str; K]`: the component names.
    type Names: AsRef<[&'static str]> + 'static;
    /// Copies `L_s` into a `K x 6` view.
    fn write_matrix(m: &Self::Matrix, out: InteractionViewMut<'_>);
}

impl<const K: usize> FixedDim for nalgebra::Const<K> {
    const K: usize = K;
    type Values = [f64; K];
    type Matrix = nalgebra::SMatrix<f64, K, 6>;
    type Names = [&'static str; K];
    fn write_matrix(m: &Self::Matrix, out: InteractionViewMut<'_>) {
        write_rows(m, out);
    }
}

/// A feature with a number of components `K` fixed by its type (an image
/// point: 2, an ellipse: 5, the six moment features: 6...). Implementing
/// it gives [`VisualFeature`] by a blanket impl: `dim() = K`, `value` from
/// [`values`](Self::values), `interaction` from
/// [`interaction_matrix`](Self::interaction_matrix), the names from
/// [`names`](Self::names), angles and error from the two provided methods.
///
/// ```
/// use nalgebra::{Const, SMatrix};
/// use vservo_core::feature::{FixedFeature, VisualFeature};
/// /// The depth Z of a point as a feature: Ż = −v_z − Y ω_x + X ω_y.
/// struct Depth { x: f64, y: f64, z: f64 }
/// impl FixedFeature for Depth {
///     type Dim = Const<1>;
///     fn values(&self) -> [f64; 1] { [self.z] }
///     fn interaction_matrix(&self) -> SMatrix<f64, 1, 6> {
///         SMatrix::<f64, 1, 6>::new(0.0, 0.0, -1.0, -self.y, self.x, 0.0)
///     }
///     fn names(&self) -> &'static [&'static str; 1] { &["Z"] }
/// }
/// let d = Depth { x: 0.1, y: 0.2, z: 1.0 };
/// assert_eq!(d.dim(), 1);
/// assert_eq!(d.component_names(), &["Z"]);
/// ```
pub trait FixedFeature {
    /// `nalgebra::Const<K>`, `K` the number of components.
    type Dim: FixedDim;

    /// The value `s` (`K` values).
    fn values(&self) -> <Self::Dim as FixedDim>::Values;

    /// The interaction matrix `L_s` (`K x 6`, camera screw `(v, ω)` in the
    /// camera frame).
    fn interaction_matrix(&self) -> <Self::Dim as FixedDim>::Matrix;

    /// The `K` component names.
    fn names(&self) -> &'static <Self::Dim as FixedDim>::Names;

    /// True when component `i` is an angle (see [`VisualFeature::is_angle`]).
    fn is_angle_component(&self, _i: usize) -> bool {
        false
    }

    /// The error `s − s*` (see [`VisualFeature::error`]); by default the
    /// difference with the angle components wrapped to `(−π, π]`.
    fn error_values(&self, desired: &[f64], out: &mut [f64]) {
        let k = <Self::Dim as FixedDim>::K;
        out[..k].copy_from_slice(self.values().as_ref());
        subtract_desired(out, desired, |i| self.is_angle_component(i));
    }
}

impl<T: FixedFeature> VisualFeature for T {
    fn dim(&self) -> usize {
        <T::Dim as FixedDim>::K
    }
    fn value(&self, out: &mut [f64]) {
        out[..<T::Dim as FixedDim>::K].copy_from_slice(FixedFeature::values(self).as_ref());
    }
    fn interaction(&self, out: InteractionViewMut<'_>) {
        <T::Dim as FixedDim>::write_matrix(&FixedFeature::interaction_matrix(self), out);
    }
    fn is_angle(&self, i: usize) -> bool {
        self.is_angle_component(i)
    }
    fn component_names(&self) -> &'static [&'static str] {
        self.names().as_ref()
    }
    fn error(&self, desired: &[f64], out: &mut [f64]) {
        self.error_values(desired, out)
    }
}

/// Wraps an angle (rad) to `(−π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::PI;
    if !a.is_finite() {
        return a;
    }
    let mut r = a % (2.0 * PI);
    if r <= -PI {
        r += 2.0 * PI;
    } else if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// Writes a fixed-size matrix into an interaction view (row-by-row copy).
pub(crate) fn write_rows<const R: usize>(src: &nalgebra::SMatrix<f64, R, 6>, mut out: InteractionViewMut<'_>) {
    out.copy_from(src);
}

/// Helper for implementations and users: views rows `rows` of a full
/// `k x 6` dynamic matrix as an [`InteractionViewMut`].
///
/// Panics if `m` has not 6 columns or fewer than `start + count` rows
/// (a programming error, not a user input).
#[inline]
pub fn rows_mut(m: &mut nalgebra::DMatrix<f64>, start: usize, count: usize) -> InteractionViewMut<'_> {
    m.generic_view_mut((start, 0), (Dyn(count), U6))
}

/// Interaction matrix of a 2D image point `(x, y)` in normalised
/// coordinates with depth `Z` (m), seed 000 "2D visual features: image
/// point coordinates":
///
/// ```text
/// L_x = [ −1/Z   0    x/Z   xy     −(1+x²)   y ]
///       [  0   −1/Z   y/Z   1+y²   −xy      −x ]
/// ```
///
/// This is the building block of most other families; `inv_z = 1/Z`.
#[inline]
pub fn point_interaction(x: f64, y: f64, inv_z: f64) -> nalgebra::SMatrix<f64, 2, 6> {
    nalgebra::SMatrix::<f64, 2, 6>::new(
        -inv_z,
        0.0,
        x * inv_z,
        x * y,
        -(1.0 + x * x),
        y,
        0.0,
        -inv_z,
        y * inv_z,
        1.0 + y * y,
        -x * y,
        -x,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn wrap_angle_range() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(-7.0 * PI / 2.0) - PI / 2.0).abs() < 1e-14);
        assert_eq!(wrap_angle(0.25), 0.25);
        assert!(wrap_angle(f64::NAN).is_nan());
    }
}
