//! Test helpers: a small deterministic RNG and padded column-major matrices
//! whose padding rows hold a sentinel that the routines must not touch.
#![allow(dead_code)]

pub mod sdp;

/// Value stored in every padding element; compared bit for bit afterwards.
pub const SENTINEL: f64 = -987_654.321;

/// xorshift64* generator: deterministic, no dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A column-major `rows x cols` matrix stored with leading dimension `ld`.
#[derive(Clone, Debug)]
pub struct Padded {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<f64>,
}

impl Padded {
    /// Random entries, sentinel padding; `pad` extra rows per column.
    pub fn random(rows: usize, cols: usize, pad: usize, rng: &mut Rng) -> Self {
        let ld = (rows + pad).max(1);
        let mut data = vec![SENTINEL; ld * cols.max(1)];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = rng.uniform();
            }
        }
        Padded {
            rows,
            cols,
            ld,
            data,
        }
    }

    pub fn from_fn(rows: usize, cols: usize, pad: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let ld = (rows + pad).max(1);
        let mut data = vec![SENTINEL; ld * cols.max(1)];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = f(i, j);
            }
        }
        Padded {
            rows,
            cols,
            ld,
            data,
        }
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.ld]
    }

    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i + j * self.ld] = v;
    }

    pub fn ld(&self) -> i32 {
        self.ld as i32
    }

    /// Panics unless every padding element still holds the sentinel.
    pub fn assert_padding_intact(&self, what: &str) {
        for (idx, x) in self.data.iter().enumerate() {
            let (i, j) = (idx % self.ld, idx / self.ld);
            if i >= self.rows || j >= self.cols {
                assert_eq!(
                    x.to_bits(),
                    SENTINEL.to_bits(),
                    "{what}: padding element ({i},{j}) was overwritten with {x}"
                );
            }
        }
    }

    pub fn transpose(&self) -> Padded {
        Padded::from_fn(self.cols, self.rows, 0, |i, j| self.get(j, i))
    }
}

/// Plain triple-loop product `X * Y`.
pub fn matmul(x: &Padded, y: &Padded) -> Padded {
    assert_eq!(x.cols, y.rows);
    Padded::from_fn(x.rows, y.cols, 0, |i, j| {
        (0..x.cols).map(|l| x.get(i, l) * y.get(l, j)).sum()
    })
}

/// Largest absolute entry of `X - Y`.
pub fn max_diff(x: &Padded, y: &Padded) -> f64 {
    assert_eq!((x.rows, x.cols), (y.rows, y.cols));
    let mut d: f64 = 0.0;
    for j in 0..x.cols {
        for i in 0..x.rows {
            d = d.max((x.get(i, j) - y.get(i, j)).abs());
        }
    }
    d
}

pub fn identity(n: usize) -> Padded {
    Padded::from_fn(n, n, 0, |i, j| if i == j { 1.0 } else { 0.0 })
}

/// Random symmetric positive definite matrix `B*Bᵀ + n*I`.
pub fn spd(n: usize, rng: &mut Rng) -> Padded {
    let b = Padded::random(n, n, 0, rng);
    let mut a = matmul(&b, &b.transpose());
    for i in 0..n {
        a.set(i, i, a.get(i, i) + n as f64);
    }
    a
}

/// Copy of `a` with leading dimension `a.rows + pad` (sentinel padding).
pub fn repad(a: &Padded, pad: usize) -> Padded {
    Padded::from_fn(a.rows, a.cols, pad, |i, j| a.get(i, j))
}
