//! Where a key is written in a scenario's TOML text: its line, for the messages of errors and
//! warnings found after parsing (toml's own messages already show theirs).

/// The 1-based line of the key `key` (a path such as `tasks[2].matrix` or
/// `bodies[0].limits.velocity[3]`) in the TOML text, when it is written there as `key = …`
/// (a default has no line). Tables of arrays (`[[tasks]]`) are counted; inline values are not
/// entered (`goal[0]` is the line of `goal`).
pub(crate) fn line_of(text: &str, key: &str) -> Option<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let header = |l: &str| {
        let t = l.trim_start();
        t.starts_with('[').then(|| t.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_owned())
    };
    let segments: Vec<&str> = key.split('.').collect();
    // The lines of the current table: from `start` to the next header.
    let (mut start, mut prefix) = (0usize, String::new());
    for (k, segment) in segments.iter().enumerate() {
        let (name, index) = match segment.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*segment, None),
        };
        let table = format!("{prefix}{name}");
        let is_header = |l: &str| header(l).as_deref() == Some(table.as_str());
        // A table (of arrays) of this name after `start`: enter it.
        let found = lines[start..]
            .iter()
            .enumerate()
            .filter(|(_, l)| is_header(l))
            .map(|(i, _)| start + i)
            .nth(index.unwrap_or(0));
        if k + 1 < segments.len()
            && let Some(at) = found
        {
            start = at + 1;
            prefix = format!("{table}.");
            continue;
        }
        // A key of the current table: before its next header.
        let end = lines[start..].iter().position(|l| header(l).is_some()).map_or(lines.len(), |i| start + i);
        return lines[start..end]
            .iter()
            .position(|l| l.trim_start().strip_prefix(name).is_some_and(|r| r.trim_start().starts_with('=')))
            .map(|i| start + i + 1)
            .or_else(|| found.map(|at| at + 1));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::line_of;

    #[test]
    fn keys_are_found_on_their_lines() {
        let text = "duration = 1.0\n\n[[bodies]]\nname = \"a\"\n[bodies.limits]\nvelocity = 2\n\n[[bodies]]\nname = \"b\"\n\
                    q0_deg = [1, 2]\n[[tasks]]\nkind = \"pose\"\n[[tasks]]\nkind = \"pose\"\nmatrix = [[1, 0, 0]]\n";
        assert_eq!(line_of(text, "duration"), Some(1));
        assert_eq!(line_of(text, "bodies[0].name"), Some(4));
        assert_eq!(line_of(text, "bodies[0].limits.velocity"), Some(6));
        assert_eq!(line_of(text, "bodies[1].q0_deg"), Some(10));
        assert_eq!(line_of(text, "bodies[1].q0_deg[1]"), Some(10));
        assert_eq!(line_of(text, "tasks[1].matrix"), Some(15));
        // A key not written (a default) has no line; its table's header stands in.
        assert_eq!(line_of(text, "tasks[0].gate"), None);
        assert_eq!(line_of(text, "tasks[1]"), Some(13));
        assert_eq!(line_of(text, "record_interval"), None);
    }
}
