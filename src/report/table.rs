//! Aligned text and Markdown tables, fitted to the terminal and coloured there.
//!
//! A table knows which of its columns matter least ([`Table::drop_order`]): on a terminal
//! narrower than the table those go first, then the widest text column wraps at word
//! boundaries, and a note says what was left out. Piped output keeps every column. Status
//! words (`unstable`, `non-monotone`, ...) are coloured when the [`Style`] says so; colour
//! codes never count towards a column's width.

/// How a table is drawn: the width it must fit (None: any) and whether to colour it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Style {
    pub width: Option<usize>,
    pub color: bool,
}

impl Style {
    /// Every column, no colour: files, pipes, tests.
    pub const PLAIN: Style = Style {
        width: None,
        color: false,
    };
}

/// The narrowest width a table is fitted to; a smaller `COLUMNS` is taken as this.
pub const MIN_WIDTH: usize = 40;

/// Horizontal alignment of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Right,
}

/// A table with a title, column headers, rows and notes below.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub title: Vec<String>,
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub notes: Vec<String>,
    /// Headers of the columns a narrow terminal drops, the least useful first (of columns
    /// with the same header, the last goes first).
    pub drop_order: Vec<&'static str>,
}

impl Table {
    pub fn new(headers: &[&str]) -> Self {
        Table {
            headers: headers.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        }
    }

    /// Set the columns a narrow terminal drops, least useful first.
    pub fn drop_first(mut self, headers: &[&'static str]) -> Self {
        self.drop_order = headers.to_vec();
        self
    }

    fn widths(&self) -> Vec<usize> {
        let mut w: Vec<usize> = self.headers.iter().map(|h| h.chars().count()).collect();
        for row in &self.rows {
            for (i, c) in row.iter().enumerate() {
                w[i] = w[i].max(c.chars().count());
            }
        }
        w
    }

    fn longest_words(&self) -> Vec<usize> {
        let mut w: Vec<usize> = self.headers.iter().map(|h| h.chars().count()).collect();
        for row in &self.rows {
            for (i, c) in row.iter().enumerate() {
                let longest = c.split(' ').map(|p| p.chars().count()).max().unwrap_or(0);
                w[i] = w[i].max(longest);
            }
        }
        w
    }

    /// Right-aligned columns: those whose cells are all numbers (or `-`, `inf`).
    fn alignments(&self) -> Vec<Align> {
        (0..self.headers.len())
            .map(|i| {
                let numeric = self
                    .rows
                    .iter()
                    .filter_map(|r| r.get(i))
                    .filter(|c| !matches!(c.as_str(), "-" | ""))
                    .all(|c| is_number(c));
                let any = self
                    .rows
                    .iter()
                    .filter_map(|r| r.get(i))
                    .any(|c| is_number(c));
                if numeric && any {
                    Align::Right
                } else {
                    Align::Left
                }
            })
            .collect()
    }

    /// The text table, fitted to `style.width` and coloured per `style.color`.
    pub fn render_text(&self, style: &Style) -> String {
        let layout = Layout::fit_words(
            &self.headers,
            self.widths(),
            self.longest_words(),
            self.alignments(),
            &self.drop_order,
            style,
        );
        let mut s = String::new();
        for t in &self.title {
            layout.note(t, &mut s);
        }
        layout.header(&self.headers, &mut s);
        for row in &self.rows {
            layout.row(row, style.color, &mut s);
        }
        for n in &self.notes {
            layout.note(n, &mut s);
        }
        layout.dropped_note(&mut s);
        s
    }

    /// A GitHub-flavoured Markdown table, ready to paste into notes (always every column).
    pub fn render_markdown(&self) -> String {
        let mut s = String::new();
        for t in &self.title {
            s.push_str(&format!("**{t}**\n\n"));
        }
        s.push_str(&markdown_row(&self.headers));
        s.push_str(&format!(
            "|{}\n",
            self.headers.iter().map(|_| "---|").collect::<String>()
        ));
        for row in &self.rows {
            s.push_str(&markdown_row(row));
        }
        if !self.notes.is_empty() {
            s.push('\n');
            for n in &self.notes {
                s.push_str(&format!("{n}\n"));
            }
        }
        s
    }
}

/// One Markdown table row.
pub fn markdown_row(cells: &[String]) -> String {
    let esc = |c: &String| c.replace('|', "\\|");
    format!(
        "| {} |\n",
        cells.iter().map(esc).collect::<Vec<_>>().join(" | ")
    )
}

fn is_number(c: &str) -> bool {
    matches!(c, "inf" | "-inf" | "nan") || c.parse::<f64>().is_ok()
}

/// Which columns are shown, how wide, and how aligned.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Shown columns: (index in the row, width, alignment, wrapped).
    cols: Vec<(usize, usize, Align, bool)>,
    dropped: Vec<String>,
    width: Option<usize>,
}

