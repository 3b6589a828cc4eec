"""tools/mujoco: a hinfgen-generated controller crate, unmodified, on MuJoCo (see README.md)."""
