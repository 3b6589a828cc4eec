//! A small builder of linear matrix inequalities F(x) ⪯ 0 as Clarabel conic data.
//!
//! Decision variables are matrices (symmetric or full) and scalars laid out in one vector
//! x. Each LMI is a symmetric block matrix whose blocks are affine in x; it becomes one
//! PSD-triangle cone: s = svec(−F(x)) ⪰ 0, i.e. `s = b − A x` with `b = svec(−F₀)` and
//! `A[:, k] = svec(F_k)`. Clarabel's svec stacks the upper triangle column by column and
//! scales off-diagonal entries by √2 (so that ⟨svec X, svec Y⟩ = tr XY).

use std::collections::BTreeMap;

use nalgebra::DMatrix;

/// A decision variable's place in x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// Symmetric n × n, parameterized by its upper triangle (X[a,b] for a ≤ b).
    Sym { offset: usize, n: usize },
    /// Full rows × cols, column-major.
    Full {
        offset: usize,
        rows: usize,
        cols: usize,
    },
    /// A scalar.
    Scalar { offset: usize },
}

impl Var {
    pub fn len(&self) -> usize {
        match *self {
            Var::Sym { n, .. } => n * (n + 1) / 2,
            Var::Full { rows, cols, .. } => rows * cols,
            Var::Scalar { .. } => 1,
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// (rows, cols) of the variable as a matrix.
    pub fn shape(&self) -> (usize, usize) {
        match *self {
            Var::Sym { n, .. } => (n, n),
            Var::Full { rows, cols, .. } => (rows, cols),
            Var::Scalar { .. } => (1, 1),
        }
    }
    /// Reads the variable out of a solution vector.
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        match *self {
            Var::Sym { offset, n } => {
                let mut m = DMatrix::zeros(n, n);
                let mut k = offset;
                for b in 0..n {
                    for a in 0..=b {
                        m[(a, b)] = x[k];
                        m[(b, a)] = x[k];
                        k += 1;
                    }
                }
                m
            }
            Var::Full { offset, rows, cols } => {
                DMatrix::from_column_slice(rows, cols, &x[offset..offset + rows * cols])
            }
            Var::Scalar { offset } => DMatrix::from_element(1, 1, x[offset]),
        }
    }
    /// Each scalar of the variable: (index in x, the unit matrix direction as (a, b) pairs
    /// whose entries are 1). A symmetric off-diagonal scalar sets both (a,b) and (b,a).
    fn elements(&self) -> Vec<(usize, usize, usize, bool)> {
        let mut out = Vec::with_capacity(self.len());
        match *self {
            Var::Sym { offset, n } => {
                let mut k = offset;
                for b in 0..n {
                    for a in 0..=b {
                        out.push((k, a, b, a != b));
                        k += 1;
                    }
                }
            }
            Var::Full { offset, rows, cols } => {
                for b in 0..cols {
                    for a in 0..rows {
                        out.push((offset + a + b * rows, a, b, false));
                    }
                }
            }
            Var::Scalar { offset } => out.push((offset, 0, 0, false)),
        }
        out
    }
}

/// Allocates variables in x.
#[derive(Debug, Default, Clone)]
pub struct Layout {
    len: usize,
}

impl Layout {
    pub fn sym(&mut self, n: usize) -> Var {
        let v = Var::Sym {
            offset: self.len,
            n,
        };
        self.len += v.len();
        v
    }
    pub fn full(&mut self, rows: usize, cols: usize) -> Var {
        let v = Var::Full {
            offset: self.len,
            rows,
            cols,
        };
        self.len += v.len();
        v
    }
    pub fn scalar(&mut self) -> Var {
        let v = Var::Scalar { offset: self.len };
        self.len += 1;
        v
    }
    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// How [`Lmi::term`] adds `L X R` to its block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// `L X R` as it is.
    Plain,
    /// `L X R + (L X R)ᵀ`, for a diagonal block.
    Symmetrized,
    /// `L Xᵀ R` (e.g. Uᵀ D₁₂ᵀ, where only U is a variable).
    Transposed,
}

/// One [`Lmi::term`] kept in factored form, `scale · L X R` (or its `form`) in block
/// (bi, bj): the structured solver forms its Schur complement from L and R rather than from
/// the expanded coefficients (src/synthesis/sdp/).
#[derive(Debug, Clone)]
pub(crate) struct Factored {
    pub bi: usize,
    pub bj: usize,
    pub l: DMatrix<f64>,
    pub var: Var,
    pub r: DMatrix<f64>,
    pub form: Form,
    /// Product of the congruence factors and variable scalings applied since.
    pub scale: f64,
}

/// One LMI F(x) ⪯ 0 with a block structure.
#[derive(Debug, Clone)]
pub struct Lmi {
    offsets: Vec<usize>,
    size: usize,
    /// F₀, upper triangle used.
    constant: DMatrix<f64>,
    /// (x index, row, col) → coefficient, row ≤ col (global positions).
    coef: BTreeMap<(usize, usize, usize), f64>,
    /// The `term` calls, factored; `coef` holds their expansion (plus `scalar_identity`).
    factored: Vec<Factored>,
}

impl Lmi {
    /// An LMI with diagonal blocks of the given sizes.
    pub fn new(block_sizes: &[usize]) -> Self {
        let mut offsets = Vec::with_capacity(block_sizes.len());
        let mut size = 0;
        for s in block_sizes {
            offsets.push(size);
            size += s;
        }
        Lmi {
            offsets,
            size,
            constant: DMatrix::zeros(size, size),
            coef: BTreeMap::new(),
            factored: Vec::new(),
        }
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// Keeps an entry of block (bi, bj) if it lies in the upper triangle of the whole
    /// matrix; a diagonal block's contribution must be symmetric, so its lower half is
    /// redundant and skipped, and an off-diagonal block (bi < bj) is wholly upper.
    fn place(&self, bi: usize, bj: usize, i: usize, j: usize) -> Option<(usize, usize)> {
        debug_assert!(bi <= bj, "specify upper blocks only");
        if bi == bj && i > j {
            return None;
        }
        Some((self.offsets[bi] + i, self.offsets[bj] + j))
    }

    /// Adds a constant matrix to block (bi, bj), bi ≤ bj (symmetric when bi = bj).
    pub fn constant(&mut self, bi: usize, bj: usize, m: &DMatrix<f64>) {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if m[(i, j)] != 0.0 {
                    if let Some((r, c)) = self.place(bi, bj, i, j) {
                        self.constant[(r, c)] += m[(i, j)];
                    }
                }
            }
        }
    }

