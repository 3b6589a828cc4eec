//! urdf-rs's reading of a validated URDF, a few hundred elements at a time.
//!
//! urdf-rs builds an element tree of the whole text, writes it back out and parses that
//! again with serde: some 55 bytes of memory per byte of URDF (2.9 GB for a 50 MB file,
//! issue 13). It treats each top-level `<link>`, `<joint>` and `<material>` on its own
//! (version conversions and checks inside the element, then links, joints and materials
//! each in document order), so reading the text without those elements (the
//! "skeleton": `<robot>`, its other children, the prolog) and the elements in chunks under
//! a copy of the `<robot>` start tag, and concatenating the lists, gives the same
//! [`urdf_rs::Robot`] with the memory of one chunk. Should any piece fail, or the
//! document use namespaces (whose declarations a chunk might not see), the whole text is
//! read at once, so errors are urdf-rs's own for the whole file.

use std::ops::Range;

use roxmltree::Document;

/// Top-level elements per urdf-rs call.
const CHUNK: usize = 256;

/// The byte ranges of the top-level `<link>`, `<joint>` and `<material>` elements, or
/// `None` when the whole text must be read at once (a namespace on the root or one of
/// its children, or no such element).
pub(crate) fn pieces(doc: &Document<'_>) -> Option<Vec<Range<usize>>> {
    let robot = doc.root_element();
    if robot.tag_name().namespace().is_some() {
        return None;
    }
    let mut out = Vec::new();
    for c in robot.children().filter(|c| c.is_element()) {
        if c.tag_name().namespace().is_some() {
            return None;
        }
        if matches!(c.tag_name().name(), "link" | "joint" | "material") {
            out.push(c.range());
        }
    }
    (!out.is_empty()).then_some(out)
}

/// The robot as `urdf_rs::read_from_string(text)` reads it; `robot_tag` is the range of
/// the `<robot …>` start tag, `pieces` as [`pieces`] gives them.
pub(crate) fn robot(
    text: &str,
    robot_tag: &Range<usize>,
    pieces: Option<&[Range<usize>]>,
) -> urdf_rs::Result<urdf_rs::Robot> {
    match pieces.and_then(|p| in_chunks(text, robot_tag, p)) {
        Some(robot) => Ok(robot),
        None => urdf_rs::read_from_string(text),
    }
}

fn in_chunks(
    text: &str,
    robot_tag: &Range<usize>,
    pieces: &[Range<usize>],
) -> Option<urdf_rs::Robot> {
    let tag = text.get(robot_tag.clone())?;
    if tag.ends_with("/>") {
        return None;
    }
    // Everything but the pieces: the prolog, <robot>, its other children, </robot>.
    let mut skeleton = String::with_capacity(text.len().min(1 << 16));
    let mut at = 0;
    for p in pieces {
        skeleton.push_str(text.get(at..p.start)?);
        at = p.end;
    }
    skeleton.push_str(text.get(at..)?);
    let mut robot = urdf_rs::read_from_string(&skeleton).ok()?;
    drop(skeleton);
    if !(robot.links.is_empty() && robot.joints.is_empty() && robot.materials.is_empty()) {
        return None;
    }
    let mut chunk = String::new();
    for group in pieces.chunks(CHUNK) {
        chunk.clear();
        chunk.push_str(tag);
        for p in group {
            chunk.push_str(text.get(p.clone())?);
        }
        chunk.push_str("</robot>");
        let part = urdf_rs::read_from_string(&chunk).ok()?;
        robot.links.extend(part.links);
        robot.joints.extend(part.joints);
        robot.materials.extend(part.materials);
    }
    Some(robot)
}
