//! Aligned text and Markdown tables.

/// A table with a title, column headers, rows and notes below.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub title: Vec<String>,
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub notes: Vec<String>,
}

impl Table {
    pub fn new(headers: &[&str]) -> Self {
        Table {
            headers: headers.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        }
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

    /// Columns aligned: text left, numbers right.
    pub fn render_text(&self) -> String {
        let w = self.widths();
        let mut s = String::new();
        for t in &self.title {
            s.push_str(t);
            s.push('\n');
        }
        let line = |cells: &[String], s: &mut String| {
            let parts: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let numeric = c
                        .starts_with(|ch: char| ch.is_ascii_digit() || ch == '-' || ch == '.')
                        && c.len() > 1
                        || c.chars().all(|ch| ch.is_ascii_digit());
                    if numeric {
                        format!("{c:>w$}", w = w[i])
                    } else {
                        format!("{c:<w$}", w = w[i])
                    }
                })
                .collect();
            s.push_str(parts.join("  ").trim_end());
            s.push('\n');
        };
        line(&self.headers, &mut s);
        let rule: Vec<String> = w.iter().map(|n| "-".repeat(*n)).collect();
        s.push_str(&rule.join("  "));
        s.push('\n');
        for row in &self.rows {
            line(row, &mut s);
        }
        for n in &self.notes {
            s.push_str(n);
            s.push('\n');
        }
        s
    }

    /// A GitHub-flavoured Markdown table, ready to paste into notes.
    pub fn render_markdown(&self) -> String {
        let mut s = String::new();
        for t in &self.title {
            s.push_str(&format!("**{t}**\n\n"));
        }
        let esc = |c: &String| c.replace('|', "\\|");
        s.push_str(&format!(
            "| {} |\n",
            self.headers.iter().map(esc).collect::<Vec<_>>().join(" | ")
        ));
        s.push_str(&format!(
            "|{}\n",
            self.headers.iter().map(|_| "---|").collect::<String>()
        ));
        for row in &self.rows {
            s.push_str(&format!(
                "| {} |\n",
                row.iter().map(esc).collect::<Vec<_>>().join(" | ")
            ));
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
