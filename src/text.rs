//! How a value is quoted in a message: whole when short, else its first characters and `...`,
//! so that a message stays a few lines whatever was given (a 1e6-number `--x0`, a 20 MB line of
//! a TOML file, a baseline's whole command). Every message that quotes what a user gave goes
//! through [`clip`].

/// The most characters of a value a message quotes (the inline matrix parser's limit).
pub const QUOTE_MAX: usize = 60;

/// The most lines of a nested message (a library's or clap's error) restated inside another.
pub const MESSAGE_LINES: usize = 3;

/// `s` when it has at most `max` characters (at least 4), else its first `max - 3` and `...`.
pub fn clip(s: &str, max: usize) -> String {
    let max = max.max(4);
    match s.char_indices().nth(max) {
        None => s.to_string(),
        Some(_) => {
            let cut = s.char_indices().nth(max - 3).map_or(s.len(), |(i, _)| i);
            format!("{}...", &s[..cut])
        }
    }
}

/// The value as a message quotes it: [`clip`] to [`QUOTE_MAX`], except a value that names an
/// existing file or folder (`--stiffness K.mtx`, `--scene`), which is quoted as a [`path`], so
/// that its file name is never cut off however deep the folder.
pub fn value(s: &str) -> String {
    if s.len() <= 4 * PATH_MAX && std::path::Path::new(s).exists() {
        path(s)
    } else {
        clip(s, QUOTE_MAX)
    }
}

/// The most characters of a path a message quotes: whole up to this (a path is what the user
/// must find again, and the file name is at its end), else its start, `...` and its end.
pub const PATH_MAX: usize = 400;

/// [`path`] of a file name, read with U+FFFD for bytes that are not UTF-8.
pub fn shown_path(p: &std::path::Path) -> String {
    path(&p.to_string_lossy())
}

/// A path as a message quotes it: whole when at most [`PATH_MAX`] characters, else its first
/// characters, `...`, and its last 200 (which hold the file name).
pub fn path(s: &str) -> String {
    let n = s.chars().count();
    if n <= PATH_MAX {
        return s.to_string();
    }
    let tail = 200;
    let head: String = s.chars().take(PATH_MAX - tail - 3).collect();
    let end: String = s.chars().skip(n - tail).collect();
    format!("{head}...{end}")
}

/// The longest line of a printed message, in characters ([`message`]).
pub const LINE_MAX: usize = 400;

/// The most lines of a printed message ([`message`]).
pub const LINES_MAX: usize = 12;

/// A message as teq prints it (every error, clap's included, and every warning): each line
/// over [`LINE_MAX`] characters has its quoted values (`'...'`) shortened as [`value`] quotes
/// them and is then cut to [`LINE_MAX`]; after [`LINES_MAX`] lines, the count of the rest. The
/// last safeguard of "a message stays a few lines": a value quoted whole by any message (a
/// 1e5-character method name, clap's own 'invalid value') is cut here.
pub fn message(m: &str) -> String {
    let all: Vec<&str> = m.lines().collect();
    let mut out: Vec<String> = Vec::new();
    for (k, line) in all.iter().enumerate() {
        if k == LINES_MAX {
            out.push(format!("... ({} more lines)", all.len() - k));
            break;
        }
        let line = if line.chars().nth(LINE_MAX).is_some() {
            clip(&clip_quotes(line), LINE_MAX)
        } else {
            line.to_string()
        };
        out.push(line);
    }
    let mut s = out.join("\n");
    if m.ends_with('\n') {
        s.push('\n');
    }
    s
}

/// `line` with each span between single quotes quoted by [`value`].
fn clip_quotes(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(a) = rest.find('\'') {
        out.push_str(&rest[..=a]);
        let after = &rest[a + 1..];
        match after.find('\'') {
            Some(b) => {
                out.push_str(&value(&after[..b]));
                out.push('\'');
                rest = &after[b + 1..];
            }
            None => {
                out.push_str(&value(after));
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}

/// A message restated inside another: its first [`MESSAGE_LINES`] non-blank lines (each
/// clipped to 200 characters), and `...` when there were more.
pub fn lines(message: &str) -> String {
    let mut kept: Vec<String> = Vec::new();
    let mut more = false;
    for l in message
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.trim().is_empty())
    {
        if kept.len() == MESSAGE_LINES {
            more = true;
            break;
        }
        kept.push(clip(l, 200));
    }
    let mut out = kept.join("\n");
    if more {
        out.push_str("\n...");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_cut_on_character_boundaries() {
        assert_eq!(clip("abc", 10), "abc");
        assert_eq!(clip("abcdefghij", 10), "abcdefghij");
        assert_eq!(clip("abcdefghijk", 10), "abcdefg...");
        assert_eq!(clip(&"é".repeat(100), 10), format!("{}...", "é".repeat(7)));
        let big = vec!["1.5"; 1_000_000].join(",");
        assert!(value(&big).chars().count() <= QUOTE_MAX);
    }

    #[test]
    fn paths_keep_their_file_name() {
        let deep = format!("/{}/case.toml", "d/".repeat(150));
        assert_eq!(path(&deep), deep);
        let deeper = format!("/{}/case.toml", "d/".repeat(3000));
        let quoted = path(&deeper);
        assert!(quoted.ends_with("/case.toml") && quoted.contains("..."));
        assert!(quoted.chars().count() <= PATH_MAX);
    }

    #[test]
    fn printed_messages_stay_short() {
        let long = format!(
            "error: unknown method '{}' for -m; run 'teq methods'",
            "x".repeat(100_000)
        );
        let m = message(&long);
        assert!(m.len() < 200, "{m}");
        assert!(m.ends_with("for -m; run 'teq methods'"), "{m}");
        assert_eq!(message("short 'a' line\n"), "short 'a' line\n");
        let many = "line\n".repeat(100);
        assert_eq!(message(&many).lines().count(), LINES_MAX + 1);
        assert!(message(&"y".repeat(10_000)).chars().count() <= LINE_MAX);
    }

    #[test]
    fn nested_messages_keep_their_first_lines() {
        assert_eq!(lines("one\n\ntwo\n"), "one\ntwo");
        assert_eq!(lines("a\nb\nc\nd\ne"), "a\nb\nc\n...");
        assert!(lines(&"x".repeat(10_000)).len() < 210);
    }
}
