//! The tree built from every reference URDF has the coordinates Pinocchio found.
use hinfgen::model::Model;

fn load(name: &str) -> Model {
    let path = format!(
        "{}/tests/fixtures/urdf/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    Model::from_urdf(&robot).unwrap()
}

#[test]
fn coordinates_match_pinocchio_names() {
    for name in [
        "double_pendulum",
        "flat_quadruped",
        "solo12",
        "talos_left_arm",
        "three_link",
        "three_link_paper",
        "ur5_robot",
    ] {
        let model = load(name);
        let path = format!(
            "{}/tests/fixtures/pinocchio/{name}.pinocchio.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let reference: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut expected: Vec<String> = reference["coordinates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap().to_string())
            .collect();
        let mut got = model.coordinate_names();
        expected.sort();
        got.sort();
        assert_eq!(got, expected, "{name}");
        let frames: Vec<&String> = reference["samples"][0]["frames"]
            .as_object()
            .unwrap()
            .keys()
            .collect();
        for f in frames {
            assert!(model.frame_index(f).is_some(), "{name}: frame {f}");
        }
    }
}

/// Configuration names cover q exactly once and map back to their index, on fixed and
/// planar (flat quadruped) bases.
#[test]
fn configuration_names_round_trip_to_their_index() {
    for name in ["three_link", "flat_quadruped", "solo12"] {
        let model = load(name);
        let names = model.configuration_names();
        assert_eq!(names.len(), model.nq, "{name}");
        let mut seen = vec![false; model.nq];
        for n in &names {
            let i = model.configuration_index(n).expect("known name");
            assert!(!seen[i], "{name}: {n} maps to a used index {i}");
            seen[i] = true;
        }
        assert!(model.configuration_index("no_such_joint").is_none());
    }
}
