//! Stage `urdf`: reading and validating URDF text, with source positions for errors.
