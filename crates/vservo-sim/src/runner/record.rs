//! The recorder: every row of a run as typed fields, and its CSV files.
//!
//! A [`Recording`] keeps one [`Row`] per control iteration (the fixed-size
//! quantities) and stores the variable-length ones (`s`, `e`, `q`, `q̇`) in
//! preallocated flat columns, so that pushing a row allocates nothing once
//! the capacity is reserved. [`Recording::row`] returns a [`RowView`] that
//! gives all of them by name; nobody reads a column offset.

use std::{fmt::Write as _, io, path::Path};
use vservo_core::{Pose, Screw, control::Task};

/// Rows reserved up front at most (a longer run grows its buffers).
const RESERVED_ROWS: usize = 100_000;

/// One pixel position of a tracked point at one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImagePointRecord {
    /// Iteration.
    pub iter: usize,
    /// Index of the tracked point.
    pub point: usize,
    /// Abscissa (px).
    pub u: f64,
    /// Ordinate (px).
    pub v: f64,
}

/// The fixed-size quantities of one control iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Iteration number `k` (0 for the first control step).
    pub iter: usize,
    /// Time `t = k·dt` (s).
    pub time: f64,
    /// `‖e‖` of the task error.
    pub e_norm: f64,
    /// The commanded camera screw `v = (v, ω)` (m/s, rad/s), camera frame
    /// (for a robot: `c_J q̇` of the commanded joint velocities).
    pub commanded: Screw,
    /// The camera screw actually applied during the step (after speed
    /// limits and joint-limit stops), same frame and units.
    pub applied: Screw,
    /// `c_m_o` of target 0 *before* the motion of this iteration.
    pub c_m_o: Pose,
    /// Condition number of the inverted matrix `Ĵ` (`L̂` for a free camera,
    /// `L̂ c_J` for a robot).
    pub condition: f64,
    /// Rank of `Ĵ` (relative threshold of the inverse).
    pub rank: usize,
    /// Smallest real part of the eigenvalues of `L̂⁺L` (the stability
    /// margin, seed 000 "Stability analysis"), when the run was analysed.
    pub stability_margin: Option<f64>,
    /// Cost `h_s` of the secondary tasks (`None` without `[[secondary]]`).
    pub secondary_cost: Option<f64>,
}

/// One recorded iteration with its variable-length parts (dereferences to
/// its [`Row`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowView<'a> {
    /// The fixed-size quantities.
    pub row: &'a Row,
    /// The feature vector `s` (task order, `k` values).
    pub s: &'a [f64],
    /// The task error `e = C(s − s*)` (`k` values).
    pub e: &'a [f64],
    /// The robot's configuration variables before the motion (rad or m,
    /// layout of `Robot::joint_positions`; empty for a free camera).
    pub q: &'a [f64],
    /// The joint velocities applied during the step (rad/s or m/s, one per
    /// robot input; empty for a free camera).
    pub q_dot: &'a [f64],
}

impl std::ops::Deref for RowView<'_> {
    type Target = Row;
    fn deref(&self) -> &Row {
        self.row
    }
}

/// Everything recorded during a run.
///
/// `trajectory.csv` is derived from it, one line per row:
/// `iter,time,e_norm,v0..v5,a0..a5,tx,ty,tz,tux,tuy,tuz,s0..s{k-1},e0..e{k-1}`
/// (v: [`Row::commanded`], a: [`Row::applied`], (t, θu): [`Row::c_m_o`] in
/// m and rad), followed, for a robot with joints, by
/// `q0..q{m-1},qd0..qd{n-1}` ([`RowView::q`], [`RowView::q_dot`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Component names of the task (`x`, `y`, ...), `k` of them.
    pub names: Vec<&'static str>,
    /// The priority level of each task row with a priority stack
    /// (`level` on `[[feature]]`), empty for a single task.
    pub levels: Vec<usize>,
    rows: Vec<Row>,
    s: Vec<f64>,
    e: Vec<f64>,
    q: Vec<f64>,
    q_dot: Vec<f64>,
    joints: usize,
    inputs: usize,
    /// Pixel positions of the tracked points.
    pub image_points: Vec<ImagePointRecord>,
}

/// What one iteration hands to [`Recording::push`].
pub(super) struct Sample<'a> {
    pub row: Row,
    pub task: &'a Task,
    pub q: &'a [f64],
    pub q_dot: &'a [f64],
    pub pixels: &'a [Option<[f64; 2]>],
}