    /// Adds `L X R` to block (bi, bj), or its `form` (see [`Form`]).
    pub fn term(
        &mut self,
        bi: usize,
        bj: usize,
        l: &DMatrix<f64>,
        x: Var,
        r: &DMatrix<f64>,
        form: Form,
    ) {
        self.factored.push(Factored {
            bi,
            bj,
            l: l.clone(),
            var: x,
            r: r.clone(),
            form,
            scale: 1.0,
        });
        let symmetrize = form == Form::Symmetrized;
        let transpose = form == Form::Transposed;
        let (rows, cols) = (l.nrows(), r.ncols());
        for (k, a, b, both) in x.elements() {
            // Xᵀ's unit direction for this scalar is (b, a).
            let (a, b) = if transpose { (b, a) } else { (a, b) };
            let mut add = |a: usize, b: usize| {
                // contribution L[:, a] R[b, :]
                for j in 0..cols {
                    let rb = r[(b, j)];
                    if rb == 0.0 {
                        continue;
                    }
                    for i in 0..rows {
                        let v = l[(i, a)] * rb;
                        if v == 0.0 {
                            continue;
                        }
                        if let Some(p) = self.place(bi, bj, i, j) {
                            *self.coef.entry((k, p.0, p.1)).or_insert(0.0) += v;
                        }
                        if symmetrize {
                            if let Some(p) = self.place(bi, bj, j, i) {
                                *self.coef.entry((k, p.0, p.1)).or_insert(0.0) += v;
                            }
                        }
                    }
                }
            };
            add(a, b);
            if both {
                add(b, a);
            }
        }
    }

    /// Adds `c · s · I` to diagonal block `bi` for a scalar variable s.
    pub(crate) fn scalar_identity(&mut self, bi: usize, s: Var, c: f64) {
        let n = if bi + 1 < self.offsets.len() {
            self.offsets[bi + 1] - self.offsets[bi]
        } else {
            self.size - self.offsets[bi]
        };
        let Var::Scalar { offset } = s else {
            return;
        };
        for i in 0..n {
            let g = self.offsets[bi] + i;
            *self.coef.entry((offset, g, g)).or_insert(0.0) += c;
        }
    }

    /// Replaces F by D F D with D = blockdiag(d₀ I, d₁ I, …): an exact congruence
    /// (D ≻ 0), so F ⪯ 0 is unchanged; it only rescales the data the solver sees.
    pub(crate) fn congruence(&mut self, d: &[f64]) {
        assert_eq!(d.len(), self.offsets.len(), "one factor per block");
        let block = |g: usize| self.offsets.partition_point(|&o| o <= g) - 1;
        let factor: Vec<f64> = (0..self.size).map(|g| d[block(g)]).collect();
        for c in 0..self.size {
            for r in 0..self.size {
                self.constant[(r, c)] *= factor[r] * factor[c];
            }
        }
        for (&(_, r, c), v) in self.coef.iter_mut() {
            *v *= factor[r] * factor[c];
        }
        for t in &mut self.factored {
            t.scale *= d[t.bi] * d[t.bj];
        }
    }

