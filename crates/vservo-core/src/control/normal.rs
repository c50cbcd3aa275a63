//! The fast, exact least-squares solve of the well-conditioned path: the
//! normal equations `ĴᵀĴ x = Ĵᵀ y` of a tall `k x n` task Jacobian
//! (`n ≤ 6`, `n ≤ k ≤ 12`), column-equilibrated and solved by Cholesky in
//! fixed-size buffers, accepted only when a rigorous bound on the condition
//! number says the result equals the SVD pseudo-inverse solution `Ĵ⁺ y`
//! to rounding (G. H. Golub & C. F. Van Loan, *Matrix Computations*,
//! 4th ed., §5.3.2; A. van der Sluis, "Condition numbers and equilibration
//! of matrices", Numer. Math. 14, 1969, for the column scaling).
//!
//! With `S = diag(1/‖ĵ_i‖)` the equilibrated `G_s = S ĴᵀĴ S = R Rᵀ` has a
//! unit diagonal, so `trace(G_s) = n` and `trace(G_s⁻¹) = ‖R⁻¹‖_F²`, and
//!
//! ```text
//! κ(Ĵ S)² = κ(G_s) ≤ trace(G_s) · trace(G_s⁻¹) = n ‖R⁻¹‖_F²,
//! κ(Ĵ)²   = κ(ĴᵀĴ) ≤ trace(ĴᵀĴ) · trace((ĴᵀĴ)⁻¹).
//! ```
//!
//! The first bound decides the accuracy (the forward error of the
//! equilibrated normal equations is `O(ε κ(ĴS)²)`, brought to `O(ε κ)` by
//! one refinement step), the second the rank
//! (full rank `n` for the pseudo-inverse's relative threshold `t` when
//! `κ(Ĵ) < 1/t` with a margin), exactly as the SVD path would decide it.

// The loops index g_ab, R_ab, (R⁻¹)_ac as the formulas do; with the column
// count a constant they unroll fully, which iterator chains would obscure.
#![allow(clippy::needless_range_loop)]

/// Largest number of columns of the fast path.
pub(crate) const MAX_COLS: usize = 6;
/// Largest number of rows of the fast path.
pub(crate) const MAX_ROWS: usize = 12;

/// Bound on `κ(ĴS)²` below which the normal equations are used: the first
/// solve then has a relative error `≲ ε · 1e6 ≈ 2e-10`, which the refinement
/// step contracts by the same factor, to the SVD's `O(ε κ)`: the largest
/// difference from the SVD path measured on 398 random point tasks is
/// `1.3e-14` relative (test
/// `fast_path_equals_svd_path_on_random_well_conditioned_tasks`).
const MAX_SCALED_CONDITION_SQUARED: f64 = 1e6;

/// One row of `Ĵ` in the fixed-size buffer (columns past `n` are zero).
pub(crate) type Row = [f64; MAX_COLS];

/// The factorisation `S ĴᵀĴ S = R Rᵀ` of the last accepted `Ĵ`, in
/// fixed-size buffers (no heap allocation). `Ĵ` is stored row-major with
/// a fixed row length, and every routine is instantiated for each column
/// count `N = 1..=6` (const generics), so that the inner loops have fixed
/// trip counts and no bounds checks; the arithmetic (operands and order of
/// every sum) is that of the textbook loops, term by term.
#[derive(Debug, Clone)]
pub(crate) struct NormalEquations {
    rows: usize,
    cols: usize,
    /// `Ĵ`, row-major (`rows` rows of `MAX_COLS`, zero past `cols`).
    j: [Row; MAX_ROWS],
    /// The column scaling `s_i = 1/‖ĵ_i‖`.
    s: [f64; MAX_COLS],
    /// `R⁻¹` (lower triangular), `r_inv[a][c]`.
    r_inv: [[f64; MAX_COLS]; MAX_COLS],
}

impl Default for NormalEquations {
    fn default() -> Self {
        Self {
            rows: 0,
            cols: 0,
            j: [[0.0; MAX_COLS]; MAX_ROWS],
            s: [0.0; MAX_COLS],
            r_inv: [[0.0; MAX_COLS]; MAX_COLS],
        }
    }
}

/// Calls `$f::<N>($args)` for the column count `$n` (`1..=6`), `$default`
/// otherwise.
macro_rules! by_cols {
    ($n:expr, $default:expr, $self:ident . $f:ident ( $($a:expr),* )) => {
        match $n {
            1 => $self.$f::<1>($($a),*),
            2 => $self.$f::<2>($($a),*),
            3 => $self.$f::<3>($($a),*),
            4 => $self.$f::<4>($($a),*),
            5 => $self.$f::<5>($($a),*),
            6 => $self.$f::<6>($($a),*),
            _ => $default,
        }
    };
}

impl NormalEquations {
    /// Whether a `k x n` matrix has a shape the fast path handles.
    pub(crate) fn fits(k: usize, n: usize) -> bool {
        (1..=MAX_COLS).contains(&n) && n <= k && k <= MAX_ROWS
    }