const GAP: usize = 2;

impl Layout {
    /// Fit columns of the given natural widths to `style.width`: drop columns in `drop_order`
    /// until the table fits, then wrap the widest left-aligned column.
    pub fn fit(
        headers: &[String],
        widths: Vec<usize>,
        align: Vec<Align>,
        drop_order: &[&str],
        style: &Style,
    ) -> Layout {
        Self::fit_words(headers, widths.clone(), widths, align, drop_order, style)
    }

    /// [`Layout::fit`] knowing each column's longest word (the narrowest it can wrap to).
    pub fn fit_words(
        headers: &[String],
        widths: Vec<usize>,
        words: Vec<usize>,
        align: Vec<Align>,
        drop_order: &[&str],
        style: &Style,
    ) -> Layout {
        let mut shown: Vec<usize> = (0..headers.len()).collect();
        let total = |shown: &[usize], w: &[usize]| {
            shown.iter().map(|&i| w[i]).sum::<usize>() + GAP * shown.len().saturating_sub(1)
        };
        let mut w = widths;
        let mut dropped = Vec::new();
        let mut wrapped = vec![false; headers.len()];
        if let Some(max) = style.width {
            let max = max.max(MIN_WIDTH);
            for d in drop_order {
                if total(&shown, &w) <= max {
                    break;
                }
                if let Some(p) = shown.iter().rposition(|&i| headers[i] == *d) {
                    dropped.push(headers[shown[p]].clone());
                    shown.remove(p);
                }
            }
            // Then narrow the widest text column, one character at a time, down to its
            // longest word: wrapping never cuts a word.
            while total(&shown, &w) > max {
                let Some(&i) = shown
                    .iter()
                    .filter(|&&i| align[i] == Align::Left && i > 0 && w[i] > words[i].max(12))
                    .max_by_key(|&&i| w[i])
                else {
                    break;
                };
                w[i] -= 1;
                wrapped[i] = true;
            }
        }
        Layout {
            cols: shown
                .into_iter()
                .map(|i| (i, w[i], align[i], wrapped[i]))
                .collect(),
            dropped,
            width: style.width,
        }
    }

    /// The header line and the rule under it.
    pub fn header(&self, headers: &[String], s: &mut String) {
        self.row(headers, false, s);
        let rule: Vec<String> = self.cols.iter().map(|c| "-".repeat(c.1)).collect();
        s.push_str(&rule.join(&" ".repeat(GAP)));
        s.push('\n');
    }

    /// One row (several lines where a wrapped cell needs them).
    pub fn row(&self, cells: &[String], color: bool, s: &mut String) {
        let empty = String::new();
        let pieces: Vec<Vec<String>> = self
            .cols
            .iter()
            .map(|&(i, w, _, wrap)| {
                let c = cells.get(i).unwrap_or(&empty);
                if wrap {
                    wrap_words(c, w)
                } else {
                    vec![c.clone()]
                }
            })
            .collect();
        let lines = pieces.iter().map(Vec::len).max().unwrap_or(1);
        for l in 0..lines {
            let mut line = String::new();
            for (k, &(_, w, align, _)) in self.cols.iter().enumerate() {
                if k > 0 {
                    line.push_str(&" ".repeat(GAP));
                }
                let c = pieces[k].get(l).map(String::as_str).unwrap_or("");
                let pad = w.saturating_sub(c.chars().count());
                let painted = if color { paint(c) } else { c.to_string() };
                match align {
                    Align::Right => {
                        line.push_str(&" ".repeat(pad));
                        line.push_str(&painted);
                    }
                    Align::Left => {
                        line.push_str(&painted);
                        line.push_str(&" ".repeat(pad));
                    }
                }
            }
            s.push_str(line.trim_end());
            s.push('\n');
        }
    }

    /// A line of text under the table, wrapped to the width the table was fitted to.
    pub fn note(&self, text: &str, s: &mut String) {
        match self.width {
            Some(w) if text.chars().count() > w.max(MIN_WIDTH) => {
                // Continuation lines keep the note's own indentation.
                let indent = text.len() - text.trim_start().len();
                let lines = wrap_words(text.trim_start(), w.max(MIN_WIDTH) - indent - 2);
                for (k, l) in lines.iter().enumerate() {
                    s.push_str(&" ".repeat(indent + if k > 0 { 2 } else { 0 }));
                    s.push_str(l);
                    s.push('\n');
                }
            }
            _ => {
                s.push_str(text);
                s.push('\n');
            }
        }
    }

