//! The task: a stack of visual features with their desired values, the
//! error `e = s − s*` and the interaction matrices `L_s`, `L_s*`, in
//! buffers reused from one iteration to the next.

use super::Selection;
use crate::{
    Error, Result,
    feature::{ComponentName, VisualFeature, rows_mut, wrap_angle},
};
use nalgebra::{DMatrix, DMatrixView, Dim, Matrix, RawStorage};

/// Where one pushed feature sits in a [`Task`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskEntry {
    /// First row of the feature's selected components in the task.
    pub start: usize,
    /// Number of selected components (rows).
    pub len: usize,
    /// Whether `L_s*` is known for this entry (it was pushed with a desired
    /// feature, not with desired values only).
    pub has_desired_interaction: bool,
}

/// The visual task of seed 000, "Visual task function": the stacked
/// features `s` (`k` components) of any families, their desired values
/// `s*`, the error `s − s*` (angles wrapped to `(−π, π]`), the current
/// interaction matrix `L_s` and, when known, the desired one `L_s*`
/// (`k x 6` each, camera frame).
///
/// The task function regulated by the control laws is `e = C (s − s*)`
/// with `C = I` (so `e = s − s*`); for `k > 6` the laws use the equivalent
/// `C = L̂⁺` form `v = −λ L̂⁺ (s − s*)` of the seed's "In practice" slide.
///
/// A task is rebuilt every iteration without allocating once its buffers
/// have grown to the largest size seen:
///
/// ```
/// use vservo_core::{Pose, control::{Selection, Task}, feature::PointFeature};
/// use nalgebra::{Point3, Vector3};
/// let c_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0, 0.0, 10.0]);
/// let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.75));
/// let o_p = Point3::new(0.1, 0.1, 0.0);
/// let mut task = Task::with_capacity(8);
/// task.clear();
/// let s = PointFeature::from_object_point(&c_m_o, &o_p)?;
/// let s_star = PointFeature::from_object_point(&cd_m_o, &o_p)?;
/// task.push(&s, &s_star, Selection::all())?;
/// task.push(&s, &s_star, Selection::only(&[0]))?; // x only
/// assert_eq!(task.dim(), 3);
/// assert_eq!(task.interaction().shape(), (3, 6));
/// # Ok::<(), vservo_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Task {
    rows: usize,
    s: Vec<f64>,
    s_star: Vec<f64>,
    e: Vec<f64>,
    l: DMatrix<f64>,
    l_star: DMatrix<f64>,
    l_supplied: DMatrix<f64>,
    supplied: bool,
    angle: Vec<bool>,
    names: Vec<&'static str>,
    labels: Vec<ComponentName>,
    entries: Vec<TaskEntry>,
    sc_value: Vec<f64>,
    sc_desired: Vec<f64>,
    sc_error: Vec<f64>,
    sc_l: DMatrix<f64>,
    sc_l_star: DMatrix<f64>,
    /// Extra control columns `E` (`k x m` in the top-left corner), see
    /// [`set_extra_columns`](Self::set_extra_columns).
    pub(super) extra: DMatrix<f64>,
    pub(super) extra_cols: usize,
}

impl Default for Task {
    fn default() -> Self {
        Self::new()
    }
}

fn grow_rows(m: &mut DMatrix<f64>, rows: usize) {
    if m.nrows() < rows {
        let old = core::mem::replace(m, DMatrix::zeros(0, 6));
        *m = old.resize_vertically(rows, 0.0);
    }
}

impl Task {
    /// An empty task; buffers grow at the first pushes.
    pub fn new() -> Self {
        Self::with_capacity(0)
    }

    /// An empty task with room for `rows` feature components, so that even
    /// the first iteration does not allocate for up to that many rows.
    pub fn with_capacity(rows: usize) -> Self {
        let mut t = Self {
            rows: 0,
            s: Vec::new(),
            s_star: Vec::new(),
            e: Vec::new(),
            l: DMatrix::zeros(0, 6),
            l_star: DMatrix::zeros(0, 6),
            l_supplied: DMatrix::zeros(0, 6),
            supplied: false,
            angle: Vec::new(),
            names: Vec::new(),
            labels: Vec::new(),
            entries: Vec::with_capacity(8),
            sc_value: Vec::new(),
            sc_desired: Vec::new(),
            sc_error: Vec::new(),
            sc_l: DMatrix::zeros(0, 6),
            sc_l_star: DMatrix::zeros(0, 6),
            extra: DMatrix::zeros(0, 0),
            extra_cols: 0,
        };
        t.reserve(rows);
        t.reserve_scratch(rows.min(64));
        t
    }

