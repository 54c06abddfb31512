//! The examples in README.md and docs/*.md, run with the built binary and compared with what it
//! prints, so that the documentation cannot drift from the program.
//!
//! Two markers, described for writers in CONTRIBUTING.md:
//!
//! - A fenced block opened with ```` ```console ```` holds examples. A line starting with `$ `
//!   is a command (`$ teq ...`, split like a shell: blanks separate words, '...' and "..."
//!   quote); the lines after it, up to the next `$ ` line or the end of the block, are its
//!   output: standard output, then standard error, then `[exit: N]` when the exit code N is
//!   not 0.
//! - A rendered region: `<!-- $ teq ... -->` on a line of its own, the output verbatim (so
//!   Markdown output renders as Markdown), and `<!-- end -->`.
//!
//! In expected output `[..]` matches any text within a line, and a line that is exactly `...`
//! matches any number of lines (none included). Trailing blanks are ignored. Commands run in the
//! repository root with `COLUMNS=100` and `NO_COLOR=1`.
//!
//! `TEQ_UPDATE_DOCS=1 cargo test --release --test it doc_examples` rewrites every expected
//! output that no longer matches with the real one (outputs that match, placeholders included,
//! are kept as written).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::teq;

/// The terminal width the examples are written for.
const COLUMNS: &str = "100";