/// Appends `len` values to `dst`: those of `src`, cut or padded with NaN
/// (one block copy when the sizes agree, as they do on every row of a run
/// whose task keeps its size).
fn append_padded(dst: &mut Vec<f64>, src: &[f64], len: usize) {
    let copied = src.len().min(len);
    dst.extend_from_slice(&src[..copied]);
    dst.resize(dst.len() + (len - copied), f64::NAN);
}

impl Recording {
    /// An empty recording for at most `max_iterations` rows of a robot with
    /// `joints` configuration variables and `inputs` velocity inputs
    /// (both 0 for a free camera), tracking `tracked` image points. Buffers
    /// for the first rows (up to 100 000) are reserved now.
    pub fn new(max_iterations: usize, joints: usize, inputs: usize, tracked: usize) -> Self {
        let cap = max_iterations.min(RESERVED_ROWS);
        Self {
            names: Vec::new(),
            levels: Vec::new(),
            rows: Vec::with_capacity(cap),
            s: Vec::new(),
            e: Vec::new(),
            q: Vec::with_capacity(cap * joints),
            q_dot: Vec::with_capacity(cap * inputs),
            joints,
            inputs,
            image_points: Vec::with_capacity(cap * tracked),
        }
    }

    /// Number of task components `k` per row.
    pub fn task_dim(&self) -> usize {
        self.names.len()
    }

    /// Number of priority levels (1 for a single task).
    pub fn level_count(&self) -> usize {
        self.levels.iter().max().map_or(1, |l| l + 1)
    }

    /// `‖e_level‖` at row `i`: the norm of the error rows of one priority
    /// level (the whole `‖e‖` for level 0 of a single task; NaN for a row
    /// or level that does not exist).
    pub fn level_error_norm(&self, i: usize, level: usize) -> f64 {
        let Some(row) = self.get(i) else { return f64::NAN };
        if self.levels.is_empty() {
            return if level == 0 { row.e_norm } else { f64::NAN };
        }
        if level >= self.level_count() {
            return f64::NAN;
        }
        row.e.iter().zip(&self.levels).filter(|(_, l)| **l == level).map(|(e, _)| e * e).sum::<f64>().sqrt()
    }

    /// Number of configuration variables `q` per row (0: no joints).
    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// Number of joint velocities `q̇` per row (0: no joints).
    pub fn input_count(&self) -> usize {
        self.inputs
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The fixed-size part of every row, in order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Row `i` with its variable-length parts; `None` past the end.
    pub fn get(&self, i: usize) -> Option<RowView<'_>> {
        (i < self.len()).then(|| self.view(i))
    }