    #[inline]
    fn reserve(&mut self, rows: usize) {
        if self.s.len() < rows {
            self.grow(rows);
        }
    }

    #[cold]
    fn grow(&mut self, rows: usize) {
        let cap = rows.max(2 * self.s.len());
        self.s.resize(cap, 0.0);
        self.s_star.resize(cap, 0.0);
        self.e.resize(cap, 0.0);
        self.angle.resize(cap, false);
        self.names.resize(cap, "");
        self.labels.resize(cap, ComponentName::word(""));
        grow_rows(&mut self.l, cap);
        grow_rows(&mut self.l_star, cap);
        grow_rows(&mut self.l_supplied, cap);
    }

    fn reserve_scratch(&mut self, dim: usize) {
        if self.sc_value.len() < dim {
            self.sc_value.resize(dim, 0.0);
            self.sc_desired.resize(dim, 0.0);
            self.sc_error.resize(dim, 0.0);
        }
        grow_rows(&mut self.sc_l, dim);
        grow_rows(&mut self.sc_l_star, dim);
    }

    /// Removes every feature (keeps the buffers), and forgets a supplied
    /// interaction matrix and the extra control columns. Call at the start
    /// of each iteration.
    pub fn clear(&mut self) {
        self.rows = 0;
        self.supplied = false;
        self.extra_cols = 0;
        self.entries.clear();
    }

    /// Appends the selected components of `current`, with the desired
    /// feature `desired` (same family and dimension): `s`, `s*`,
    /// `s − s*` by [`VisualFeature::error`] (angles wrapped), `L_s` and
    /// `L_s*`.
    ///
    /// Errors: [`Error::DimensionMismatch`] if the two features differ in
    /// dimension; [`Error::NonFinite`] if a value or an interaction entry
    /// is not finite (the task is then left as before the call).
    pub fn push<F, D>(&mut self, current: &F, desired: &D, selection: Selection) -> Result<()>
    where
        F: VisualFeature + ?Sized,
        D: VisualFeature + ?Sized,
    {
        let d = current.dim();
        if desired.dim() != d {
            return Err(Error::DimensionMismatch {
                what: "desired feature dimension",
                expected: d,
                got: desired.dim(),
            });
        }
        if selection.count(d) == d {
            // Every component: written straight into the task's rows.
            let start = self.rows;
            self.reserve(start + d);
            desired.value(&mut self.s_star[start..start + d]);
            desired.interaction(rows_mut(&mut self.l_star, start, d));
            return self.push_rows(current, true);
        }
        self.reserve_scratch(d);
        desired.value(&mut self.sc_desired[..d]);
        desired.interaction(rows_mut(&mut self.sc_l_star, 0, d));
        self.push_scratch(current, selection, true)
    }

    /// Appends the selected components of `current` with desired values
    /// only (`desired` has the full dimension of `current`, selected or
    /// not). `L_s*` is then unknown for these rows: asking for it
    /// ([`desired_interaction`](Self::desired_interaction), or the
    /// `Desired`/`Mean` interaction choices) is an error.
    ///
    /// Errors as [`push`](Self::push).
    pub fn push_values<F>(&mut self, current: &F, desired: &[f64], selection: Selection) -> Result<()>
    where
        F: VisualFeature + ?Sized,
    {
        let d = current.dim();
        if desired.len() != d {
            return Err(Error::DimensionMismatch { what: "desired values", expected: d, got: desired.len() });
        }
        if selection.count(d) == d {
            let start = self.rows;
            self.reserve(start + d);
            self.s_star[start..start + d].copy_from_slice(desired);
            return self.push_rows(current, false);
        }
        self.reserve_scratch(d);
        self.sc_desired[..d].copy_from_slice(desired);
        self.push_scratch(current, selection, false)
    }

