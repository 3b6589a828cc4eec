//! The eight BLAS/LAPACK routines that Clarabel's PSD cone calls, in pure
//! Rust, exported with the Fortran ABI so that `lapack-sys`/`blas-sys` (and
//! therefore Clarabel built with `sdp`, `blas-src`, `lapack-src` and no
//! backend) link against them:
//!
//! | symbol | computes | backed by |
//! | --- | --- | --- |
//! | [`dgemm_`] | `C := αop(A)op(B) + βC` | faer `matmul` |
//! | [`dsyrk_`] | `C := αAAᵀ + βC` or `αAᵀA + βC`, one triangle | faer triangular `matmul` |
//! | [`dsyr2k_`] | `C := α(ABᵀ + BAᵀ) + βC` or transposed, one triangle | faer triangular `matmul` |
//! | [`dpotrf_`] | Cholesky `A = LLᵀ` / `UᵀU` | faer `llt` |
//! | [`dpotrs_`] | solve with a Cholesky factor | faer `llt` solve |
//! | [`dsyevr_`] | symmetric eigenvalues (ascending) and vectors | faer `self_adjoint_evd`; values alone for n ≤ 32: nalgebra |
//! | [`dgesdd_`] | SVD, one `jobz` flag | faer `svd` |
//! | [`dgesvd_`] | SVD, `jobu`/`jobvt` flags | faer `svd` |
//!
//! Conventions shared by all of them (those of reference LAPACK):
//! every argument is passed by pointer; matrices are column-major with a
//! leading dimension; one-character flags are case-insensitive; no hidden
//! Fortran string-length arguments (`lapack-sys` declares none). Only the
//! `rows x cols` block of an output array is written: the padding rows up to
//! its leading dimension are never touched. Arguments are validated before
//! any array is read: the LAPACK routines report the position of the first
//! illegal argument as a negative `info`; the BLAS routines, which have no
//! `info`, then return without side effects and record the error for
//! [`last_blas_error`]. A panic inside the implementation never crosses the
//! FFI boundary: it is caught and reported as `info = `
//! [`INTERNAL_ERROR_INFO`] (or, for BLAS, as an untouched output).
//!
//! Computations run single-threaded (`faer::Par::Seq`): Clarabel's matrices
//! are small to medium, and the caller may already be running in parallel.
//!
//! # Safety contract of every symbol
//! The caller passes pointers valid for the extents LAPACK documents for the
//! given sizes, and output arrays that overlap no other argument (Fortran
//! forbids such aliasing too). Sizes and leading dimensions are checked;
//! extents cannot be.

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

mod blas3;
mod cholesky;
mod evd;
mod ffi;
mod svd;

pub use blas3::{dgemm_, dsyr2k_, dsyrk_, last_blas_error};
pub use cholesky::{dpotrf_, dpotrs_};
pub use evd::dsyevr_;
pub use ffi::INTERNAL_ERROR_INFO;
pub use svd::{dgesdd_, dgesvd_};
