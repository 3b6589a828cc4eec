"""The generated controller crate, unmodified, behind a C ABI.

A tiny crate `hinfgen_mujoco_<robot>` is written to tools/mujoco/build/<robot>/harness/:
its Cargo.toml depends on the generated crate by path and builds a `cdylib` whose
`extern "C"` functions wrap `Controller::new`, `reset`, `step` and the crate's constants.
It is built with its own CARGO_TARGET_DIR (tools/mujoco/target) and loaded with ctypes.
"""
from __future__ import annotations

import ctypes
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent.parent  # tools/mujoco

LIB_RS = r'''//! Written by tools/mujoco (hmj/harness.py). Do not edit: it is rewritten on every run.
//! A C ABI over the generated crate `{crate}` (used unmodified), for ctypes.
#![allow(clippy::missing_safety_doc)]
use ctrl::{{Controller, StepError}};

fn names(list: &[&str]) -> *const u8 {{
    // One NUL-separated, NUL-terminated block, built once per call site (leaked: tiny).
    let mut s = String::new();
    for n in list {{
        s.push_str(n);
        s.push('\n');
    }}
    s.push('\0');
    Box::leak(s.into_boxed_str()).as_ptr()
}}

#[no_mangle]
pub extern "C" fn hh_new() -> *mut Controller {{
    Box::into_raw(Box::new(Controller::new()))
}}

#[no_mangle]
pub unsafe extern "C" fn hh_free(c: *mut Controller) {{
    if !c.is_null() {{
        drop(Box::from_raw(c));
    }}
}}

#[no_mangle]
pub unsafe extern "C" fn hh_reset(c: *mut Controller) {{
    (*c).reset();
}}

/// 0: ok (u written); k > 0: y[k − 1] not finite; −1: diverged; −2: another error.
#[no_mangle]
pub unsafe extern "C" fn hh_step(c: *mut Controller, y: *const f64, u: *mut f64) -> i32 {{
    let y: &[f64; ctrl::P] = &*(y as *const [f64; ctrl::P]);
    match (*c).step(y) {{
        Ok(t) => {{
            core::ptr::copy_nonoverlapping(t.as_ptr(), u, ctrl::U);
            0
        }}
        Err(StepError::NonFinite {{ index }}) => index as i32 + 1,
        Err(StepError::Diverged) => -1,
        #[allow(unreachable_patterns)]
        Err(_) => -2,
    }}
}}

#[no_mangle]
pub extern "C" fn hh_dims(out: *mut usize) {{
    let d = [ctrl::P, ctrl::U, ctrl::N, ctrl::NQ, ctrl::NV];
    unsafe {{ core::ptr::copy_nonoverlapping(d.as_ptr(), out, d.len()) }}
}}

#[no_mangle]
pub extern "C" fn hh_sample_period() -> f64 {{
    ctrl::SAMPLE_PERIOD
}}

#[no_mangle]
pub extern "C" fn hh_sample_rate_hz() -> f64 {{
    ctrl::SAMPLE_RATE_HZ
}}

macro_rules! copy_out {{
    ($name:ident, $src:expr) => {{
        #[no_mangle]
        pub unsafe extern "C" fn $name(out: *mut f64) {{
            let s = &$src;
            core::ptr::copy_nonoverlapping(s.as_ptr(), out, s.len());
        }}
    }};
}}
copy_out!(hh_y_op, ctrl::Y_OP);
copy_out!(hh_u0, ctrl::U0);
copy_out!(hh_q0, ctrl::Q0);
copy_out!(hh_v0, ctrl::V0);
copy_out!(hh_tau_min, ctrl::TAU_MIN);
copy_out!(hh_tau_max, ctrl::TAU_MAX);

#[no_mangle]
pub extern "C" fn hh_sensor_names() -> *const u8 {{
    names(&ctrl::SENSOR_NAMES)
}}

#[no_mangle]
pub extern "C" fn hh_actuator_names() -> *const u8 {{
    names(&ctrl::ACTUATOR_NAMES)
}}
'''

CARGO_TOML = '''# Written by tools/mujoco (hmj/harness.py). Do not edit: it is rewritten on every run.
[package]
name = "{name}"
version = "0.0.0"
edition = "2021"
publish = false

[lib]
crate-type = ["cdylib"]
path = "src/lib.rs"

[dependencies]
ctrl = {{ package = "{crate}", path = "{path}" }}

[profile.release]
opt-level = 3
debug = false

# Standalone: not a member of the repository's workspace.
[workspace]
'''


