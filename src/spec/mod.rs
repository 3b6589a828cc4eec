//! Stage `spec`: the constraint spec (TOML) and its checks against the model.
