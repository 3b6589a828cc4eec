//! Stage `dynamics`: numeric rigid-body dynamics on nalgebra (spatial algebra).
