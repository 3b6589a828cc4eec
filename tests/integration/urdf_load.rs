//! Every good fixture loads without errors, with the warnings it should have, and the
//! source map points at its links and joints.
use hinfgen::urdf::{load_file, load_str, UrdfWarning};

fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/urdf/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn all_good_fixtures_load() {
    let dir = format!("{}/tests/fixtures/urdf", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".urdf"))
        .collect();
    names.sort();
    assert!(names.len() >= 7, "{names:?}");
    for name in names {
        let loaded = match load_file(fixture(&name)) {
            Ok(l) => l,
            Err(e) => panic!("{name}: {e}"),
        };
        assert!(!loaded.model.joints.is_empty(), "{name}");
        let warnings: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
        match name.as_str() {
            "three_link_paper.urdf" => {
                assert_eq!(loaded.warnings.len(), 3, "{warnings:#?}");
                for w in &loaded.warnings {
                    assert!(
                        matches!(w, UrdfWarning::NegativeDamping { damping, .. } if *damping == -1.0)
                    );
                }
                assert!(warnings[0].contains("anti-damping"), "{}", warnings[0]);
                assert!(
                    warnings[0].contains("three_link_paper.urdf:11:24:"),
                    "{}",
                    warnings[0]
                );
            }
            "talos_left_arm.urdf" => {
                // the gripper's mimics sit on fixed joints
                assert!(!loaded.warnings.is_empty());
                assert!(
                    loaded
                        .warnings
                        .iter()
                        .all(|w| matches!(w, UrdfWarning::MimicOnFixed { .. })),
                    "{warnings:#?}"
                );
            }
            "placeholder_base.urdf" => {
                // ANYmal-style placeholder `base` and a near-massless `imu` (issue 16)
                assert_eq!(loaded.warnings.len(), 2, "{warnings:#?}");
                assert!(
                    loaded
                        .warnings
                        .iter()
                        .all(|w| matches!(w, UrdfWarning::PlaceholderInertia { .. })),
                    "{warnings:#?}"
                );
            }
            _ => assert!(loaded.warnings.is_empty(), "{name}: {warnings:#?}"),
        }
    }
}

#[test]
fn source_map_points_at_links_and_joints() {
    let loaded = load_file(fixture("three_link_paper.urdf")).unwrap();
    let joint = loaded.joint_span("joint2").unwrap();
    let at = loaded.location(joint);
    assert_eq!((at.line, at.column), (20, 3));
    assert!(
        loaded.text()[joint.offset()..].starts_with("<joint name=\"joint2\" type=\"revolute\">")
    );
    assert_eq!(
        joint.len(),
        "<joint name=\"joint2\" type=\"revolute\">".len()
    );
    let link = loaded.link_span("link3").unwrap();
    assert_eq!(loaded.location(link).line, 43);
    let lower = loaded.joint_attr_span("joint2", "limit/lower").unwrap();
    assert_eq!(
        &loaded.text()[lower.offset()..lower.offset() + lower.len()],
        "-6.283"
    );
    let mass = loaded
        .link_attr_span("link1", "inertial/mass/value")
        .unwrap();
    assert_eq!(loaded.location(mass).line, 16);
    assert!(loaded.link_span("nope").is_none());
    assert!(loaded.joint_attr_span("joint2", "nope").is_none());
}

#[test]
fn xacro_namespace_declaration_alone_is_fine() {
    let text = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let loaded = load_str("ns.urdf", text).unwrap();
    assert_eq!(loaded.model.nv, 1);
}

/// The robot read in chunks (issue 13: urdf-rs over a whole 50 MB file took 2.9 GB) is the
/// robot urdf-rs reads from the whole text: every good fixture, and a 700-link chain
/// (three chunks) with visuals, top-level materials between the links, a `<gazebo>`
/// element, comments and a namespace declaration on `<robot>`; and a URDF with a
/// namespaced child is read whole.
#[test]
fn chunked_read_is_urdf_rs_reading_the_whole_text() {
    #[path = "../support/scale_urdf.rs"]
    #[allow(dead_code)]
    mod scale_urdf;
    let dir = format!("{}/tests/fixtures/urdf", env!("CARGO_MANIFEST_DIR"));
    let mut texts: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    texts.sort();
    let chain = scale_urdf::chain_urdf(700, 1)
        .replacen(
            "<robot name=\"chain\">",
            "<robot name=\"chain\" version=\"1.0\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
             <!-- a comment -->\n<material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/></material>",
            1,
        )
        .replacen(
            "<link name=\"l300\">",
            "<gazebo reference=\"l3\"><material>Gazebo/Grey</material></gazebo>\n\
             <material name=\"red\"><color rgba=\"1 0 0 1\"/></material>\n<link name=\"l300\">",
            1,
        );
    texts.push(("chain".into(), chain.clone()));
    let namespaced = chain.replacen(
        "<!-- a comment -->",
        "<ext:note xmlns:ext=\"urn:example\" text=\"read whole\"/>",
        1,
    );
    texts.push(("namespaced".into(), namespaced));
    for (name, text) in &texts {
        let loaded = load_str(name, text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let whole = urdf_rs::read_from_string(text).unwrap();
        assert_eq!(
            format!("{:?}", loaded.robot),
            format!("{whole:?}"),
            "{name}"
        );
    }
    let chain = load_str("chain", &chain).unwrap().robot;
    assert_eq!((chain.links.len(), chain.joints.len()), (701, 700));
    assert_eq!(chain.materials.len(), 2);
}
