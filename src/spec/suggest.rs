//! "Did you mean `…`?" suggestions from a list of valid names.

/// The candidate closest to `name`, if it is close enough to be a plausible typo:
/// Damerau–Levenshtein distance at most a third of the name's length (at least 1 for
/// names of 3 characters or more; 1- and 2-character names only match up to case), or a
/// case-insensitive match. Ties go to the earlier candidate.
pub(crate) fn closest<'a, I>(name: &str, candidates: I) -> Option<String>
where
    I: IntoIterator<Item = &'a str>,
{
    let len = name.chars().count();
    let limit = if len >= 3 { (len / 3).max(1) } else { 0 };
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        // the distance is at least the difference in length: skip the O(n·m) distance
        // when it cannot be within the limit (a 100 000-character typo took 20 s)
        let clen = c.chars().count();
        if clen.abs_diff(len) > limit && clen != len {
            continue;
        }
        let d = if c.to_lowercase() == lower {
            0
        } else {
            strsim::damerau_levenshtein(name, c)
        };
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c.to_string())
}

/// A help line: "did you mean `x`?" when a candidate is close, otherwise the list of
/// valid names (up to a dozen), otherwise `None`.
pub fn help<'a, I>(name: &str, candidates: I, what: &str) -> Option<String>
where
    I: IntoIterator<Item = &'a str> + Clone,
{
    if let Some(c) = closest(name, candidates.clone()) {
        return Some(format!("did you mean `{c}`?"));
    }
    let all: Vec<&str> = candidates.into_iter().collect();
    match all.len() {
        0 => None,
        1..=12 => Some(format!(
            "{what} are: {}",
            all.iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
        n => Some(format!(
            "there are {n} {what}; none is close to `{}`",
            shorten(name)
        )),
    }
}

/// `name`, or its first 40 characters and `…` when longer: a message quotes the name it
/// is about, the label shows where it is.
pub(crate) fn shorten(name: &str) -> String {
    match name.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &name[..i]),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_name_gets_a_short_answer() {
        let huge = "b".repeat(100_000);
        let links: Vec<String> = (0..20).map(|i| format!("link{i}")).collect();
        assert_eq!(closest(&huge, links.iter().map(String::as_str)), None);
        let help = help(&huge, links.iter().map(String::as_str), "the links").unwrap();
        assert!(help.len() < 100, "{help}");
        assert!(help.ends_with("bbbb…`"), "{help}");
    }

    #[test]
    fn typos_are_found() {
        assert_eq!(
            closest("gravty", ["gravity", "actuated"]).as_deref(),
            Some("gravity")
        );
        assert_eq!(
            closest("pinn", ["pin", "tie", "joint"]).as_deref(),
            Some("pin")
        );
        assert_eq!(
            closest("jiont1", ["joint1", "joint2"]).as_deref(),
            Some("joint1")
        );
        assert_eq!(closest("Tip", ["tip", "link1"]).as_deref(), Some("tip"));
        assert_eq!(closest("banana", ["pin", "tie"]), None);
        assert_eq!(closest("w", ["x", "y", "z"]), None);
        assert_eq!(closest("Y", ["x", "y", "z"]).as_deref(), Some("y"));
    }
}