    /// What a narrow terminal left out, and how to see it.
    pub fn dropped_note(&self, s: &mut String) {
        if !self.dropped.is_empty() {
            self.note(
                &format!(
                    "(not shown at {} columns: {}; widen the terminal, or pipe or use -f csv for every column)",
                    self.width.unwrap_or(0),
                    self.dropped.join(", ")
                ),
                s,
            );
        }
    }
}

/// Break `text` into lines of at most `width` characters at spaces (a longer word is cut).
pub fn wrap_words(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split(' ') {
        let mut word = word.to_string();
        loop {
            let need = if cur.is_empty() {
                word.chars().count()
            } else {
                cur.chars().count() + 1 + word.chars().count()
            };
            if need <= width {
                if !cur.is_empty() {
                    cur.push(' ');
                }
                cur.push_str(&word);
                break;
            }
            if !cur.is_empty() {
                lines.push(std::mem::take(&mut cur));
                continue;
            }
            // A word longer than the column: cut it.
            let head: String = word.chars().take(width).collect();
            word = word.chars().skip(width).collect();
            lines.push(head);
            if word.is_empty() {
                break;
            }
        }
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

const RED: &str = "\x1b[31m";
const BOLD_RED: &str = "\x1b[1;31m";
const YELLOW: &str = "\x1b[33m";
const GREEN: &str = "\x1b[32m";
const RESET: &str = "\x1b[0m";

/// A cell coloured by the word it starts with: failures red, oscillation and poor verdicts
/// yellow, passes green; anything else as it is.
pub fn paint(cell: &str) -> String {
    let first = cell.split([' ', '(', ',']).next().unwrap_or("");
    let code = match first {
        "unstable" | "grew" | "overflow" | "solver-failed" | "FAIL" | "error" | "never" => RED,
        "very" if cell.starts_with("very bad") => BOLD_RED,
        "non-monotone" | "bad" | "oscillates" | "missing" => YELLOW,
        "pass" | "great" => GREEN,
        _ => return cell.to_string(),
    };
    format!("{code}{cell}{RESET}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        let mut t = Table::new(&["method", "dt", "note", "wall_s", "status"])
            .drop_first(&["wall_s", "note"]);
        t.rows.push(vec![
            "rk4".into(),
            "0.5".into(),
            "a long note about the run that takes room".into(),
            "1e-3".into(),
            "unstable".into(),
        ]);
        t
    }

    #[test]
    fn plain_tables_keep_every_column() {
        let s = table().render_text(&Style::PLAIN);
        assert!(s.contains("wall_s") && s.contains("a long note about"));
        assert!(!s.contains('\x1b'));
    }

    #[test]
    fn narrow_tables_drop_the_least_useful_columns_first_and_say_so() {
        let s = table().render_text(&Style {
            width: Some(50),
            color: false,
        });
        for line in s.lines().filter(|l| !l.starts_with('(')) {
            assert!(line.chars().count() <= 50, "{line:?} is wider than 50");
        }
        assert!(!s.contains("wall_s  ") && s.contains("not shown at 50 columns: wall_s, note"));
        // With only wall_s to drop, the note wraps at word boundaries instead.
        let mut t = table();
        t.drop_order = vec!["wall_s"];
        let s = t.render_text(&Style {
            width: Some(50),
            color: false,
        });
        assert!(
            s.contains("a long note") && !s.contains("a long note about the run that takes room")
        );
        for line in s
            .lines()
            .filter(|l| !l.starts_with('(') && !l.starts_with("  "))
        {
            assert!(line.chars().count() <= 50, "{line:?} is wider than 50");
        }
    }

    #[test]
    fn colour_codes_do_not_count_towards_widths() {
        let plain = table().render_text(&Style::PLAIN);
        let colored = table().render_text(&Style {
            width: None,
            color: true,
        });
        assert!(colored.contains("\x1b[31munstable\x1b[0m"));
        assert_eq!(
            colored.replace(RED, "").replace(RESET, ""),
            plain,
            "colour changes nothing but the codes"
        );
    }

    #[test]
    fn words_wrap_at_spaces_and_long_words_are_cut() {
        assert_eq!(wrap_words("ab cd ef", 5), vec!["ab cd", "ef"]);
        assert_eq!(wrap_words("abcdefgh", 3), vec!["abc", "def", "gh"]);
        assert_eq!(wrap_words("", 3), vec![""]);
    }
}