    /// The retained `Ĵ`: its rows (row-major, `MAX_COLS` entries each, the
    /// first `cols` meaningful), `rows`, `cols`.
    pub(crate) fn matrix(&self) -> (&[Row], usize, usize) {
        (&self.j[..self.rows], self.rows, self.cols)
    }

    /// Copies `other`'s `Ĵ` (its rows only: enough for
    /// [`matrix`](Self::matrix) and [`range_fraction`](Self::range_fraction),
    /// not for [`solve`](Self::solve)).
    pub(crate) fn copy_matrix_from(&mut self, other: &Self) {
        self.rows = other.rows;
        self.cols = other.cols;
        self.j[..other.rows].copy_from_slice(&other.j[..other.rows]);
    }

    /// The `k` rows of `Ĵ` (`k x n` with [`fits`](Self::fits)) to be
    /// written by the caller before [`factor`](Self::factor); columns past
    /// `n` must stay zero (they are zero unless written).
    pub(crate) fn rows_mut(&mut self, k: usize, n: usize) -> &mut [Row] {
        debug_assert!(Self::fits(k, n));
        if n != self.cols {
            self.j = [[0.0; MAX_COLS]; MAX_ROWS];
        }
        self.rows = k;
        self.cols = n;
        &mut self.j[..k]
    }

    /// Loads `Ĵ` (`k x n` with [`fits`](Self::fits)) from `at(i, j)`.
    pub(crate) fn load(&mut self, k: usize, n: usize, at: impl Fn(usize, usize) -> f64) {
        for (r, row) in self.rows_mut(k, n).iter_mut().enumerate() {
            for (c, x) in row[..n].iter_mut().enumerate() {
                *x = at(r, c);
            }
        }
    }

    /// Factors the loaded `Ĵ`. Returns `true` when the fast path is safe:
    /// all entries finite, `κ(ĴS)² ≤ 1e6` and `κ(Ĵ) < 1/(2 t)` for the
    /// relative rank threshold `t`, so that the SVD path would retain all
    /// `n` directions. On `false` nothing may be solved.
    pub(crate) fn factor(&mut self, threshold: f64) -> bool {
        let ok = Self::fits(self.rows, self.cols) && by_cols!(self.cols, false, self.factor_n(threshold));
        if !ok {
            self.rows = 0;
        }
        ok
    }

    fn factor_n<const N: usize>(&mut self, threshold: f64) -> bool {
        // G = ĴᵀĴ (lower triangle), accumulated row by row: g_ab is the sum
        // over r = 0..k of j_ra j_rb in that order. A non-finite entry makes
        // its column's diagonal entry non-finite, which refuses the path.
        let g = self.gram::<N>();
        // The column scaling.
        let mut trace = 0.0;
        for a in 0..N {
            let d = g[a][a];
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            trace += d;
            self.s[a] = 1.0 / d.sqrt();
        }
        // Cholesky of G_s = S G S (lower R, in place).
        let mut rf = [[0.0; N]; N];
        for a in 0..N {
            for b in 0..a + 1 {
                let mut x = g[a][b] * self.s[a] * self.s[b];
                for m in 0..b {
                    x -= rf[a][m] * rf[b][m];
                }
                if a == b {
                    if x <= 0.0 || x.is_nan() {
                        return false;
                    }
                    rf[a][a] = x.sqrt();
                } else {
                    rf[a][b] = x / rf[b][b];
                }
            }
        }
        // R⁻¹ by forward substitution, column by column.
        self.r_inv = [[0.0; MAX_COLS]; MAX_COLS];
        for c in 0..N {
            for a in c..N {
                let mut x = if a == c { 1.0 } else { 0.0 };
                for m in c..a {
                    x -= rf[a][m] * self.r_inv[m][c];
                }
                self.r_inv[a][c] = x / rf[a][a];
            }
        }
        // ‖R⁻¹‖_F² = trace(G_s⁻¹); trace(G⁻¹) = Σ_i s_i² (G_s⁻¹)_ii with
        // (G_s⁻¹)_ii = Σ_a (R⁻¹)_ai².
        let mut scaled = 0.0;
        let mut inverse_trace = 0.0;
        for i in 0..N {
            let mut col = 0.0;
            for a in i..N {
                col += self.r_inv[a][i] * self.r_inv[a][i];
            }
            scaled += col;
            inverse_trace += self.s[i] * self.s[i] * col;
        }
        let t = threshold.max(f64::EPSILON);
        let accurate = N as f64 * scaled <= MAX_SCALED_CONDITION_SQUARED;
        let full_rank = trace * inverse_trace * (4.0 * t * t) < 1.0;
        accurate && full_rank
    }

