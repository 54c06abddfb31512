//! Reports whose rows are written as they are produced (`sweep`): the head first, then each
//! row in order, so that memory stays flat in the number of rows. Every format is the one the
//! whole report would give: JSON is byte for byte what `serde_json::to_string_pretty` writes
//! for the head's fields followed by `"rows": [...]`, and the table's columns have widths
//! fixed before the first row (so that number formatting never widens a column).

use std::io::Write;

use serde::Serialize;

use super::Format;
use super::table::{Align, Layout, Style, markdown_row};

/// One column of a streamed table: its header, its widest cell, and its alignment.
#[derive(Clone, Debug)]
pub struct Column {
    pub header: &'static str,
    pub width: usize,
    pub align: Align,
}

impl Column {
    pub fn left(header: &'static str, width: usize) -> Column {
        Column {
            header,
            width: width.max(header.len()),
            align: Align::Left,
        }
    }
    pub fn right(header: &'static str, width: usize) -> Column {
        Column {
            header,
            width: width.max(header.len()),
            align: Align::Right,
        }
    }
}

/// A report that streams: a head and rows.
pub trait Stream {
    type Row: Serialize;
    type CsvRow: Serialize;
    /// What JSON writes before the rows (a struct: its fields come first).
    fn head(&self) -> impl Serialize + '_;
    fn csv_row(&self, row: &Self::Row) -> Self::CsvRow;
    /// Lines above a table.
    fn title(&self) -> Vec<String>;
    fn columns(&self) -> Vec<Column>;
    fn cells(&self, row: &Self::Row) -> Vec<String>;
    /// Lines below a table.
    fn notes(&self) -> Vec<String>;
    /// Headers of the columns a narrow terminal drops, the least useful first.
    fn drop_order(&self) -> &'static [&'static str] {
        &[]
    }
}

/// Writes the rows of a [`Stream`] in one format.
pub struct RowWriter<'a, S: Stream, W: Write> {
    stream: &'a S,
    sink: &'a mut W,
    /// What a write error names.
    name: String,
    format: Format,
    style: Style,
    layout: Option<Layout>,
    csv: Option<csv::Writer<Vec<u8>>>,
    rows: u64,
}

