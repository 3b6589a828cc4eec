//! Stage `linearize`: the orthogonal decomposition into active and static states and the
//! linear model on the tangent space of the constraint manifold (METHOD §2–§3).

pub mod linear_model;

pub use linear_model::LinearModel;
