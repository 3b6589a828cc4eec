// Benchmark (not a test): Clarabel on dense LMIs through the linked
// BLAS/LAPACK, plus the dense kernel sequence one PSD cone costs per
// interior-point iteration. Run: cargo bench -p hinfgen-lapack --bench lmi
// Sizes from HINFGEN_BENCH_SOLVE (default "20,50") and HINFGEN_BENCH_KERNEL
// (default "20,50,120").
use hinfgen_lapack as _; // BACKEND LINE

#[path = "../tests/common/sdp.rs"]
mod sdp;

use clarabel::solver::SolverStatus;
use std::time::{Duration, Instant};

const BACKEND: &str = "hinfgen-lapack";

fn sizes(var: &str, default: &str) -> Vec<usize> {
    std::env::var(var)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

/// Best wall time of `reps` runs (after one warm-up run).
fn best<F: FnMut()>(reps: usize, mut f: F) -> Duration {
    f();
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    println!("backend: {BACKEND}");
    for n in sizes("HINFGEN_BENCH_SOLVE", "20,50") {
        let prob = sdp::max_eig_problem(n, 10, 42);
        let mut iters = 0;
        let mut cost = 0.0;
        let reps = if n <= 20 { 10 } else { 2 };
        let t = best(reps, || {
            let s = prob.solve();
            assert_eq!(s.solution.status, SolverStatus::Solved);
            iters = s.info.iterations;
            cost = s.info.cost_primal;
        });
        println!(
            "solve n={n:4} iters={iters:3} cost={cost:.9} time_ms={:.3}",
            ms(t)
        );
    }
    for n in sizes("HINFGEN_BENCH_KERNEL", "20,50,120") {
        let mut k = Kernel::new(n);
        let reps = if n <= 50 { 200 } else { 20 };
        let t = best(reps, || k.iteration());
        println!("kernel n={n:4} time_ms={:.4}", ms(t));
        if std::env::var_os("HINFGEN_BENCH_ROUTINES").is_some() {
            k.per_routine(reps);
        }
    }
}

/// The dense calls Clarabel's PSD cone makes per iteration (scaling update:
/// two Cholesky factorizations, L2ᵀL1, its SVD, R and R⁻¹, RRᵀ; Hessian
/// products; two step-length eigenvalue problems), with its argument
/// patterns and its query-then-call workspace protocol.
struct Kernel {
    n: usize,
    s: Vec<f64>,
    z: Vec<f64>,
    l1: Vec<f64>,
    l2: Vec<f64>,
    tmp: Vec<f64>,
    u: Vec<f64>,
    vt: Vec<f64>,
    sv: Vec<f64>,
    r: Vec<f64>,
    rinv: Vec<f64>,
    out: Vec<f64>,
    w: Vec<f64>,
    work: Vec<f64>,
    iwork: Vec<i32>,
    ework: Vec<f64>,
    eiwork: Vec<i32>,
    isuppz: Vec<i32>,
}

impl Kernel {
    fn new(n: usize) -> Self {
        let mut state = 0x1234_5678_9abc_def1_u64;
        let mut next = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let mut spd = || {
            let b: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    a[i + j * n] = (0..n).map(|k| b[i + k * n] * b[j + k * n]).sum::<f64>();
                }
                a[i + i * n] += n as f64;
            }
            a
        };
        let (s, z) = (spd(), spd());
        let nn = vec![0.0; n * n];
        Kernel {
            n,
            s,
            z,
            l1: nn.clone(),
            l2: nn.clone(),
            tmp: nn.clone(),
            u: nn.clone(),
            vt: nn.clone(),
            sv: vec![0.0; n],
            r: nn.clone(),
            rinv: nn.clone(),
            out: nn,
            w: vec![0.0; n],
            work: vec![1.0],
            iwork: vec![0; 8 * n],
            ework: vec![1.0],
            eiwork: vec![1],
            isuppz: vec![0; 2 * n],
        }
    }

    /// Times each routine of the sequence on its own (microseconds).
    fn per_routine(&mut self, reps: usize) {
        let n = self.n as i32;
        let mut info = 0;
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        // SAFETY: as in `iteration`.
        unsafe {
            let t = best(reps, || {
                self.l1.copy_from_slice(&self.s);
                lapack::dpotrf(b'L', n, &mut self.l1, n, &mut info);
            });
            let gemm = best(reps, || {
                blas::dgemm(
                    b'T',
                    b'N',
                    n,
                    n,
                    n,
                    1.0,
                    &self.l2,
                    n,
                    &self.l1,
                    n,
                    0.0,
                    &mut self.tmp,
                    n,
                )
            });
            let svd = best(reps, || {
                self.tmp.copy_from_slice(&self.s);
                let l = self.work.len() as i32;
                lapack::dgesdd(
                    b'S',
                    n,
                    n,
                    &mut self.tmp,
                    n,
                    &mut self.sv,
                    &mut self.u,
                    n,
                    &mut self.vt,
                    n,
                    &mut self.work,
                    l,
                    &mut self.iwork,
                    &mut info,
                );
            });
            let syrk = best(reps, || {
                blas::dsyrk(b'U', b'N', n, n, 1.0, &self.r, n, 0.0, &mut self.out, n)
            });
            let syr2k = best(reps, || {
                blas::dsyr2k(
                    b'U',
                    b'N',
                    n,
                    n,
                    0.5,
                    &self.r,
                    n,
                    &self.rinv,
                    n,
                    0.0,
                    &mut self.out,
                    n,
                )
            });
            let eig = best(reps, || {
                self.tmp.copy_from_slice(&self.s);
                let (mut found, mut zd) = (0, [0.0]);
                let (lw, liw) = (self.ework.len() as i32, self.eiwork.len() as i32);
                lapack::dsyevr(
                    b'N',
                    b'A',
                    b'U',
                    n,
                    &mut self.tmp,
                    n,
                    0.0,
                    0.0,
                    0,
                    0,
                    -1.0,
                    &mut found,
                    &mut self.w,
                    &mut zd,
                    n,
                    &mut self.isuppz,
                    &mut self.ework,
                    lw,
                    &mut self.eiwork,
                    liw,
                    &mut info,
                );
            });
            println!(
                "  n={n}: dpotrf {:.1}us dgemm {:.1}us dgesdd {:.1}us dsyrk {:.1}us dsyr2k {:.1}us dsyevr(N) {:.1}us",
                us(t),
                us(gemm),
                us(svd),
                us(syrk),
                us(syr2k),
                us(eig)
            );
        }
    }

    fn iteration(&mut self) {
        let n = self.n as i32;
        let mut info = 0;
        // SAFETY: every array is n x n (or the documented workspace size)
        // with leading dimension n, as the calls declare.
        unsafe {
            self.l1.copy_from_slice(&self.s);
            self.l2.copy_from_slice(&self.z);
            lapack::dpotrf(b'L', n, &mut self.l1, n, &mut info);
            assert_eq!(info, 0);
            lapack::dpotrf(b'L', n, &mut self.l2, n, &mut info);
            assert_eq!(info, 0);
            blas::dgemm(
                b'T',
                b'N',
                n,
                n,
                n,
                1.0,
                &self.l2,
                n,
                &self.l1,
                n,
                0.0,
                &mut self.tmp,
                n,
            );
            for pass in 0..2 {
                let lwork = if pass == 0 {
                    -1
                } else {
                    self.work.len() as i32
                };
                lapack::dgesdd(
                    b'S',
                    n,
                    n,
                    &mut self.tmp,
                    n,
                    &mut self.sv,
                    &mut self.u,
                    n,
                    &mut self.vt,
                    n,
                    &mut self.work,
                    lwork,
                    &mut self.iwork,
                    &mut info,
                );
                assert_eq!(info, 0);
                if pass == 0 {
                    let l = self.work[0] as usize;
                    self.work.resize(l, 0.0);
                }
            }
            blas::dgemm(
                b'N',
                b'T',
                n,
                n,
                n,
                1.0,
                &self.l1,
                n,
                &self.vt,
                n,
                0.0,
                &mut self.r,
                n,
            );
            blas::dgemm(
                b'T',
                b'T',
                n,
                n,
                n,
                1.0,
                &self.u,
                n,
                &self.l2,
                n,
                0.0,
                &mut self.rinv,
                n,
            );
            blas::dsyrk(b'U', b'N', n, n, 1.0, &self.r, n, 0.0, &mut self.out, n);
            // Hessian-vector products: R X Rᵀ style, twice.
            for _ in 0..2 {
                blas::dgemm(
                    b'N',
                    b'T',
                    n,
                    n,
                    n,
                    1.0,
                    &self.s,
                    n,
                    &self.r,
                    n,
                    0.0,
                    &mut self.tmp,
                    n,
                );
                blas::dgemm(
                    b'N',
                    b'N',
                    n,
                    n,
                    n,
                    1.0,
                    &self.r,
                    n,
                    &self.tmp,
                    n,
                    0.0,
                    &mut self.out,
                    n,
                );
            }
            blas::dsyr2k(
                b'U',
                b'N',
                n,
                n,
                0.5,
                &self.r,
                n,
                &self.rinv,
                n,
                0.0,
                &mut self.out,
                n,
            );
            // Step length: eigenvalues only, for the primal and dual steps.
            for m in [&self.s, &self.z] {
                self.tmp.copy_from_slice(m);
                let mut found = 0;
                let mut zdummy = [0.0];
                for pass in 0..2 {
                    let (lw, liw) = if pass == 0 {
                        (-1, -1)
                    } else {
                        (self.ework.len() as i32, self.eiwork.len() as i32)
                    };
                    lapack::dsyevr(
                        b'N',
                        b'A',
                        b'U',
                        n,
                        &mut self.tmp,
                        n,
                        0.0,
                        0.0,
                        0,
                        0,
                        -1.0,
                        &mut found,
                        &mut self.w,
                        &mut zdummy,
                        n,
                        &mut self.isuppz,
                        &mut self.ework,
                        lw,
                        &mut self.eiwork,
                        liw,
                        &mut info,
                    );
                    assert_eq!(info, 0);
                    if pass == 0 {
                        let (a, b) = (self.ework[0] as usize, self.eiwork[0] as usize);
                        self.ework.resize(a, 0.0);
                        self.eiwork.resize(b, 0);
                    }
                }
            }
        }
    }
}