    /// `G = ĴᵀĴ` (lower triangle; `g[a][b]` for `b ≤ a`), each entry the
    /// sum over the rows in order. Two passes over the rows (columns 0..4,
    /// then 4..6) keep each pass's accumulators (10, then 11) in registers.
    fn gram<const N: usize>(&self) -> [[f64; N]; N] {
        let rows = &self.j[..self.rows];
        let mut g = [[0.0; N]; N];
        let split = N.min(4);
        let mut acc = [0.0; 10];
        for row in rows {
            let mut t = 0;
            for a in 0..split {
                for b in 0..a + 1 {
                    acc[t] += row[a] * row[b];
                    t += 1;
                }
            }
        }
        let mut t = 0;
        for (a, ga) in g.iter_mut().enumerate().take(split) {
            for gab in &mut ga[..a + 1] {
                *gab = acc[t];
                t += 1;
            }
        }
        if N > 4 {
            let mut acc = [0.0; 11];
            for row in rows {
                let mut t = 0;
                for a in 4..N {
                    for b in 0..a + 1 {
                        acc[t] += row[a] * row[b];
                        t += 1;
                    }
                }
            }
            let mut t = 0;
            for (a, ga) in g.iter_mut().enumerate().skip(4) {
                for gab in &mut ga[..a + 1] {
                    *gab = acc[t];
                    t += 1;
                }
            }
        }
        g
    }

    /// `out = Ĵ⁺ y` (`y` has `k` entries, `out` `n`), for the last
    /// successful [`factor`](Self::factor): `x₀ = S R⁻ᵀ R⁻¹ S Ĵᵀ y`, then
    /// one step of iterative refinement on the residual, `x = x₀ + S R⁻ᵀ
    /// R⁻¹ S Ĵᵀ (y − Ĵ x₀)` (the corrected semi-normal equations, Å. Björck,
    /// *Numerical Methods for Least Squares Problems*, SIAM 1996, §2.5.4):
    /// the error of `x₀` is `O(ε κ²)`, that of `x` `O(ε κ)` like the SVD's.
    pub(crate) fn solve(&self, y: &[f64], out: &mut [f64]) {
        debug_assert!(y.len() == self.rows && out.len() == self.cols);
        by_cols!(self.cols, (), self.solve_n(y, out))
    }

    fn solve_n<const N: usize>(&self, y: &[f64], out: &mut [f64]) {
        let x = self.normal_solve::<N>(y);
        let mut r = [0.0; MAX_ROWS];
        for ((ri, row), yi) in r.iter_mut().zip(&self.j[..self.rows]).zip(y) {
            *ri = yi - dot::<N>(row, &x);
        }
        let dx = self.normal_solve::<N>(&r[..self.rows]);
        for ((o, a), b) in out[..N].iter_mut().zip(&x).zip(&dx) {
            *o = a + b;
        }
    }

    /// `S R⁻ᵀ R⁻¹ S Ĵᵀ y = (ĴᵀĴ)⁻¹ Ĵᵀ y` (the first `N` entries).
    fn normal_solve<const N: usize>(&self, y: &[f64]) -> Row {
        // w = Ĵᵀ y, accumulated row by row (the sum over r in order).
        let mut w = [0.0; N];
        for (row, yr) in self.j[..self.rows].iter().zip(y) {
            for i in 0..N {
                w[i] += row[i] * yr;
            }
        }
        for i in 0..N {
            w[i] *= self.s[i];
        }
        let mut z = [0.0; N];
        for a in 0..N {
            let mut acc = 0.0;
            for m in 0..a + 1 {
                acc += self.r_inv[a][m] * w[m];
            }
            z[a] = acc;
        }
        let mut out = [0.0; MAX_COLS];
        for i in 0..N {
            let mut acc = 0.0;
            for a in i..N {
                acc += self.r_inv[a][i] * z[a];
            }
            out[i] = self.s[i] * acc;
        }
        out
    }

    /// The fraction `‖Ĵ x‖ / ‖y‖` with `x = Ĵ⁺ y` already solved: for a
    /// full-column-rank `Ĵ`, `Ĵ Ĵ⁺ = U Uᵀ`, so this is the SVD path's
    /// range fraction. Returns 1 for `y = 0`.
    pub(crate) fn range_fraction(&self, y: &[f64], x: &[f64]) -> f64 {
        let ny: f64 = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if ny == 0.0 {
            return 1.0;
        }
        let mut xs = [0.0; MAX_COLS];
        xs[..self.cols].copy_from_slice(&x[..self.cols]);
        let acc = by_cols!(self.cols, 0.0, self.squared_image_norm(&xs));
        (acc.sqrt() / ny).min(1.0)
    }

    /// `‖Ĵ x‖²`.
    fn squared_image_norm<const N: usize>(&self, x: &Row) -> f64 {
        let mut acc = 0.0;
        for row in &self.j[..self.rows] {
            let p = dot::<N>(row, x);
            acc += p * p;
        }
        acc
    }
}

/// `Σ_{c<N} a_c b_c`, summed in order.
#[inline(always)]
fn dot<const N: usize>(a: &Row, b: &Row) -> f64 {
    let mut acc = 0.0;
    for c in 0..N {
        acc += a[c] * b[c];
    }
    acc
}