    /// Substitutes X = s·X̃ for the variable X: its coefficients are multiplied by s, and
    /// the solver's value of X̃ must be multiplied by s to give X.
    pub(crate) fn scale_var(&mut self, x: Var, s: f64) {
        let (lo, hi) = match x {
            Var::Sym { offset, .. } | Var::Full { offset, .. } | Var::Scalar { offset } => {
                (offset, offset + x.len())
            }
        };
        for (&(k, _, _), v) in self.coef.iter_mut() {
            if (lo..hi).contains(&k) {
                *v *= s;
            }
        }
        for t in &mut self.factored {
            if t.var == x {
                t.scale *= s;
            }
        }
    }

    pub(crate) fn block_count(&self) -> usize {
        self.offsets.len()
    }

    /// First row of each diagonal block.
    pub(crate) fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// F₀ (upper triangle meaningful).
    pub(crate) fn constant_matrix(&self) -> &DMatrix<f64> {
        &self.constant
    }

    /// The expanded coefficients (x index, row, col, value), row ≤ col.
    pub(crate) fn coefficients(&self) -> impl Iterator<Item = (usize, usize, usize, f64)> + '_ {
        self.coef.iter().map(|(&(k, r, c), &v)| (k, r, c, v))
    }

    /// The `term` calls in factored form.
    pub(crate) fn factored(&self) -> &[Factored] {
        &self.factored
    }

    /// Adds `c · I` to the whole matrix (a strictness margin: F + δI ⪯ 0 ⇔ F ⪯ −δI).
    pub fn shift(&mut self, c: f64) {
        for i in 0..self.size {
            self.constant[(i, i)] += c;
        }
    }

    /// Evaluates F(x) (full symmetric matrix), for checks.
    pub fn evaluate(&self, x: &[f64]) -> DMatrix<f64> {
        let mut f = self.constant.clone();
        for (&(k, r, c), &v) in &self.coef {
            f[(r, c)] += v * x[k];
        }
        for c in 0..self.size {
            for r in 0..c {
                f[(c, r)] = f[(r, c)];
            }
        }
        f
    }
}

/// svec position of entry (r, c), r ≤ c, within its cone.
fn svec_index(r: usize, c: usize) -> usize {
    c * (c + 1) / 2 + r
}

/// Conic data for Clarabel: `s = b − A x`, s in the listed PSD-triangle cones.
pub struct ConicData {
    pub a: clarabel::algebra::CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<clarabel::solver::SupportedConeT<f64>>,
}

