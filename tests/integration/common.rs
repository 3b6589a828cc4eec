//! Random kinematic trees shared by the property tests of the dynamics and symbolic
//! stages (random parents, revolute and prismatic joints with random axes and origins,
//! sometimes a floating or planar base, random masses, physically valid inertias).

use std::path::Path;

use hinfgen::model::{plane_basis, Body, Frame, Joint, JointKind, Limits, Model};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

/// Deterministic reader of the random numbers proptest drew (each in [−1, 1)).
pub struct Draw<'a> {
    pub xs: &'a [f64],
    pub at: usize,
}

impl Draw<'_> {
    pub fn next(&mut self) -> f64 {
        let x = self.xs[self.at % self.xs.len()];
        self.at += 1;
        x
    }
    pub fn unit(&mut self) -> f64 {
        0.5 * (self.next() + 1.0)
    }
    pub fn vec3(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * scale
    }
    pub fn direction(&mut self) -> Unit<Vector3<f64>> {
        let v = self.vec3(1.0);
        Unit::try_new(v, 1e-3).unwrap_or(Vector3::z_axis())
    }
    pub fn rotation(&mut self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(self.next() * 3.1, self.next() * 1.5, self.next() * 3.1)
    }
    pub fn isometry(&mut self, reach: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.vec3(reach)), self.rotation())
    }
}

/// `base`: 0 or 1 fixed base, 2 floating base, 3 planar base.
pub fn random_model(n: usize, base: u8, xs: &[f64]) -> Model {
    let mut d = Draw { xs, at: 0 };
    let mut bodies = vec![Body {
        name: "root".into(),
        mass: 0.0,
        com: Vector3::zeros(),
        inertia: Matrix3::zeros(),
        parent_joint: None,
    }];
    let mut frames = vec![Frame {
        name: "root".into(),
        body: 0,
        placement: Isometry3::identity(),
    }];
    let mut joints = Vec::new();
    let (mut nq, mut nv) = (0, 0);
    for i in 0..n {
        let kind = if i == 0 && base == 2 {
            JointKind::Floating
        } else if i == 0 && base == 3 {
            let normal = d.direction();
            let (u, w) = plane_basis(&normal);
            JointKind::Planar { normal, u, w }
        } else if d.next() < 0.4 {
            JointKind::Prismatic {
                axis: d.direction(),
            }
        } else {
            JointKind::Revolute {
                axis: d.direction(),
            }
        };
        let parent = ((d.unit() * (i + 1) as f64) as usize).min(i);
        // Principal moments (y+z, x+z, x+y) satisfy the triangle inequality.
        let (x, y, z) = (0.01 + d.unit(), 0.01 + d.unit(), 0.01 + d.unit());
        let scale = 0.05 + 0.2 * d.unit();
        let r = d.rotation().to_rotation_matrix();
        let principal = Matrix3::from_diagonal(&Vector3::new(y + z, x + z, x + y)) * scale;
        bodies.push(Body {
            name: format!("link{i}"),
            mass: 0.1 + 4.9 * d.unit(),
            com: d.vec3(0.2),
            inertia: r.matrix() * principal * r.matrix().transpose(),
            parent_joint: Some(i),
        });
        joints.push(Joint {
            name: format!("joint{i}"),
            parent,
            body: i + 1,
            origin: d.isometry(0.5),
            idx_q: nq,
            idx_v: nv,
            damping: d.unit(),
            limits: Limits::default(),
            kind: kind.clone(),
        });
        nq += kind.nq();
        nv += kind.nv();
        frames.push(Frame {
            name: format!("link{i}"),
            body: i + 1,
            placement: Isometry3::identity(),
        });
        frames.push(Frame {
            name: format!("tool{i}"),
            body: i + 1,
            placement: d.isometry(0.3),
        });
    }
    Model {
        name: "random".into(),
        bodies,
        joints,
        frames,
        mimics: Vec::new(),
        nq,
        nv,
        notes: Vec::new(),
    }
}

/// The repository root (fixtures, robots/ and generated/ are read from here).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped robots whose design takes most of a minute of solves (solo12's LMI of 67
/// rows, bolt's 21-solve search): the suite's tests that design every shipped robot design
/// the others, and an ignored twin, which `.ci/run` runs, designs these.
pub const HEAVY_ROBOTS: &[&str] = &["bolt", "solo12"];

/// Whether `robot` (a file stem) is in [`HEAVY_ROBOTS`].
pub fn is_heavy(robot: &str) -> bool {
    HEAVY_ROBOTS.contains(&robot)
}

/// The design of a shipped robot (`robots/<name>.urdf` with its spec, the spec's own
/// options), made once per test process: two tests check every shipped design (the stored
/// designs are what synthesis gives now; every robot gets a report), and a full set of
/// designs is a minute of solves. Under `cargo test` (one process, test threads) the second
/// test reads the first's; a robot asked for by both at once is designed once, the other
/// waiting.
pub fn shipped_design(
    urdf: &Path,
) -> &'static (
    hinfgen::inputs::Inputs,
    Result<hinfgen::design::Design, String>,
) {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    type Entry = (
        hinfgen::inputs::Inputs,
        Result<hinfgen::design::Design, String>,
    );
    type Slots = Mutex<HashMap<std::path::PathBuf, Arc<OnceLock<&'static Entry>>>>;
    static CACHE: OnceLock<Slots> = OnceLock::new();
    let slot = {
        let mut map = CACHE
            .get_or_init(|| Mutex::new(HashMap::new()))
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        map.entry(urdf.to_path_buf()).or_default().clone()
    };
    slot.get_or_init(|| {
        let inputs = hinfgen::inputs::load(urdf, None).expect("the shipped robots load");
        let opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
        let d = hinfgen::design::design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {})
            .map_err(|e| e.to_string());
        Box::leak(Box::new((inputs, d)))
    })
}
