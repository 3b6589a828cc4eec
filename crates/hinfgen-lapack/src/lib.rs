//! placeholder: filled by the BLAS/LAPACK provider work (issue 3).