    /// Every row with its variable-length parts, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = RowView<'_>> + '_ {
        (0..self.len()).map(|i| self.view(i))
    }

    /// The last row, if any.
    pub fn last(&self) -> Option<RowView<'_>> {
        self.len().checked_sub(1).and_then(|i| self.get(i))
    }

    /// Row `i`; `i` must be below `len()`.
    fn view(&self, i: usize) -> RowView<'_> {
        let (k, m, n) = (self.task_dim(), self.joints, self.inputs);
        RowView {
            row: &self.rows[i],
            s: &self.s[i * k..(i + 1) * k],
            e: &self.e[i * k..(i + 1) * k],
            q: &self.q[i * m..(i + 1) * m],
            q_dot: &self.q_dot[i * n..(i + 1) * n],
        }
    }

    /// Appends one iteration. The first row fixes the task layout; a task
    /// whose size changes later keeps it (missing values are NaN, extra
    /// ones dropped), and so do `q` and `q̇`.
    pub(super) fn push(&mut self, sample: Sample<'_>) {
        let Sample { row, task, q, q_dot, pixels } = sample;
        if self.is_empty() {
            self.names = (0..task.dim()).map(|i| task.component_name(i)).collect();
            let cap = self.rows.capacity();
            self.s.reserve(cap * self.names.len());
            self.e.reserve(cap * self.names.len());
        }
        let k = self.task_dim();
        let (m, n) = (self.joints, self.inputs);
        for (dst, src, len) in [
            (&mut self.s, task.values(), k),
            (&mut self.e, task.error(), k),
            (&mut self.q, q, m),
            (&mut self.q_dot, q_dot, n),
        ] {
            append_padded(dst, src, len);
        }
        for (point, p) in pixels.iter().enumerate() {
            if let Some([u, v]) = p {
                self.image_points.push(ImagePointRecord { iter: row.iter, point, u: *u, v: *v });
            }
        }
        self.rows.push(row);
    }

    /// The CSV header of `trajectory.csv` (see the type's documentation).
    pub fn header(&self) -> String {
        let mut h = String::from("iter,time,e_norm,v0,v1,v2,v3,v4,v5,a0,a1,a2,a3,a4,a5,tx,ty,tz,tux,tuy,tuz");
        for (prefix, count) in [("s", self.task_dim()), ("e", self.task_dim()), ("q", self.joints), ("qd", self.inputs)]
        {
            for i in 0..count {
                let _ = write!(h, ",{prefix}{i}");
            }
        }
        h
    }

    /// Writes row `r` as one CSV line (same order as [`Self::header`]).
    fn write_line(out: &mut String, r: &RowView<'_>) {
        let _ = write!(out, "{},{},{}", r.iter, r.time, r.e_norm);
        let t = r.c_m_o.translation;
        let tu = r.c_m_o.theta_u().0;
        let fixed = r.commanded.iter().chain(r.applied.iter()).chain(t.iter()).chain(tu.iter());
        for x in fixed.chain(r.s).chain(r.e).chain(r.q).chain(r.q_dot) {
            let _ = write!(out, ",{x}");
        }
        out.push('\n');
    }

    /// The text of `trajectory.csv`.
    pub fn trajectory_csv(&self) -> String {
        let mut out = self.header();
        out.push('\n');
        for r in self.iter() {
            Self::write_line(&mut out, &r);
        }
        out
    }

    /// The text of `image_points.csv` (`iter,point,u,v`, pixels).
    pub fn image_points_csv(&self) -> String {
        let mut out = String::from("iter,point,u,v\n");
        for p in &self.image_points {
            let _ = writeln!(out, "{},{},{},{}", p.iter, p.point, p.u, p.v);
        }
        out
    }

    /// Writes `trajectory.csv` and `image_points.csv` into `dir`.
    pub fn write_csv(&self, dir: &Path) -> io::Result<()> {
        std::fs::write(dir.join("trajectory.csv"), self.trajectory_csv())?;
        std::fs::write(dir.join("image_points.csv"), self.image_points_csv())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use vservo_core::{control::Selection, feature::PointFeature};

    fn task() -> Task {
        let mut t = Task::with_capacity(4);
        let p = PointFeature::new(0.1, -0.2, 1.0).unwrap();
        let d = PointFeature::new(0.0, 0.0, 1.0).unwrap();
        t.push(&p, &d, Selection::all()).unwrap();
        t
    }

    fn row(iter: usize) -> Row {
        Row {
            iter,
            time: iter as f64 * 0.1,
            e_norm: 0.5,
            commanded: Screw::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0),
            applied: Screw::new(0.5, 1.0, 1.5, 2.0, 2.5, 3.0),
            c_m_o: Pose::from_translation_tu_deg([0.0, 0.1, 0.5], [0.0, 0.0, 90.0]),
            condition: 4.0,
            rank: 2,
            stability_margin: None,
            secondary_cost: Some(1.0),
        }
    }

    #[test]
    fn header_and_lines_have_the_same_columns_and_fields_read_back() {
        let mut rec = Recording::new(10, 3, 2, 1);
        let t = task();
        for i in 0..3 {
            rec.push(Sample {
                row: row(i),
                task: &t,
                q: &[0.1, 0.2, 0.3],
                q_dot: &[1.0, 2.0],
                pixels: &[Some([1.0, 2.0])],
            });
        }
        let csv = rec.trajectory_csv();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 21 + 2 * 2 + 3 + 2);
        assert_eq!(&header[21..], ["s0", "s1", "e0", "e1", "q0", "q1", "q2", "qd0", "qd1"]);
        for line in lines {
            assert_eq!(line.split(',').count(), header.len(), "{line}");
        }
        let r = rec.get(2).unwrap();
        assert_eq!(r.iter, 2);
        assert_eq!(r.s, [0.1, -0.2]);
        assert_eq!(r.e, [0.1, -0.2]);
        assert_eq!(r.q, [0.1, 0.2, 0.3]);
        assert_eq!(r.q_dot, [1.0, 2.0]);
        assert_eq!(rec.image_points.len(), 3);
        assert!(rec.get(3).is_none());
        assert_eq!(rec.last().unwrap().iter, 2);
    }

    #[test]
    fn a_free_camera_has_no_joint_columns() {
        let mut rec = Recording::new(10, 0, 0, 0);
        rec.push(Sample { row: row(0), task: &task(), q: &[], q_dot: &[], pixels: &[] });
        assert!(!rec.header().contains(",q"));
        assert!(rec.get(0).unwrap().q.is_empty());
    }
}