    /// [`push_scratch`](Self::push_scratch) for a selection of every
    /// component, without the scratch copies: `s*` (and `L_s*` when
    /// `with_l_star`) are already in rows `k..k + d` of the task, past its
    /// visible end; the rows become visible only once checked finite, so an
    /// error leaves the task as before the call.
    fn push_rows<F>(&mut self, current: &F, with_l_star: bool) -> Result<()>
    where
        F: VisualFeature + ?Sized,
    {
        let d = current.dim();
        let (start, end) = (self.rows, self.rows + d);
        current.value(&mut self.s[start..end]);
        current.error(&self.s_star[start..end], &mut self.e[start..end]);
        current.interaction(rows_mut(&mut self.l, start, d));
        let cap = self.l.nrows();
        if !with_l_star {
            for c in 0..6 {
                self.l_star.as_mut_slice()[c * cap + start..c * cap + end].fill(0.0);
            }
        }
        // Σ x·0 is 0 exactly when every x is finite (∞·0 and NaN give NaN):
        // one branch-free pass instead of a test per entry.
        let zero = |acc: f64, v: &[f64]| v.iter().fold(acc, |a, x| a + x * 0.0);
        let mut acc = zero(zero(zero(0.0, &self.s[start..end]), &self.s_star[start..end]), &self.e[start..end]);
        for c in 0..6 {
            acc = zero(acc, &self.l.as_slice()[c * cap + start..c * cap + end]);
            if with_l_star {
                acc = zero(acc, &self.l_star.as_slice()[c * cap + start..c * cap + end]);
            }
        }
        if acc != 0.0 {
            return Err(Error::NonFinite { what: "feature value, error or interaction matrix" });
        }
        let names = current.component_names();
        for (i, r) in (start..end).enumerate() {
            self.angle[r] = current.is_angle(i);
            self.names[r] = names.get(i).copied().unwrap_or("");
            self.labels[r] = current.component_name(i);
        }
        self.rows = end;
        self.supplied = false;
        self.extra_cols = 0;
        self.entries.push(TaskEntry { start, len: d, has_desired_interaction: with_l_star });
        Ok(())
    }

    fn push_scratch<F>(&mut self, current: &F, selection: Selection, with_l_star: bool) -> Result<()>
    where
        F: VisualFeature + ?Sized,
    {
        let d = current.dim();
        current.value(&mut self.sc_value[..d]);
        current.error(&self.sc_desired[..d], &mut self.sc_error[..d]);
        current.interaction(rows_mut(&mut self.sc_l, 0, d));
        let names = current.component_names();
        let count = selection.count(d);
        self.reserve(self.rows + count);
        let start = self.rows;
        let mut r = start;
        for i in (0..d).filter(|&i| selection.contains(i)) {
            let finite = self.sc_value[i].is_finite()
                && self.sc_desired[i].is_finite()
                && self.sc_error[i].is_finite()
                && (0..6).all(|c| self.sc_l[(i, c)].is_finite())
                && (!with_l_star || (0..6).all(|c| self.sc_l_star[(i, c)].is_finite()));
            if !finite {
                return Err(Error::NonFinite { what: "feature value, error or interaction matrix" });
            }
            self.s[r] = self.sc_value[i];
            self.s_star[r] = self.sc_desired[i];
            self.e[r] = self.sc_error[i];
            self.angle[r] = current.is_angle(i);
            self.names[r] = names.get(i).copied().unwrap_or("");
            self.labels[r] = current.component_name(i);
            for c in 0..6 {
                self.l[(r, c)] = self.sc_l[(i, c)];
                self.l_star[(r, c)] = if with_l_star { self.sc_l_star[(i, c)] } else { 0.0 };
            }
            r += 1;
        }
        self.rows = r;
        self.supplied = false;
        self.extra_cols = 0;
        self.entries.push(TaskEntry { start, len: count, has_desired_interaction: with_l_star });
        Ok(())
    }

    /// Number of rows `k` (selected components) of the task.
    pub fn dim(&self) -> usize {
        self.rows
    }