def crate_name(design_dir: Path) -> str:
    text = (design_dir / "Cargo.toml").read_text()
    m = re.search(r'^\s*name\s*=\s*"([^"]+)"', text, re.M)
    if not m:
        raise ValueError(f"{design_dir / 'Cargo.toml'}: no package name")
    return m.group(1)


def build(design_dir: Path, robot: str, quiet: bool = True) -> Path:
    """Writes and builds the harness crate; returns the path of the shared library."""
    crate = crate_name(design_dir)
    name = f"hinfgen_mujoco_{re.sub(r'[^A-Za-z0-9_]', '_', robot)}"
    root = HERE / "build" / robot / "harness"
    (root / "src").mkdir(parents=True, exist_ok=True)
    files = {
        root / "Cargo.toml": CARGO_TOML.format(name=name, crate=crate, path=str(design_dir.resolve()).replace("\\", "/")),
        root / "src" / "lib.rs": LIB_RS.format(crate=crate),
    }
    for p, text in files.items():
        if not p.exists() or p.read_text() != text:
            p.write_text(text)
    target = HERE / "target"
    env = dict(os.environ, CARGO_TARGET_DIR=str(target))
    cmd = ["nice", "-n", "10", "cargo", "build", "--release", "--manifest-path", str(root / "Cargo.toml")]
    if quiet:
        cmd.append("--quiet")
    r = subprocess.run(cmd, env=env, stdout=sys.stderr, stderr=sys.stderr)
    if r.returncode != 0:
        raise RuntimeError(f"building the harness crate {root} failed (cargo exit {r.returncode})")
    ext = {"darwin": "dylib", "win32": "dll"}.get(sys.platform, "so")
    prefix = "" if sys.platform == "win32" else "lib"
    lib = target / "release" / f"{prefix}{name}.{ext}"
    if not lib.exists():
        raise RuntimeError(f"cargo built no {lib}")
    return lib


class Crate:
    """The generated controller through the harness: one `Controller` per instance."""

    def __init__(self, lib_path: Path):
        lib = ctypes.CDLL(str(lib_path))
        self.lib = lib
        dp = ctypes.POINTER(ctypes.c_double)
        lib.hh_new.restype = ctypes.c_void_p
        lib.hh_free.argtypes = [ctypes.c_void_p]
        lib.hh_reset.argtypes = [ctypes.c_void_p]
        lib.hh_step.argtypes = [ctypes.c_void_p, dp, dp]
        lib.hh_step.restype = ctypes.c_int32
        lib.hh_dims.argtypes = [ctypes.POINTER(ctypes.c_size_t)]
        lib.hh_sample_period.restype = ctypes.c_double
        lib.hh_sample_rate_hz.restype = ctypes.c_double
        lib.hh_sensor_names.restype = ctypes.c_char_p
        lib.hh_actuator_names.restype = ctypes.c_char_p
        d = (ctypes.c_size_t * 5)()
        lib.hh_dims(d)
        self.P, self.U, self.N, self.NQ, self.NV = (int(x) for x in d)
        self.sample_period = lib.hh_sample_period()
        self.sample_rate_hz = lib.hh_sample_rate_hz()

        def arr(fn, n):
            a = np.zeros(n)
            getattr(lib, fn).argtypes = [dp]
            getattr(lib, fn)(a.ctypes.data_as(dp))
            return a

        self.y_op = arr("hh_y_op", self.P)
        self.u0 = arr("hh_u0", self.U)
        self.q0 = arr("hh_q0", self.NQ)
        self.v0 = arr("hh_v0", self.NV)
        self.tau_min = arr("hh_tau_min", self.U)
        self.tau_max = arr("hh_tau_max", self.U)
        self.sensor_names = lib.hh_sensor_names().decode().split("\n")[:-1]
        self.actuator_names = lib.hh_actuator_names().decode().split("\n")[:-1]
        self.ptr = ctypes.c_void_p(lib.hh_new())
        # Buffers reused by every step (no allocation per sample).
        self.y = np.zeros(self.P)
        self.u = np.zeros(self.U)
        self._yp = self.y.ctypes.data_as(dp)
        self._up = self.u.ctypes.data_as(dp)
        self._step = lib.hh_step

    def reset(self):
        self.lib.hh_reset(self.ptr)

    def step(self) -> int:
        """One controller sample on `self.y`; the torque lands in `self.u`."""
        return self._step(self.ptr, self._yp, self._up)

    def __del__(self):
        try:
            self.lib.hh_free(self.ptr)
        except Exception:
            pass
