//! The robot specs in `robots/` parse and check against their URDFs.
use hinfgen::model::Model;
use hinfgen::spec::*;

fn load(name: &str) -> (Model, Spec) {
    let dir = format!("{}/robots", env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(format!("{dir}/{name}.urdf")).unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    let file = format!("robots/{name}.toml");
    let text = std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap();
    let spec = Spec::from_toml(&file, &text).unwrap_or_else(|e| panic!("{e}"));
    (model, spec)
}

#[test]
fn smoke() {
    for name in ["three_link_paper", "three_link", "quadruped"] {
        let (model, spec) = load(name);
        let checked = spec.check(&model).unwrap_or_else(|e| panic!("{e}"));
        println!("{name}: {checked:#?}");
    }
}