    /// True when the task has no row.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The pushed features, in order.
    pub fn entries(&self) -> &[TaskEntry] {
        &self.entries
    }

    /// The current feature values `s` (`k`).
    pub fn values(&self) -> &[f64] {
        &self.s[..self.rows]
    }

    /// The desired feature values `s*` (`k`).
    pub fn desired_values(&self) -> &[f64] {
        &self.s_star[..self.rows]
    }

    /// The error `s − s*` (`k`), angle components wrapped to `(−π, π]`.
    pub fn error(&self) -> &[f64] {
        &self.e[..self.rows]
    }

    /// The Euclidean norm `‖s − s*‖`.
    pub fn error_norm(&self) -> f64 {
        self.error().iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// True when row `i` is an angle (its differences are wrapped).
    pub fn is_angle(&self, i: usize) -> bool {
        i < self.rows && self.angle[i]
    }

    /// The component name of row `i` (for reports and CSV headers), from
    /// the feature's [`component_names`](VisualFeature::component_names):
    /// empty for a row past that table (a generic feature of more than 32
    /// rows); [`component_label`](Self::component_label) names every row.
    pub fn component_name(&self, i: usize) -> &'static str {
        if i < self.rows { self.names[i] } else { "" }
    }

    /// The full name of row `i`, from the feature's
    /// [`component_name`](VisualFeature::component_name) (`"x"`, or `"s40"`
    /// for row 40 of a generic feature); displays as text.
    pub fn component_label(&self, i: usize) -> ComponentName {
        if i < self.rows { self.labels[i] } else { ComponentName::word("") }
    }

    /// The difference `a − b` of two error vectors, angle rows wrapped.
    pub(crate) fn wrapped_difference(&self, i: usize, a: f64, b: f64) -> f64 {
        if self.is_angle(i) { wrap_angle(a - b) } else { a - b }
    }