fn indent(text: &str, by: &str) -> String {
    text.lines()
        .map(|l| format!("{by}{l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The braces of the JSON document: the head leaves the stream's head object open (its
/// closing brace dropped) for the rows, the tail closes it.
const JSON_OPEN: &str = "{";
const JSON_CLOSE: char = '}';

/// The JSON head: the stream's head object, left open, and the opening of its `rows` array.
fn json_head<S: Stream>(stream: &S) -> anyhow::Result<String> {
    let mut head = String::new();
    let h = serde_json::to_string_pretty(&stream.head())?;
    let body = h
        .trim_end()
        .strip_suffix(JSON_CLOSE)
        .unwrap_or(JSON_OPEN)
        .trim_end();
    head.push_str(body);
    if body != JSON_OPEN {
        head.push(',');
    }
    head.push_str("\n  \"rows\": [");
    Ok(head)
}

/// The table's title lines and header into `head`, and its layout for the rows.
fn table_head<S: Stream>(stream: &S, style: &Style, head: &mut String) -> Layout {
    let cols = stream.columns();
    let headers: Vec<String> = cols.iter().map(|c| c.header.to_string()).collect();
    let layout = Layout::fit(
        &headers,
        cols.iter().map(|c| c.width).collect(),
        cols.iter().map(|c| c.align).collect(),
        stream.drop_order(),
        style,
    );
    for t in stream.title() {
        layout.note(&t, head);
    }
    layout.header(&headers, head);
    layout
}

/// The Markdown title lines, header row and separator row.
fn markdown_head<S: Stream>(stream: &S) -> String {
    let mut head = String::new();
    for t in stream.title() {
        head.push_str(&format!("**{t}**\n\n"));
    }
    let cols = stream.columns();
    let headers: Vec<String> = cols.iter().map(|c| c.header.to_string()).collect();
    head.push_str(&markdown_row(&headers));
    head.push_str(&format!(
        "|{}\n",
        headers.iter().map(|_| "---|").collect::<String>()
    ));
    head
}

impl<'a, S: Stream, W: Write> RowWriter<'a, S, W> {
    /// Write the head to `sink` (which write errors call `name`).
    pub fn start(
        stream: &'a S,
        sink: &'a mut W,
        name: String,
        format: Format,
        style: Style,
    ) -> anyhow::Result<Self> {
        let mut w = RowWriter {
            stream,
            sink,
            name,
            format,
            style,
            layout: None,
            csv: None,
            rows: 0,
        };
        let mut head = String::new();
        match format {
            Format::Json => head = json_head(stream)?,
            Format::Csv => w.csv = Some(csv::Writer::from_writer(Vec::new())),
            Format::Table => w.layout = Some(table_head(stream, &style, &mut head)),
            Format::Markdown => head = markdown_head(stream),
        }
        w.put(head.as_bytes())?;
        Ok(w)
    }

    fn put(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        self.sink
            .write_all(bytes)
            .map_err(|e| anyhow::Error::new(e).context(format!("could not write to {}", self.name)))
    }

    /// Write one row.
    pub fn row(&mut self, row: &S::Row) -> anyhow::Result<()> {
        let mut text = String::new();
        match self.format {
            Format::Json => {
                text.push_str(if self.rows == 0 { "\n" } else { ",\n" });
                text.push_str(&indent(&serde_json::to_string_pretty(row)?, "    "));
            }
            Format::Csv => {
                // A writer per row, with the header line on the first only.
                let mut w = self.csv.take().expect("csv writer");
                w.serialize(self.stream.csv_row(row))?;
                let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
                self.csv = Some(
                    csv::WriterBuilder::new()
                        .has_headers(false)
                        .from_writer(Vec::new()),
                );
                self.rows += 1;
                return self.put(&bytes);
            }
            Format::Table => {
                let cells = self.stream.cells(row);
                self.layout
                    .as_ref()
                    .expect("layout")
                    .row(&cells, self.style.color, &mut text);
            }
            Format::Markdown => text.push_str(&markdown_row(&self.stream.cells(row))),
        }
        self.rows += 1;
        self.put(text.as_bytes())
    }

    /// Flush what was written so far (rows reach a terminal as they come).
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.sink
            .flush()
            .map_err(|e| anyhow::Error::new(e).context(format!("could not write to {}", self.name)))
    }

    /// Write the tail (closing brackets, notes).
    pub fn finish(mut self) -> anyhow::Result<()> {
        let mut tail = String::new();
        match self.format {
            Format::Json => {
                tail.push_str(if self.rows == 0 {
                    "]\n}\n"
                } else {
                    "\n  ]\n}\n"
                });
            }
            Format::Csv => {
                if self.rows == 0 {
                    // No rows: the header line alone, from the column names of the table.
                    let names: Vec<&str> = self.stream.columns().iter().map(|c| c.header).collect();
                    tail.push_str(&names.join(","));
                    tail.push('\n');
                }
            }
            Format::Table => {
                let l = self.layout.as_ref().expect("layout");
                for n in self.stream.notes() {
                    l.note(&n, &mut tail);
                }
                l.dropped_note(&mut tail);
            }
            Format::Markdown => {
                let notes = self.stream.notes();
                if !notes.is_empty() {
                    tail.push('\n');
                    for n in notes {
                        tail.push_str(&format!("{n}\n"));
                    }
                }
            }
        }
        self.put(tail.as_bytes())?;
        self.flush()
    }
}

/// The whole stream rendered at once (for tests and figures that hold their rows).
pub fn render_all<S: Stream>(
    stream: &S,
    rows: &[S::Row],
    format: Format,
    style: Style,
) -> anyhow::Result<String> {
    let mut out = Vec::new();
    let mut w = RowWriter::start(stream, &mut out, "memory".into(), format, style)?;
    for r in rows {
        w.row(r)?;
    }
    w.finish()?;
    Ok(String::from_utf8(out)?)
}
