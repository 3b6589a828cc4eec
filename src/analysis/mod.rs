//! Stage `analysis`: independent verification of closed loops (eigenvalues, H∞ norm, responses, discretization).