    /// The current interaction matrix `L_s` (`k x 6`).
    pub fn interaction(&self) -> DMatrixView<'_, f64> {
        self.l.view((0, 0), (self.rows, 6))
    }

    /// Column `c` of `L_s` (`k` entries), a slice of the column-major
    /// buffer.
    #[inline]
    pub(crate) fn interaction_column(&self, c: usize) -> &[f64] {
        let cap = self.l.nrows();
        &self.l.as_slice()[c * cap..c * cap + self.rows]
    }

    /// Column `c` of the stored `L_s*` (`k` entries; zero rows where it is
    /// unknown, see [`has_desired_interaction`](Self::has_desired_interaction)).
    #[inline]
    pub(crate) fn desired_interaction_column(&self, c: usize) -> &[f64] {
        let cap = self.l_star.nrows();
        &self.l_star.as_slice()[c * cap..c * cap + self.rows]
    }

    /// True when `L_s*` is known for every row.
    pub fn has_desired_interaction(&self) -> bool {
        self.entries.iter().all(|e| e.has_desired_interaction)
    }

    /// The desired interaction matrix `L_s*` (`k x 6`).
    ///
    /// Errors: [`Error::DesiredInteractionUnknown`] when a feature was
    /// pushed with [`push_values`](Self::push_values) (its `L_s*` is
    /// unknown) or the desired values were replaced.
    pub fn desired_interaction(&self) -> Result<DMatrixView<'_, f64>> {
        if !self.has_desired_interaction() {
            return Err(Error::DesiredInteractionUnknown);
        }
        Ok(self.l_star.view((0, 0), (self.rows, 6)))
    }

    /// Replaces the desired values `s*` of the whole stacked task (`k`
    /// values, in task order, after selection) and recomputes `e = s − s*`
    /// (angle components wrapped). `L*` becomes unavailable, since it
    /// belonged to the replaced desired features. For goals given as raw
    /// feature values (a taught image) rather than a desired pose.
    ///
    /// Errors: [`Error::DimensionMismatch`] unless `k` values are given;
    /// [`Error::NonFinite`].
    pub fn replace_desired_values(&mut self, desired: &[f64]) -> Result<()> {
        if desired.len() != self.rows {
            return Err(Error::DimensionMismatch { what: "desired values", expected: self.rows, got: desired.len() });
        }
        crate::error::ensure_finite("desired values", desired)?;
        let n = self.rows;
        for (r, d) in desired.iter().enumerate().take(n) {
            self.s_star[r] = *d;
            let e = self.s[r] - d;
            self.e[r] = if self.angle[r] { wrap_angle(e) } else { e };
        }
        for entry in &mut self.entries {
            entry.has_desired_interaction = false;
        }
        Ok(())
    }

    /// Appends rows `rows` of `other` (`s`, `s*`, `e`, `L_s`, `L_s*`, the
    /// angle flags and names) with the entries they hold: how one measured
    /// task is split into the levels of a
    /// [`PriorityStack`](super::PriorityStack). A supplied interaction
    /// matrix is not copied.
    ///
    /// Errors: [`Error::DimensionMismatch`] when `rows` is past the end of
    /// `other` or does not begin and end at the bounds of its entries (a
    /// feature would be cut in two).
    pub fn extend_from(&mut self, other: &Task, rows: core::ops::Range<usize>) -> Result<()> {
        let (a, b) = (rows.start, rows.end);
        let bound = |r: usize| r == other.rows || other.entries.iter().any(|e| e.start == r);
        if a > b || b > other.rows || !bound(a) || !bound(b) {
            return Err(Error::DimensionMismatch {
                what: "task rows to copy (bounds of whole features)",
                expected: other.rows,
                got: b,
            });
        }
        let start = self.rows;
        let len = b - a;
        self.reserve(start + len);
        self.s[start..start + len].copy_from_slice(&other.s[a..b]);
        self.s_star[start..start + len].copy_from_slice(&other.s_star[a..b]);
        self.e[start..start + len].copy_from_slice(&other.e[a..b]);
        self.angle[start..start + len].copy_from_slice(&other.angle[a..b]);
        self.names[start..start + len].copy_from_slice(&other.names[a..b]);
        self.labels[start..start + len].copy_from_slice(&other.labels[a..b]);
        for c in 0..6 {
            for r in 0..len {
                self.l[(start + r, c)] = other.l[(a + r, c)];
                self.l_star[(start + r, c)] = other.l_star[(a + r, c)];
            }
        }
        for e in other.entries.iter().filter(|e| e.start >= a && e.start < b) {
            self.entries.push(TaskEntry { start: e.start - a + start, ..*e });
        }
        self.rows = start + len;
        self.supplied = false;
        self.extra_cols = 0;
        Ok(())
    }

    /// Supplies an interaction matrix `L̂` (`k x 6`) of the caller's own:
    /// a constant model, a learned or on-line estimated one (for instance
    /// the matrix of a Broyden estimator). It is used with
    /// `InteractionChoice::Supplied` until the next [`clear`](Self::clear)
    /// or push.
    ///
    /// Errors: [`Error::DimensionMismatch`] unless it is `k x 6`;
    /// [`Error::NonFinite`].
    pub fn set_supplied_interaction<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        l: &Matrix<f64, R, C, S>,
    ) -> Result<()> {
        if l.nrows() != self.rows {
            return Err(Error::DimensionMismatch {
                what: "supplied interaction matrix rows",
                expected: self.rows,
                got: l.nrows(),
            });
        }
        if l.ncols() != 6 {
            return Err(Error::DimensionMismatch {
                what: "supplied interaction matrix columns",
                expected: 6,
                got: l.ncols(),
            });
        }
        if l.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: "supplied interaction matrix" });
        }
        for c in 0..6 {
            for r in 0..self.rows {
                self.l_supplied[(r, c)] = l[(r, c)];
            }
        }
        self.supplied = true;
        Ok(())
    }

    /// The supplied interaction matrix (`k x 6`).
    ///
    /// Errors: [`Error::SuppliedInteractionMissing`] if none was supplied
    /// since the last change of the task.
    pub fn supplied_interaction(&self) -> Result<DMatrixView<'_, f64>> {
        if !self.supplied {
            return Err(Error::SuppliedInteractionMissing);
        }
        Ok(self.l_supplied.view((0, 0), (self.rows, 6)))
    }
}

#[cfg(test)]
#[path = "task_tests.rs"]
mod tests;
