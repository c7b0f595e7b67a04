//! "Did you mean": the closest of a few valid names to a misspelt one, for error messages.
//!
//! Every layer that looks a name up (links and frames here and in pmp-urdf, bodies, gates and
//! keys in scenario files, options on the command line) words its hint the same way through
//! [`hint`]: the closest name when one is close, else the list when it is short.

/// How many choices a message lists in full; beyond this it only suggests.
pub const LIST_AT_MOST: usize = 12;

/// The edit distance between two names: insertions, deletions, substitutions and swaps of
/// neighbours (optimal string alignment), case-insensitive, `-` and `_` equal.
pub fn distance(a: &str, b: &str) -> usize {
    let fold = |c: char| if c == '-' { '_' } else { c.to_ascii_lowercase() };
    let a: Vec<char> = a.chars().map(fold).collect();
    let b: Vec<char> = b.chars().map(fold).collect();
    let w = b.len() + 1;
    // d[i * w + j]: the distance between a[..i] and b[..j].
    let mut d: Vec<usize> = vec![0; (a.len() + 1) * w];
    for i in 0..=a.len() {
        for j in 0..=b.len() {
            d[i * w + j] = if i == 0 || j == 0 {
                i + j
            } else {
                let mut best = (d[(i - 1) * w + j - 1] + usize::from(a[i - 1] != b[j - 1]))
                    .min(d[(i - 1) * w + j] + 1)
                    .min(d[i * w + j - 1] + 1);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    best = best.min(d[(i - 2) * w + j - 2] + 1);
                }
                best
            };
        }
    }
    d[a.len() * w + b.len()]
}

/// The candidate closest to `name`, if it is close enough to be what was meant: within a third
/// of the longer name's length (at least one edit), or containing it, or contained in it
/// (`tool` for `tool0`, `panda_hand` for `hand`).
pub fn closest<'a, I>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let lower = name.to_ascii_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = distance(name, c);
        let budget = (name.len().max(c.len()) / 3).max(1);
        let c_lower = c.to_ascii_lowercase();
        let nested = lower.len() >= 3 && (c_lower.contains(&lower) || lower.contains(&c_lower));
        if (d <= budget || nested) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// The tail of an "unknown name" message: `; did you mean `x`?`, then the valid names when there
/// are at most [`LIST_AT_MOST`] of them (`; known: a, b, c`); empty when neither helps.
pub fn hint<'a, I>(name: &str, candidates: I) -> String
where
    I: IntoIterator<Item = &'a str>,
{
    let all: Vec<&str> = candidates.into_iter().collect();
    let mut out = String::new();
    if let Some(c) = closest(name, all.iter().copied()) {
        out.push_str(&format!("; did you mean `{c}`?"));
    }
    if !all.is_empty() && all.len() <= LIST_AT_MOST {
        let listed: Vec<String> = all.iter().map(|c| format!("`{c}`")).collect();
        out.push_str(&format!(" (known: {})", listed.join(", ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(distance("tool0", "tool0"), 0);
        assert_eq!(distance("tool_0", "tool0"), 1);
        assert_eq!(distance("kitten", "sitting"), 3);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(distance("raech", "reach"), 1);
        assert_eq!(distance("Hand-Tip", "hand_tip"), 0);
    }

    #[test]
    fn suggests_a_close_name_and_nothing_for_a_stranger() {
        let links = ["base_link", "shoulder_link", "tool0", "wrist_3_link"];
        assert_eq!(closest("tool_0", links), Some("tool0"));
        assert_eq!(closest("wrist3_link", links), Some("wrist_3_link"));
        assert_eq!(closest("gripper", links), None);
        assert_eq!(closest("tool", links), Some("tool0"));
    }

    #[test]
    fn hint_suggests_then_lists_a_short_choice() {
        let gates = ["reach", "hold"];
        assert_eq!(hint("raech", gates), "; did you mean `reach`? (known: `reach`, `hold`)");
        assert_eq!(hint("zzz", gates), " (known: `reach`, `hold`)");
        let many: Vec<String> = (0..20).map(|i| format!("link_{i}")).collect();
        assert_eq!(hint("link_x", many.iter().map(String::as_str)), "; did you mean `link_0`?");
        assert_eq!(hint("qqqqqqqqq", many.iter().map(String::as_str)), "");
    }
}
