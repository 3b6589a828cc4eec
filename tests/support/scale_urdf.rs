//! Generated robots for the scale tests and the `scale` benchmark (issue 13): a serial
//! revolute chain and a wide tree (four children per link) of `n` links each, and a
//! spec naming only the first joint (no constraint) or pinning a link.

/// A link with an inertia, and the revolute joint `j{i}` from `parent` to it; `pad`
/// `<visual>` boxes make the file larger without changing the dynamics.
fn link_and_joint(out: &mut String, i: usize, parent: &str, pad: usize) {
    use std::fmt::Write;
    let axis = ["1 0 0", "0 1 0", "0 0 1"][i % 3];
    let _ = write!(
        out,
        "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\"{m}\"/>\
         <inertia ixx=\"0.01\" iyy=\"0.012\" izz=\"0.008\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>",
        m = 1.0 + 0.001 * (i % 1000) as f64,
    );
    for _ in 0..pad {
        out.push_str("<visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry></visual>");
    }
    let _ = writeln!(
        out,
        "</link>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/>\
         <child link=\"l{i}\"/><origin xyz=\"0 0.02 0.2\" rpy=\"0.1 0 0\"/><axis xyz=\"{axis}\"/>\
         <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"5\"/></joint>"
    );
}

/// A serial chain `base → l0 → … → l{n−1}` of revolute joints `j0 … j{n−1}`.
pub fn chain_urdf(n: usize, pad: usize) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n<link name=\"base\"/>\n");
    for i in 0..n {
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        link_and_joint(&mut s, i, &parent, pad);
    }
    s + "</robot>\n"
}

/// A tree of `n` links in which link `l{k}` has the children `l{4k+4} … l{4k+7}` (and
/// `base` the first four): depth about log₄ n.
pub fn wide_tree_urdf(n: usize) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"tree\">\n<link name=\"base\"/>\n");
    for i in 0..n {
        let parent = if i < 4 {
            "base".to_string()
        } else {
            format!("l{}", i / 4 - 1)
        };
        link_and_joint(&mut s, i, &parent, 0);
    }
    s + "</robot>\n"
}

/// A spec with `j0` actuated, measured and disturbed; with `pin`, that link's origin held
/// in x, y and z (three constraint rows).
pub fn spec_toml(pin: Option<&str>) -> String {
    let mut s = String::from(
        "actuated = [\"j0\"]\n\n[[sensor]]\nname = \"q0\"\nrow = { \"q.j0\" = 1.0 }\n\n\
         [[disturbance]]\nname = \"w\"\nkind = \"joint\"\njoint = \"j0\"\n",
    );
    if let Some(link) = pin {
        s += &format!(
            "\n[[constraint]]\nname = \"tip\"\nkind = \"pin\"\nlink = \"{link}\"\naxes = [\"x\", \"y\", \"z\"]\n"
        );
    }
    s
}