/// Stacks LMIs into one conic program over `nvars` variables.
pub fn conic_data(lmis: &[Lmi], nvars: usize) -> ConicData {
    let sqrt2 = std::f64::consts::SQRT_2;
    let mut triplets: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut b = Vec::new();
    let mut cones = Vec::new();
    let mut row0 = 0;
    for lmi in lmis {
        let n = lmi.size;
        let len = n * (n + 1) / 2;
        b.resize(row0 + len, 0.0);
        for c in 0..n {
            for r in 0..=c {
                let s = if r == c { 1.0 } else { sqrt2 };
                b[row0 + svec_index(r, c)] = -s * lmi.constant[(r, c)];
            }
        }
        for (&(k, r, c), &v) in &lmi.coef {
            let s = if r == c { 1.0 } else { sqrt2 };
            *triplets.entry((k, row0 + svec_index(r, c))).or_insert(0.0) += s * v;
        }
        cones.push(clarabel::solver::SupportedConeT::PSDTriangleConeT(n));
        row0 += len;
    }
    // CSC from column-sorted triplets (BTreeMap keys are (column, row), sorted).
    let mut colptr = vec![0usize; nvars + 1];
    let mut rowval = Vec::with_capacity(triplets.len());
    let mut nzval = Vec::with_capacity(triplets.len());
    for (&(k, r), &v) in &triplets {
        if v == 0.0 {
            continue;
        }
        colptr[k + 1] += 1;
        rowval.push(r);
        nzval.push(v);
    }
    for k in 0..nvars {
        colptr[k + 1] += colptr[k];
    }
    let a = clarabel::algebra::CscMatrix::new(row0, nvars, colptr, rowval, nzval);
    ConicData { a, b, cones }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluate_matches_definition() {
        // F(x) = [A P + P Aᵀ, P c; ·, −g] for a 2×2 symmetric P and scalar g.
        let mut layout = Layout::default();
        let p = layout.sym(2);
        let g = layout.scalar();
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, -3.0, 0.5]);
        let cvec = DMatrix::from_row_slice(2, 1, &[0.7, -1.1]);
        let id = DMatrix::identity(2, 2);
        let one = DMatrix::identity(1, 1);
        let mut lmi = Lmi::new(&[2, 1]);
        lmi.term(0, 0, &a, p, &id, Form::Symmetrized);
        lmi.term(0, 1, &id, p, &cvec, Form::Plain);
        lmi.scalar_identity(1, g, -1.0);
        lmi.constant(1, 1, &(one * 0.25));
        let x = [0.3, -0.2, 1.7, 2.0]; // p00, p01, p11, g
        let f = lmi.evaluate(&x);
        let pm = DMatrix::from_row_slice(2, 2, &[0.3, -0.2, -0.2, 1.7]);
        let top = &a * &pm + &pm * a.transpose();
        let pc = &pm * &cvec;
        let expect = DMatrix::from_row_slice(
            3,
            3,
            &[
                top[(0, 0)],
                top[(0, 1)],
                pc[(0, 0)],
                top[(1, 0)],
                top[(1, 1)],
                pc[(1, 0)],
                pc[(0, 0)],
                pc[(1, 0)],
                -2.0 + 0.25,
            ],
        );
        assert!((f - expect).abs().max() < 1e-14);
    }

    fn sample() -> (Lmi, Var, Var) {
        let mut layout = Layout::default();
        let p = layout.sym(2);
        let g = layout.scalar();
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, -3.0, 0.5]);
        let cvec = DMatrix::from_row_slice(2, 1, &[0.7, -1.1]);
        let mut lmi = Lmi::new(&[2, 1]);
        lmi.term(0, 0, &a, p, &DMatrix::identity(2, 2), Form::Symmetrized);
        lmi.term(0, 1, &DMatrix::identity(2, 2), p, &cvec, Form::Plain);
        lmi.scalar_identity(1, g, -1.0);
        lmi.constant(0, 1, &cvec);
        lmi.constant(1, 1, &DMatrix::from_element(1, 1, 0.25));
        (lmi, p, g)
    }

    #[test]
    fn congruence_is_d_f_d() {
        let (lmi, _, _) = sample();
        let x = [0.3, -0.2, 1.7, 2.0];
        let mut scaled = lmi.clone();
        scaled.congruence(&[0.5, 3.0]);
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.5, 0.5, 3.0]));
        let expect = &d * lmi.evaluate(&x) * &d;
        assert!((scaled.evaluate(&x) - expect).abs().max() < 1e-14);
    }

    #[test]
    fn scaled_variable_gives_the_same_matrix_at_the_rescaled_point() {
        let (lmi, p, _) = sample();
        let x = [0.3, -0.2, 1.7, 2.0];
        let mut scaled = lmi.clone();
        scaled.scale_var(p, 1e3);
        // X = 1e3·X̃: the scaled LMI at X̃ = X/1e3 is the original at X; g is untouched.
        let xt = [0.3e-3, -0.2e-3, 1.7e-3, 2.0];
        assert!((scaled.evaluate(&xt) - lmi.evaluate(&x)).abs().max() < 1e-13);
    }

    #[test]
    fn transposed_term_is_l_xt_r() {
        // [0, L Uᵀ R; ·, 0] for a 2×3 full U.
        let mut layout = Layout::default();
        let u = layout.full(2, 3);
        let l = DMatrix::from_row_slice(3, 3, &[1.0, 0.5, 0.0, -2.0, 1.0, 3.0, 0.0, 0.25, 1.0]);
        let r = DMatrix::from_row_slice(2, 1, &[0.7, -1.3]);
        let mut lmi = Lmi::new(&[3, 1]);
        lmi.term(0, 1, &l, u, &r, Form::Transposed);
        let x = [0.3, -0.2, 1.7, 2.0, -0.9, 0.4];
        let um = DMatrix::from_column_slice(2, 3, &x);
        let want = &l * um.transpose() * &r;
        let f = lmi.evaluate(&x);
        for i in 0..3 {
            assert!((f[(i, 3)] - want[(i, 0)]).abs() < 1e-14);
            assert!((f[(3, i)] - want[(i, 0)]).abs() < 1e-14);
        }
    }

    #[test]
    fn conic_rows_are_scaled_svec() {
        let mut layout = Layout::default();
        let p = layout.sym(2);
        let mut lmi = Lmi::new(&[2]);
        lmi.term(
            0,
            0,
            &DMatrix::identity(2, 2),
            p,
            &DMatrix::identity(2, 2),
            Form::Plain,
        );
        let data = conic_data(&[lmi], layout.len());
        // s = −svec(P): diagonal coefficient 1, off-diagonal √2.
        assert_eq!(data.a.colptr, vec![0, 1, 2, 3]);
        assert_eq!(data.a.rowval, vec![0, 1, 2]);
        let expect = [1.0, std::f64::consts::SQRT_2, 1.0];
        for (got, want) in data.a.nzval.iter().zip(expect) {
            assert!((got - want).abs() < 1e-15);
        }
    }
}