/// One example: where its expected output lies in the file, and what it runs.
struct Example {
    /// 0-based line of the command.
    command_line: usize,
    /// The command as written after `$ ` (or inside the comment).
    command: String,
    /// Lines `start..end` of the file hold the expected output.
    start: usize,
    end: usize,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every docs/*.md, in a stable order.
fn documents() -> Vec<PathBuf> {
    let root = repo();
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    docs.insert(0, root.join("README.md"));
    docs
}

/// The examples of a document, in order.
fn examples(lines: &[&str]) -> Vec<Example> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim_end();
        if line == "```console" {
            i += 1;
            let mut current: Option<Example> = None;
            while i < lines.len() && lines[i].trim_end() != "```" {
                if let Some(cmd) = lines[i].strip_prefix("$ ") {
                    if let Some(mut e) = current.take() {
                        e.end = i;
                        out.push(e);
                    }
                    current = Some(Example {
                        command_line: i,
                        command: cmd.trim().to_string(),
                        start: i + 1,
                        end: i + 1,
                    });
                }
                i += 1;
            }
            if let Some(mut e) = current.take() {
                e.end = i;
                out.push(e);
            }
        } else if let Some(cmd) = line
            .strip_prefix("<!-- $ ")
            .and_then(|l| l.strip_suffix("-->"))
        {
            let start = i + 1;
            let mut end = start;
            while end < lines.len() && lines[end].trim_end() != "<!-- end -->" {
                end += 1;
            }
            assert!(
                end < lines.len(),
                "line {}: `<!-- $ {cmd}-->` has no `<!-- end -->`",
                i + 1
            );
            out.push(Example {
                command_line: i,
                command: cmd.trim().to_string(),
                start,
                end,
            });
            i = end;
        }
        i += 1;
    }
    out
}

/// Shell-like words: blanks separate, single and double quotes group (no escapes inside).
fn words(command: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut quote: Option<char> = None;
    for ch in command.chars() {
        match quote {
            Some(q) if ch == q => quote = None,
            Some(_) => word.push(ch),
            None if ch == '\'' || ch == '"' => {
                quote = Some(ch);
                in_word = true;
            }
            None if ch.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            None => {
                word.push(ch);
                in_word = true;
            }
        }
    }
    assert!(quote.is_none(), "unbalanced quote in `{command}`");
    if in_word {
        words.push(word);
    }
    words
}

/// Runs an example's command and returns what a reader of the docs sees: stdout, stderr, and
/// `[exit: N]` when N is not 0; trailing blanks removed.
fn run(command: &str) -> Result<Vec<String>, String> {
    let words = words(command);
    if words.first().map(String::as_str) != Some("teq") {
        return Err(format!("`{command}` does not start with `teq`"));
    }
    let out = teq()
        .args(&words[1..])
        .current_dir(repo())
        .env("COLUMNS", COLUMNS)
        .env("NO_COLOR", "1")
        .output()
        .map_err(|e| format!("`{command}`: {e}"))?;
    let mut text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.push_str(&String::from_utf8_lossy(&out.stderr));
    let mut lines: Vec<String> = text.lines().map(|l| l.trim_end().to_string()).collect();
    match out.status.code() {
        Some(0) => {}
        Some(n) => lines.push(format!("[exit: {n}]")),
        None => return Err(format!("`{command}` was killed by a signal")),
    }
    while lines.last().is_some_and(|l| l.is_empty()) {
        lines.pop();
    }
    Ok(lines)
}

/// Does `line` match `pattern`, where `[..]` stands for any text?
fn line_matches(pattern: &str, line: &str) -> bool {
    let mut parts = pattern.split("[..]");
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = line.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    for (k, part) in parts.iter().enumerate() {
        if k + 1 == parts.len() {
            return rest.len() >= part.len() && rest.ends_with(part);
        }
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    rest.is_empty()
}

/// Do the actual lines match the expected ones, where a line `...` stands for any lines?
fn matches(expected: &[String], actual: &[String]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((p, rest)) if p == "..." => (0..=actual.len()).any(|k| matches(rest, &actual[k..])),
        Some((p, rest)) => actual
            .split_first()
            .is_some_and(|(a, tail)| line_matches(p, a) && matches(rest, tail)),
    }
}

fn trimmed(lines: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = lines.iter().map(|l| l.trim_end().to_string()).collect();
    while v.last().is_some_and(|l| l.is_empty()) {
        v.pop();
    }
    v
}

/// Checks (or, with `update`, rewrites) one document; returns its failures.
fn check_document(path: &Path, update: bool) -> (usize, String) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let examples = examples(&lines);
    let name = path
        .strip_prefix(repo())
        .unwrap_or(path)
        .display()
        .to_string();
    let mut failures = String::new();
    let mut replacements: Vec<(usize, usize, Vec<String>)> = Vec::new();
    for e in &examples {
        let expected = trimmed(&lines[e.start..e.end]);
        let actual = match run(&e.command) {
            Ok(a) => a,
            Err(msg) => {
                let _ = writeln!(failures, "{name}:{}: {msg}", e.command_line + 1);
                continue;
            }
        };
        if matches(&expected, &actual) {
            continue;
        }
        if update {
            replacements.push((e.start, e.end, actual));
        } else {
            let _ = writeln!(
                failures,
                "{name}:{}: `{}`\n--- expected\n{}\n--- actual\n{}\n",
                e.command_line + 1,
                e.command,
                expected.join("\n"),
                actual.join("\n")
            );
        }
    }
    if !replacements.is_empty() {
        let mut out: Vec<String> = Vec::with_capacity(lines.len());
        let mut next = 0;
        for (start, end, actual) in replacements {
            out.extend(lines[next..start].iter().map(|l| l.to_string()));
            out.extend(actual);
            next = end;
        }
        out.extend(lines[next..].iter().map(|l| l.to_string()));
        let mut new = out.join("\n");
        new.push('\n');
        std::fs::write(path, new).unwrap();
    }
    (examples.len(), failures)
}

#[test]
fn the_examples_of_the_docs_print_what_they_show() {
    let update = std::env::var_os("TEQ_UPDATE_DOCS").is_some_and(|v| v == "1");
    let mut failures = String::new();
    let mut total = 0;
    for doc in documents() {
        let (n, f) = check_document(&doc, update);
        total += n;
        failures.push_str(&f);
    }
    assert!(
        total >= 5,
        "only {total} examples found in README.md and docs/"
    );
    assert!(
        failures.is_empty(),
        "doc examples differ from the real output \
         (TEQ_UPDATE_DOCS=1 cargo test --release --test it doc_examples rewrites them):\n\n{failures}"
    );
}

#[test]
fn placeholders_match_as_documented() {
    let s = |v: &[&str]| v.iter().map(|l| l.to_string()).collect::<Vec<_>>();
    assert!(line_matches("a [..] c", "a b b c"));
    assert!(line_matches("[..]", ""));
    assert!(line_matches("x[..]", "xyz"));
    assert!(!line_matches("a [..] c", "a b d"));
    assert!(!line_matches("abc", "abcd"));
    assert!(line_matches("a[..]a", "aa"));
    assert!(!line_matches("a[..]a", "a"));
    assert!(matches(&s(&["...", "z"]), &s(&["x", "y", "z"])));
    assert!(matches(&s(&["x", "..."]), &s(&["x"])));
    assert!(!matches(&s(&["x", "...", "w"]), &s(&["x", "y", "z"])));
    assert_eq!(
        words(r#"teq limits --jacobian "[[-1, 100],[0,-1]]" -m 'a b'"#),
        [
            "teq",
            "limits",
            "--jacobian",
            "[[-1, 100],[0,-1]]",
            "-m",
            "a b"
        ]
    );
}
