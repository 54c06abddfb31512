//! Reading the matrices and vectors that `teq` is given on its command line.
//!
//! A flag value such as `--mass [[1,0],[0,2]]`, `--stiffness chain.mtx` or
//! `--x0 x0.csv` is either *inline* (it starts with `[` after trimming) or a
//! path to a file. Each format's rules are stated once, on the function that
//! implements them: inline values and the path dispatch on [`parse_matrix`]
//! and [`parse_vector`], CSV on [`parse_csv_matrix`], Matrix Market on
//! [`parse_matrix_market`].
//!
//! Every failure is an [`InputError`] naming the flag, the file and line (or
//! the inline text and the position in it), what is wrong and what is
//! allowed. No input makes these functions panic, and sizes declared in a
//! file are checked against [`MAX_DENSE_ENTRIES`] and [`MAX_SPARSE_ENTRIES`]
//! before anything is allocated for them.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::linalg::Csr;

/// The most entries (`rows * cols`) a dense Matrix Market array may declare.
pub const MAX_DENSE_ENTRIES: usize = 50_000_000;
/// The most entries a Matrix Market coordinate file may declare; its number
/// of rows and of columns is held to the same limit.
pub const MAX_SPARSE_ENTRIES: usize = 50_000_000;

/// A parsed matrix: dense (inline, CSV, Matrix Market `array`) or sparse (Matrix Market `coordinate`).
#[derive(Clone, Debug, PartialEq)]
pub enum MatrixData {
    /// Entry (i, j) is `data[i * cols + j]`.
    Dense {
        /// Number of rows.
        rows: usize,
        /// Number of columns.
        cols: usize,
        /// The `rows * cols` entries, row-major.
        data: Vec<f64>,
    },
    /// Sparse storage.
    Sparse(Csr),
}

impl MatrixData {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        match self {
            MatrixData::Dense { rows, .. } => *rows,
            MatrixData::Sparse(c) => c.rows,
        }
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        match self {
            MatrixData::Dense { cols, .. } => *cols,
            MatrixData::Sparse(c) => c.cols,
        }
    }

    /// Entry (i, j), 0-based.
    ///
    /// # Panics
    /// If `i >= rows()` or `j >= cols()`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self {
            MatrixData::Dense { rows, cols, data } => {
                assert!(i < *rows && j < *cols, "({i}, {j}) is outside the matrix");
                data[i * cols + j]
            }
            MatrixData::Sparse(c) => c.get(i, j),
        }
    }

    /// The `rows() * cols()` entries, row-major.
    pub fn to_dense(&self) -> Vec<f64> {
        match self {
            MatrixData::Dense { data, .. } => data.clone(),
            MatrixData::Sparse(c) => c.to_dense(),
        }
    }
}

/// Where an error is and what it is.
///
/// Displayed as `--stiffness: file 'k.mtx', line 7: entry (3, 9) is outside
/// the 4 x 4 matrix`, or for an inline value as `--mass '[[1,2],[3]]': row 2
/// has 1 entry but row 1 has 2; ...` (the value shortened past 60 characters).
#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// The flag (e.g. "--stiffness") the value came from.
    pub arg: String,
    /// The file path, or None for an inline value.
    pub file: Option<PathBuf>,
    /// 1-based line in the file (or None).
    pub line: Option<usize>,
    /// The (trimmed) inline value the error is in, or None for a file.
    /// Positions in `message` ("at character 7") count its characters from 1.
    pub inline: Option<String>,
    /// What is wrong and what is allowed, e.g. "row 2 has 3 entries but row 1 has 2; a matrix needs rows of equal length".
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.arg)?;
        if let Some(v) = &self.inline {
            write!(f, " {}", quote_max(v, 60))?;
        }
        let mut sep = ": ";
        if let Some(p) = &self.file {
            write!(f, "{sep}file '{}'", crate::text::shown_path(p))?;
            sep = ", ";
        }
        if let Some(l) = self.line {
            write!(f, "{sep}line {l}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for InputError {}

/// What the errors of one parse share.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    arg: &'a str,
    file: Option<&'a Path>,
    inline: Option<&'a str>,
}

impl<'a> Ctx<'a> {
    fn new(arg: &'a str, file: Option<&'a Path>) -> Self {
        Ctx {
            arg,
            file,
            inline: None,
        }
    }

    fn err(&self, line: Option<usize>, message: impl Into<String>) -> InputError {
        InputError {
            arg: self.arg.to_string(),
            file: self.file.map(Path::to_path_buf),
            line,
            inline: self.inline.map(str::to_string),
            message: message.into(),
        }
    }
}

/// `return Err(ctx.err(line, format!(...)))`.
macro_rules! bail {
    ($ctx:expr, $line:expr, $($fmt:tt)+) => {
        return Err($ctx.err($line, format!($($fmt)+)))
    };
}

/// `'text'`, shortened to `max` characters.
fn quote_max(s: &str, max: usize) -> String {
    format!("'{}'", crate::text::clip(s, max))
}

fn quote(s: &str) -> String {
    quote_max(s, 40)
}

/// "1 entry", "2 entries".
fn entries(n: usize) -> String {
    format!("{n} entr{}", if n == 1 { "y" } else { "ies" })
}

/// A finite number in Rust `f64` syntax (`1`, `-2.5E+4`, `.5`); `inf`, `nan`,
/// `infinity` and overflowing values (`1e400`) are rejected. The error says why.
fn number(tok: &str) -> Result<f64, String> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!(
            "{} is not a finite number; entries must be finite (no inf or NaN, magnitude at most about 1.8e308)",
            quote(tok)
        )),
        Err(_) => Err(format!("{} is not a number", quote(tok))),
    }
}

// ---------------------------------------------------------------- inline ---

/// A parsed inline value: a flat list `[1, 2]`, or `rows x cols` rows `[[1], [2]]`.
enum Inline {
    Flat(Vec<f64>),
    Rows(usize, usize, Vec<f64>),
}

/// A cursor over an inline value. All delimiters are ASCII, so the cursor
/// stays on character boundaries.
struct Scanner<'a> {
    text: &'a str,
    pos: usize,
    ctx: Ctx<'a>,
}

impl<'a> Scanner<'a> {
    /// The next byte after whitespace.
    fn peek(&mut self) -> Option<u8> {
        let b = self.text.as_bytes();
        while b.get(self.pos).is_some_and(u8::is_ascii_whitespace) {
            self.pos += 1;
        }
        b.get(self.pos).copied()
    }

    /// The text up to the next whitespace, comma or bracket, and its start.
    fn token(&mut self) -> (usize, &'a str) {
        let start = self.pos;
        let len = self.text[start..]
            .find(|c: char| c.is_ascii_whitespace() || matches!(c, ',' | '[' | ']'))
            .unwrap_or(self.text.len() - start);
        self.pos += len;
        (start, &self.text[start..self.pos])
    }

    /// 1-based character position of a byte offset.
    fn char_at(&self, byte: usize) -> usize {
        self.text[..byte].chars().count() + 1
    }

    /// What the cursor is on, for messages.
    fn found(&self) -> String {
        match self.text[self.pos..].chars().next() {
            Some(c) => format!("'{c}' at character {}", self.char_at(self.pos)),
            None => "the end of the value".to_string(),
        }
    }

    fn fail<T>(&self, message: String) -> Result<T, InputError> {
        Err(self.ctx.err(None, message))
    }

    /// One bracketed list of numbers (the cursor is on its `[`), appended to
    /// `data`; returns its length. `row` is the row number inside a matrix,
    /// None for a flat list (which may be empty: the caller decides).
    fn list(&mut self, row: Option<usize>, data: &mut Vec<f64>) -> Result<usize, InputError> {
        let label = |e: usize| match row {
            Some(r) => format!("row {r}, entry {e}"),
            None => format!("entry {e}"),
        };
        let unclosed = match row {
            Some(r) => format!("missing ']' to close row {r}"),
            None => "missing ']' to close the list".to_string(),
        };
        self.pos += 1;
        if self.peek() == Some(b']') {
            self.pos += 1;
            return match row {
                Some(r) => self.fail(format!("row {r} is empty; rows need at least one entry")),
                None => Ok(0),
            };
        }
        let mut n = 0;
        loop {
            n += 1;
            let next = self.peek();
            let here = || self.char_at(self.pos);
            match next {
                Some(b'[') if row.is_some() => {
                    let (e, here) = (label(n), here());
                    return self.fail(format!(
                        "{e} opens another '[' at character {here}; matrices nest lists only 2 deep, like [[1,2],[3,4]]"
                    ));
                }
                Some(b'[') => {
                    return self.fail(format!(
                        "entry {n} is a list but entry 1 is a number; write [1, 2] or [[1,2],[3,4]]"
                    ));
                }
                Some(b',' | b']') => {
                    let (e, here) = (label(n), here());
                    return self.fail(format!(
                        "{e} is empty (at character {here}); entries are numbers separated by single commas"
                    ));
                }
                None => return self.fail(unclosed),
                Some(_) => {}
            }
            let (start, tok) = self.token();
            match number(tok) {
                Ok(v) => data.push(v),
                Err(why) => {
                    let at = self.char_at(start);
                    return self.fail(format!("{} (at character {at}): {why}", label(n)));
                }
            }
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(n);
                }
                None => return self.fail(unclosed),
                Some(_) => {
                    let (e, f) = (label(n), self.found());
                    return self.fail(format!("expected ',' or ']' after {e}, found {f}"));
                }
            }
        }
    }

    /// The rows of a matrix; the cursor is past the outer `[`, on the first row.
    fn rows(&mut self) -> Result<Inline, InputError> {
        let (mut data, mut rows, mut cols) = (Vec::new(), 0, 0);
        loop {
            rows += 1;
            match self.peek() {
                Some(b'[') => {}
                Some(b']') => return self.fail("the list of rows ends with ','".to_string()),
                None => return self.fail("missing ']' to close the matrix".to_string()),
                Some(_) => {
                    let f = self.found();
                    return self.fail(format!(
                        "row {rows} starts with {f}, but rows are lists like [1, 2]"
                    ));
                }
            }
            let n = self.list(Some(rows), &mut data)?;
            if rows == 1 {
                cols = n;
            } else if n != cols {
                let e = entries(n);
                return self.fail(format!(
                    "row {rows} has {e} but row 1 has {cols}; a matrix needs rows of equal length"
                ));
            }
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(Inline::Rows(rows, cols, data));
                }
                None => return self.fail("missing ']' to close the matrix".to_string()),
                Some(_) => {
                    let f = self.found();
                    return self.fail(format!("expected ',' or ']' after row {rows}, found {f}"));
                }
            }
        }
    }
}

/// Parses a whole inline value (see [`parse_matrix`] for the rules).
fn parse_inline(ctx: Ctx, text: &str) -> Result<Inline, InputError> {
    let mut sc = Scanner { text, pos: 0, ctx };
    if sc.peek() != Some(b'[') {
        return sc.fail(format!(
            "an inline value starts with '[', found {}",
            sc.found()
        ));
    }
    let open = sc.pos;
    sc.pos += 1;
    let value = if sc.peek() == Some(b'[') {
        sc.rows()?
    } else {
        sc.pos = open;
        let mut data = Vec::new();
        sc.list(None, &mut data)?;
        Inline::Flat(data)
    };
    if sc.peek().is_some() {
        let (rest, at) = (quote(&text[sc.pos..]), sc.char_at(sc.pos));
        return sc.fail(format!(
            "unexpected {rest} after the closing ']' at character {at}; nothing may follow the value"
        ));
    }
    Ok(value)
}

// -------------------------------------------------------------- dispatch ---

/// A flag value, once read.
enum Value<'a> {
    Inline(Inline, Ctx<'a>),
    File(MatrixData, &'a Path),
}

/// Reads an inline value or a file; `what` is "matrix" or "vector", and in
/// `one` a `#` stands for a bare number in the suggestion.
fn read_value<'a>(
    arg: &'a str,
    v: &'a str,
    what: &str,
    one: &str,
) -> Result<Value<'a>, InputError> {
    let ctx = Ctx {
        inline: Some(v),
        ..Ctx::new(arg, None)
    };
    if v.starts_with('[') {
        return Ok(Value::Inline(parse_inline(ctx, v)?, ctx));
    }
    if v.is_empty() {
        bail!(
            ctx,
            None,
            "the value is empty; give an inline {what} or a .mtx or .csv file"
        );
    }
    if v.parse::<f64>().is_ok() {
        bail!(
            ctx,
            None,
            "a bare number is not a {what}; write {}",
            one.replace('#', v)
        );
    }
    let path = Path::new(v);
    let m = match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("mtx") => read_matrix_market(arg, path)?,
        Some(e) if e.eq_ignore_ascii_case("csv") => read_csv_matrix(arg, path)?,
        ext => {
            let problem = match ext {
                Some(e) => format!("unsupported file type '.{e}'"),
                None => "the file name has no extension".to_string(),
            };
            bail!(
                Ctx::new(arg, Some(path)),
                None,
                "{problem}; {what} files must end in .mtx (Matrix Market) or .csv (comma-separated numbers); inline values start with '['"
            );
        }
    };
    Ok(Value::File(m, path))
}

/// Reads and checks a matrix flag value.
///
/// * A value starting with `[` (after trimming) is an inline matrix such as
///   `[[2,-1],[-1,2]]`: a list of at least one row, each a list of at least
///   one number, all rows of equal length, whitespace anywhere between
///   tokens. Numbers use Rust `f64` syntax (`1`, `-2.5E+4`, `.5`, `1e-3`) and
///   must be finite: `inf`, `nan`, `infinity` and `1e400` are rejected. Lists
///   nest exactly two deep and nothing may follow the closing bracket. Errors
///   give the row, the entry, the character position and the offending text.
/// * A bare number such as `2` is an error suggesting `[[2]]`.
/// * Otherwise the value is a path: `*.mtx` goes to [`read_matrix_market`],
///   `*.csv` to [`read_csv_matrix`] (case-insensitively); any other extension
///   is an error naming the allowed ones.
pub fn parse_matrix(arg: &str, value: &str) -> Result<MatrixData, InputError> {
    match read_value(arg, value.trim(), "matrix", "a 1 x 1 matrix as [[#]]")? {
        Value::File(m, _) => Ok(m),
        Value::Inline(Inline::Rows(rows, cols, data), _) => {
            Ok(MatrixData::Dense { rows, cols, data })
        }
        Value::Inline(Inline::Flat(v), ctx) if v.is_empty() => bail!(
            ctx,
            None,
            "the matrix is empty; a matrix needs at least one row and one column, e.g. [[1,0],[0,1]]"
        ),
        Value::Inline(Inline::Flat(v), ctx) => bail!(
            ctx,
            None,
            "a matrix is a list of rows like [[1,2],[3,4]]; write a 1 x {} matrix as [[...]]",
            v.len()
        ),
    }
}

/// Reads and checks a vector flag value.
///
/// * Inline: `[1, 0.5, -2]`, at least one number, with the rules of
///   [`parse_matrix`]; a one-row or one-column matrix (`[[1, 2]]`,
///   `[[1], [2]]`) is accepted too.
/// * A bare number such as `0.5` is an error suggesting `[0.5]`.
/// * A file: `*.csv` with one number per line or a single row
///   ([`parse_csv_matrix`]), or `*.mtx`, a Matrix Market array or coordinate
///   matrix of shape n x 1 or 1 x n ([`parse_matrix_market`]).
pub fn parse_vector(arg: &str, value: &str) -> Result<Vec<f64>, InputError> {
    match read_value(arg, value.trim(), "vector", "a vector of one entry as [#]")? {
        Value::Inline(Inline::Flat(v), ctx) if v.is_empty() => {
            bail!(
                ctx,
                None,
                "the vector is empty; a vector needs at least one entry, e.g. [1, 0]"
            )
        }
        Value::Inline(Inline::Flat(v), _) => Ok(v),
        Value::Inline(Inline::Rows(r, c, data), _) if r == 1 || c == 1 => Ok(data),
        Value::Inline(Inline::Rows(r, c, _), ctx) => {
            bail!(
                ctx,
                None,
                "a vector is a list of numbers like [1, 2], but this is a {r} x {c} matrix"
            )
        }
        Value::File(m, _) if m.rows() == 1 || m.cols() == 1 => Ok(m.to_dense()),
        Value::File(m, path) => bail!(
            Ctx::new(arg, Some(path)),
            None,
            "a vector file holds an n x 1 or 1 x n matrix (one number per line, or one row), not {} x {}",
            m.rows(),
            m.cols()
        ),
    }
}

/// Reads a file as UTF-8 text of at most [`super::file::MAX_MATRIX_BYTES`]; errors name the
/// file.
fn read_text(arg: &str, path: &Path) -> Result<String, InputError> {
    use super::file::ReadError;
    let ctx = Ctx::new(arg, Some(path));
    super::file::read_text(path, super::file::MAX_MATRIX_BYTES).map_err(|e| match e {
        ReadError::Binary { line } | ReadError::NotUtf8 { line } => ctx.err(
            Some(line),
            "the file is not UTF-8 text; teq reads plain-text .mtx and .csv files",
        ),
        e => ctx.err(None, e.to_string()),
    })
}

/// Reads a Matrix Market file ([`parse_matrix_market`] gives the rules).
/// A missing or unreadable file is an error naming it.
pub fn read_matrix_market(arg: &str, path: &Path) -> Result<MatrixData, InputError> {
    parse_matrix_market(arg, Some(path), &read_text(arg, path)?)
}

/// Reads a CSV file ([`parse_csv_matrix`] gives the rules).
/// A missing or unreadable file is an error naming it.
pub fn read_csv_matrix(arg: &str, path: &Path) -> Result<MatrixData, InputError> {
    parse_csv_matrix(arg, Some(path), &read_text(arg, path)?)
}

/// Numbered lines of a text without its UTF-8 byte order mark.
fn numbered(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines().enumerate().map(|(i, l)| (i + 1, l))
}

// ------------------------------------------------------------------- CSV ---

/// Parses CSV text into a dense matrix; `file` only labels errors.
///
/// Each line is a row of numbers separated by commas, whitespace around a
/// field ignored, numbers as in [`parse_matrix`]. An empty field (`1,,2` or
/// a trailing comma) is an error giving the line and column. Blank lines are
/// skipped, and so are comment lines, whose first non-blank character is `#`.
/// All rows have the same length, and there is at least one. There is no
/// header: a non-numeric first row is an error saying CSV files hold numbers
/// only. Numbers separated by semicolons, tabs or spaces are an error saying
/// comma-separated numbers are expected. A byte order mark is skipped.
pub fn parse_csv_matrix(
    arg: &str,
    file: Option<&Path>,
    text: &str,
) -> Result<MatrixData, InputError> {
    let ctx = Ctx::new(arg, file);
    let (mut data, mut rows, mut cols) = (Vec::new(), 0usize, 0usize);
    for (ln, line) in numbered(text) {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut n = 0;
        for (c, field) in line.split(',').map(str::trim).enumerate() {
            let col = c + 1;
            if field.is_empty() {
                bail!(
                    ctx,
                    Some(ln),
                    "column {col} is empty; write numbers separated by single commas"
                );
            }
            match number(field) {
                Ok(v) => data.push(v),
                Err(why) => bail!(ctx, Some(ln), "{}", csv_problem(field, col, why, rows == 0)),
            }
            n += 1;
        }
        if rows > 0 && n != cols {
            let (r, e) = (rows + 1, entries(n));
            bail!(
                ctx,
                Some(ln),
                "row {r} has {e} but row 1 has {cols}; a matrix needs rows of equal length"
            );
        }
        (rows, cols) = (rows + 1, n);
    }
    if rows == 0 {
        bail!(
            ctx,
            None,
            "the file holds no numbers; a CSV matrix needs at least one row"
        );
    }
    Ok(MatrixData::Dense { rows, cols, data })
}

/// Explains a CSV field that is not a finite number.
fn csv_problem(field: &str, col: usize, why: String, first_row: bool) -> String {
    let mut pieces = field
        .split(|c: char| c == ';' || c.is_whitespace())
        .filter(|p| !p.is_empty());
    let joined = pieces.clone().count() > 1 && pieces.all(|p| p.parse::<f64>().is_ok());
    if joined {
        let sep = if field.contains(';') {
            "semicolons"
        } else if field.contains('\t') {
            "tabs"
        } else {
            "spaces"
        };
        format!(
            "expected comma-separated numbers, found {} separated by {sep}",
            quote(field)
        )
    } else if first_row && field.parse::<f64>().is_err() {
        format!("column {col}: {why}; CSV files hold numbers only, with no header row")
    } else {
        format!("column {col}: {why}")
    }
}

// --------------------------------------------------------- Matrix Market ---

#[derive(Clone, Copy, PartialEq)]
enum Symmetry {
    General,
    Symmetric,
    Skew,
}

/// The data lines of a Matrix Market body (blank and `%` lines skipped);
/// `last` is the number of the last line read.
struct Lines<'a, I: Iterator<Item = (usize, &'a str)>> {
    inner: I,
    last: usize,
}

impl<'a, I: Iterator<Item = (usize, &'a str)>> Lines<'a, I> {
    fn next_data(&mut self) -> Option<(usize, &'a str)> {
        for (n, raw) in self.inner.by_ref() {
            self.last = n;
            let t = raw.trim();
            if !(t.is_empty() || t.starts_with('%')) {
                return Some((n, t));
            }
        }
        None
    }
}

const BANNER: &str =
    "'%%MatrixMarket matrix <coordinate|array> <real|integer> <general|symmetric|skew-symmetric>'";

/// Checks the banner; returns whether the file is `coordinate`, and its symmetry.
/// The banner's format (`coordinate`?), symmetry and whether its field is `integer`.
fn parse_banner(ctx: Ctx, line: &str) -> Result<(bool, Symmetry, bool), InputError> {
    let l1 = Some(1);
    let words: Vec<String> = line
        .split_ascii_whitespace()
        .take(6)
        .map(str::to_ascii_lowercase)
        .collect();
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let (banner, q) = (words.first() == Some(&"%%matrixmarket"), quote(line));
    match words[..] {
        _ if line.is_empty() => bail!(
            ctx,
            l1,
            "line 1 is empty; a Matrix Market file starts with {BANNER}"
        ),
        _ if !banner => bail!(
            ctx,
            l1,
            "missing Matrix Market banner: line 1 is {q}, but must be {BANNER}"
        ),
        [_, _, _, _, _, extra, ..] => bail!(
            ctx,
            l1,
            "unexpected {} at the end of the banner",
            quote(extra)
        ),
        [_, object, format, field, symmetry] => {
            if object != "matrix" {
                bail!(
                    ctx,
                    l1,
                    "unsupported object {}; teq reads only 'matrix' objects",
                    quote(object)
                );
            }
            let coordinate = match format {
                "coordinate" => true,
                "array" => false,
                _ => bail!(
                    ctx,
                    l1,
                    "unknown format {}; expected 'coordinate' or 'array'",
                    quote(format)
                ),
            };
            let integer = field == "integer";
            match field {
                "real" | "integer" => {}
                "complex" => bail!(
                    ctx,
                    l1,
                    "complex matrices are not supported; use 'real' or 'integer'"
                ),
                "pattern" => bail!(
                    ctx,
                    l1,
                    "a pattern matrix has no values; teq needs numeric entries"
                ),
                _ => bail!(
                    ctx,
                    l1,
                    "unknown field {}; expected 'real' or 'integer'",
                    quote(field)
                ),
            }
            let symmetry = match symmetry {
                "general" => Symmetry::General,
                "symmetric" => Symmetry::Symmetric,
                "skew-symmetric" => Symmetry::Skew,
                "hermitian" => bail!(
                    ctx,
                    l1,
                    "'hermitian' is for complex matrices; complex matrices are not supported"
                ),
                _ => bail!(
                    ctx,
                    l1,
                    "unknown symmetry {}; expected 'general', 'symmetric' or 'skew-symmetric'",
                    quote(symmetry)
                ),
            };
            Ok((coordinate, symmetry, integer))
        }
        _ => bail!(ctx, l1, "incomplete banner {q}; expected {BANNER}"),
    }
}

/// Parses a size line of exactly `N` non-negative integers, then checks the
/// shape: both dimensions at least 1, square unless general.
fn parse_size<const N: usize>(
    ctx: Ctx,
    ln: usize,
    line: &str,
    sym: Symmetry,
) -> Result<[usize; N], InputError> {
    let (names, form) = if N == 3 {
        (["rows", "columns", "entries"], "rows columns entries")
    } else {
        (["rows", "columns", ""], "rows columns")
    };
    let count = line.split_ascii_whitespace().count();
    if count != N {
        bail!(
            ctx,
            Some(ln),
            "the size line must be '{form}', found {count} field(s) in {}",
            quote(line)
        );
    }
    let mut out = [0usize; N];
    for ((slot, tok), name) in out.iter_mut().zip(line.split_ascii_whitespace()).zip(names) {
        let Ok(v) = tok.parse::<usize>() else {
            let digits = tok.bytes().all(|b| b.is_ascii_digit());
            let why = if digits {
                "is too large"
            } else {
                "is not a non-negative integer"
            };
            bail!(
                ctx,
                Some(ln),
                "the number of {name} {} {why}; the size line is '{form}'",
                quote(tok)
            );
        };
        *slot = v;
    }
    let (rows, cols) = (out[0], out[1]);
    if rows == 0 || cols == 0 {
        bail!(
            ctx,
            Some(ln),
            "the size line declares a {rows} x {cols} matrix; a matrix needs at least one row and one column"
        );
    }
    if sym != Symmetry::General && rows != cols {
        let name = if sym == Symmetry::Symmetric {
            "symmetric"
        } else {
            "skew-symmetric"
        };
        bail!(
            ctx,
            Some(ln),
            "a {name} matrix must be square, but the size line declares {rows} x {cols}"
        );
    }
    Ok(out)
}

fn parse_index(ctx: Ctx, ln: usize, tok: &str, name: &str) -> Result<usize, InputError> {
    match tok.parse::<usize>() {
        Ok(0) => bail!(
            ctx,
            Some(ln),
            "{name} index 0 is invalid; Matrix Market indices start at 1"
        ),
        Ok(k) => Ok(k),
        Err(_) => bail!(
            ctx,
            Some(ln),
            "{name} index {} is not a positive integer",
            quote(tok)
        ),
    }
}

/// Parses Matrix Market text (for tests and stdin); `file` only labels errors.
///
/// Rules (the NIST format, <https://math.nist.gov/MatrixMarket/formats.html>):
///
/// * Line 1 is the banner `%%MatrixMarket matrix <coordinate|array>
///   <real|integer|pattern|complex> <general|symmetric|skew-symmetric|hermitian>`,
///   keywords case-insensitive. `pattern`, `complex` and `hermitian` are
///   rejected. `integer` values must be integers (optionally signed), read as `f64`.
/// * Comment lines (starting with `%`) and blank lines may appear anywhere
///   after the banner. The first other line is the size line.
/// * `coordinate`, read into [`MatrixData::Sparse`]: the size line is
///   `rows cols nnz`, then come exactly `nnz` lines `i j value` with 1-based
///   indices. Duplicate entries are summed, and entries summing to exactly 0
///   are not stored. A `symmetric` file lists only entries with `i >= j`, and
///   each off-diagonal one is mirrored; a `skew-symmetric` file lists only
///   `i > j`, mirrored with the opposite sign.
/// * `array`, read into [`MatrixData::Dense`]: the size line is `rows cols`,
///   then come the values one per line in column-major order; a `symmetric`
///   array lists its lower triangle column by column (n(n+1)/2 values), a
///   `skew-symmetric` one its strictly lower triangle (n(n-1)/2 values).
/// * Values are finite numbers (as in [`parse_matrix`]). Both dimensions are at
///   least 1, and symmetric and skew-symmetric matrices are square. Declared
///   sizes are checked against [`MAX_DENSE_ENTRIES`] (arrays) and
///   [`MAX_SPARSE_ENTRIES`] (coordinate entries, rows and columns) before
///   anything is allocated. Fewer or more entries than declared is an error
///   naming both counts.
pub fn parse_matrix_market(
    arg: &str,
    file: Option<&Path>,
    text: &str,
) -> Result<MatrixData, InputError> {
    let ctx = Ctx::new(arg, file);
    let mut lines = Lines {
        inner: numbered(text),
        last: 1,
    };
    let banner = lines.inner.next().map_or("", |(_, l)| l.trim());
    let (coordinate, sym, integer) = parse_banner(ctx, banner)?;
    // An `integer` field holds integers: a value such as 1.5 is a malformed file, not a
    // real number to read.
    let number = |tok: &str| {
        let digits = tok.strip_prefix(['+', '-']).unwrap_or(tok);
        if integer && (digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit())) {
            return Err(format!(
                "{} is not an integer, as the banner's 'integer' field requires",
                quote(tok)
            ));
        }
        number(tok)
    };
    let Declared {
        rows,
        cols,
        declared,
        what,
        unit,
    } = parse_declared(ctx, &mut lines, coordinate, sym)?;
    // A short file that claims many entries gets no big allocation: an entry
    // line takes at least 6 bytes ("1 1 1\n"), an array value 2 ("1\n").
    let mut vals: Vec<f64> = Vec::new();
    let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
    if coordinate {
        triplets.reserve(declared.min(text.len() / 6 + 1));
    } else {
        vals.reserve(declared.min(text.len() / 2 + 1));
    }
    let mut found = 0usize;
    while let Some((ln, line)) = lines.next_data() {
        if found == declared {
            bail!(ctx, Some(ln), "more {what}; this is {unit} {}", found + 1);
        }
        found += 1;
        if coordinate {
            coordinate_entry(ctx, ln, line, (rows, cols), sym, &number, &mut triplets)?;
        } else {
            vals.push(array_value(ctx, ln, line, found, &number)?);
        }
    }
    if found < declared {
        bail!(
            ctx,
            Some(lines.last),
            "fewer {what}, but the file has {found}"
        );
    }
    if coordinate {
        return Ok(MatrixData::Sparse(Csr::from_triplets(
            rows, cols, &triplets,
        )));
    }
    Ok(array_matrix(rows, cols, sym, &vals))
}

/// What the size line declares: the shape, the number of entries (or array values) the file
/// holds, and how its errors name them.
struct Declared {
    rows: usize,
    cols: usize,
    declared: usize,
    what: String,
    unit: &'static str,
}

/// The size line after the banner, checked against the limits: a coordinate file's
/// `rows columns entries`, an array's `rows columns` (its number of values from its symmetry).
fn parse_declared<'a, I: Iterator<Item = (usize, &'a str)>>(
    ctx: Ctx,
    lines: &mut Lines<'a, I>,
    coordinate: bool,
    sym: Symmetry,
) -> Result<Declared, InputError> {
    let Some((size_ln, size_line)) = lines.next_data() else {
        let form = if coordinate {
            "rows columns entries"
        } else {
            "rows columns"
        };
        bail!(
            ctx,
            Some(lines.last),
            "missing size line '{form}' after the banner"
        );
    };
    let (rows, cols, declared, what, unit);
    if coordinate {
        [rows, cols, declared] = parse_size::<3>(ctx, size_ln, size_line, sym)?;
        if rows.max(cols) > MAX_SPARSE_ENTRIES {
            bail!(
                ctx,
                Some(size_ln),
                "the size line declares a {rows} x {cols} sparse matrix; the limit is {MAX_SPARSE_ENTRIES} rows and columns"
            );
        }
        if declared > MAX_SPARSE_ENTRIES {
            bail!(
                ctx,
                Some(size_ln),
                "the size line declares {declared} entries; the limit is {MAX_SPARSE_ENTRIES}"
            );
        }
        what = format!("entries than declared: the size line (line {size_ln}) declares {declared}");
        unit = "entry";
    } else {
        [rows, cols] = parse_size::<2>(ctx, size_ln, size_line, sym)?;
        if rows.checked_mul(cols).is_none_or(|t| t > MAX_DENSE_ENTRIES) {
            bail!(
                ctx,
                Some(size_ln),
                "the size line declares a {rows} x {cols} array, more than the limit of {MAX_DENSE_ENTRIES} entries"
            );
        }
        let n = rows;
        let shape = match sym {
            Symmetry::General => format!("a {rows} x {cols} array of"),
            Symmetry::Symmetric => format!(
                "a {n} x {n} symmetric array, its lower triangle column by column: n(n+1)/2 ="
            ),
            Symmetry::Skew => {
                format!("a {n} x {n} skew-symmetric array, its strictly lower triangle: n(n-1)/2 =")
            }
        };
        declared = match sym {
            Symmetry::General => rows * cols,
            Symmetry::Symmetric => n * (n + 1) / 2,
            Symmetry::Skew => n * (n - 1) / 2,
        };
        what = format!(
            "values than declared: the size line (line {size_ln}) declares {shape} {declared} values"
        );
        unit = "value";
    }
    Ok(Declared {
        rows,
        cols,
        declared,
        what,
        unit,
    })
}

/// One value of an array file (value number `found`), alone on its line.
fn array_value(
    ctx: Ctx,
    ln: usize,
    line: &str,
    found: usize,
    number: &impl Fn(&str) -> Result<f64, String>,
) -> Result<f64, InputError> {
    let mut f = line.split_ascii_whitespace();
    let (Some(tok), None) = (f.next(), f.next()) else {
        let k = line.split_ascii_whitespace().count();
        bail!(
            ctx,
            Some(ln),
            "expected one value per line (column-major order), found {k}"
        );
    };
    match number(tok) {
        Ok(v) => Ok(v),
        Err(why) => bail!(ctx, Some(ln), "value {found}: {why}"),
    }
}

/// One entry `row column value` of a coordinate file of shape `rows x cols`, into `triplets`
/// (with its mirror image in a symmetric or skew-symmetric file).
fn coordinate_entry(
    ctx: Ctx,
    ln: usize,
    line: &str,
    (rows, cols): (usize, usize),
    sym: Symmetry,
    number: &impl Fn(&str) -> Result<f64, String>,
    triplets: &mut Vec<(usize, usize, f64)>,
) -> Result<(), InputError> {
    let mut f = line.split_ascii_whitespace();
    let (Some(si), Some(sj), Some(sv), None) = (f.next(), f.next(), f.next(), f.next()) else {
        let k = line.split_ascii_whitespace().count();
        bail!(
            ctx,
            Some(ln),
            "expected 3 fields 'row column value', found {k} in {}",
            quote(line)
        );
    };
    let (i, j) = (
        parse_index(ctx, ln, si, "row")?,
        parse_index(ctx, ln, sj, "column")?,
    );
    if i > rows || j > cols {
        bail!(
            ctx,
            Some(ln),
            "entry ({i}, {j}) is outside the {rows} x {cols} matrix"
        );
    }
    let v = match number(sv) {
        Ok(v) => v,
        Err(why) => bail!(ctx, Some(ln), "entry ({i}, {j}): the value {why}"),
    };
    match sym {
        Symmetry::Symmetric if j > i => bail!(
            ctx,
            Some(ln),
            "entry ({i}, {j}) is above the diagonal; a symmetric Matrix Market file lists only the lower triangle (row >= column)"
        ),
        Symmetry::Skew if j == i => bail!(
            ctx,
            Some(ln),
            "entry ({i}, {j}) is on the diagonal; a skew-symmetric file lists only entries below it (row > column)"
        ),
        Symmetry::Skew if j > i => bail!(
            ctx,
            Some(ln),
            "entry ({i}, {j}) is above the diagonal; a skew-symmetric file lists only entries below it (row > column)"
        ),
        Symmetry::Symmetric if i != j => triplets.push((j - 1, i - 1, v)),
        Symmetry::Skew => triplets.push((j - 1, i - 1, -v)),
        _ => {}
    }
    triplets.push((i - 1, j - 1, v));
    Ok(())
}

/// The dense matrix of an array file's values (column-major; of a symmetric or skew-symmetric
/// file, its lower triangle column by column).
fn array_matrix(rows: usize, cols: usize, sym: Symmetry, vals: &[f64]) -> MatrixData {
    let mut data = vec![0.0; rows * cols];
    let n = rows;
    match sym {
        Symmetry::General => {
            for (k, &v) in vals.iter().enumerate() {
                data[(k % rows) * cols + k / rows] = v;
            }
        }
        _ => {
            let skip = usize::from(sym == Symmetry::Skew);
            let lower = (0..n).flat_map(|j| (j + skip..n).map(move |i| (i, j)));
            let sign = if skip == 1 { -1.0 } else { 1.0 };
            for ((i, j), &v) in lower.zip(vals) {
                (data[i * n + j], data[j * n + i]) = (v, sign * v);
            }
        }
    }
    MatrixData::Dense { rows, cols, data }
}
#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mm(text: &str) -> Result<MatrixData, InputError> {
        parse_matrix_market("--k", None, text)
    }

    fn csv(text: &str) -> Result<MatrixData, InputError> {
        parse_csv_matrix("--k", None, text)
    }

    /// Asserts the error's line and that its message holds `phrase`.
    #[track_caller]
    fn check(r: Result<impl fmt::Debug, InputError>, line: Option<usize>, phrase: &str) {
        let e = r.expect_err("expected an error");
        assert_eq!(e.line, line, "wrong line in: {e}");
        assert!(e.message.contains(phrase), "{phrase:?} not in: {e}");
    }

    fn dense(m: &MatrixData) -> (usize, usize, Vec<f64>) {
        (m.rows(), m.cols(), m.to_dense())
    }

    fn sparse(m: MatrixData) -> Csr {
        match m {
            MatrixData::Sparse(c) => c,
            MatrixData::Dense { .. } => panic!("expected a sparse matrix"),
        }
    }

    const COORD: &str = "%%MatrixMarket matrix coordinate real general\n";
    const ARRAY: &str = "%%MatrixMarket matrix array real general\n";

    // ------------------------------------------------------------- Csr ---

    #[test]
    fn csr_from_triplets_sums_duplicates_and_drops_zeros() {
        #[rustfmt::skip]
        let t = [(2, 0, 1.0), (0, 2, 3.0), (0, 0, 1.0), (0, 2, 4.0), (1, 1, 2.0), (1, 1, -2.0), (2, 2, 0.0)];
        let c = Csr::from_triplets(3, 3, &t);
        assert_eq!(
            (c.indptr.clone(), c.indices.clone()),
            (vec![0, 2, 2, 3], vec![0, 2, 0])
        );
        assert_eq!((c.values.clone(), c.nnz()), (vec![1.0, 7.0, 1.0], 3));
        assert_eq!((c.get(0, 2), c.get(1, 1), c.get(2, 1)), (7.0, 0.0, 0.0));
    }

    #[test]
    fn csr_matvec_transpose_dense() {
        // [[1, 2, 0], [0, 0, 3]]
        let c = Csr::from_triplets(2, 3, &[(0, 0, 1.0), (0, 1, 2.0), (1, 2, 3.0)]);
        let mut y = [9.0; 2];
        c.matvec(&[1.0, 1.0, 2.0], &mut y);
        assert_eq!(y, [3.0, 6.0]);
        assert_eq!(c.to_dense(), vec![1.0, 2.0, 0.0, 0.0, 0.0, 3.0]);
        let t = c.transpose();
        assert_eq!((t.rows, t.cols, t.indptr.clone()), (3, 2, vec![0, 1, 2, 3]));
        assert_eq!(t.to_dense(), vec![1.0, 0.0, 2.0, 0.0, 0.0, 3.0]);
        assert_eq!(t.transpose(), c);
    }

    #[test]
    fn csr_is_symmetric_and_diagonal() {
        let s = Csr::from_triplets(2, 2, &[(0, 1, 1.0), (1, 0, 1.0 + 1e-12), (1, 1, 4.0)]);
        assert!(s.is_symmetric(1e-10) && !s.is_symmetric(0.0) && !s.is_diagonal());
        assert!(!Csr::from_triplets(2, 2, &[(0, 1, 1.0)]).is_symmetric(0.1));
        assert!(!Csr::from_triplets(2, 3, &[]).is_symmetric(1.0));
        assert!(Csr::from_triplets(2, 2, &[]).is_symmetric(0.0));
        assert!(!Csr::from_triplets(1, 1, &[(0, 0, f64::NAN)]).is_symmetric(1.0));
        assert!(Csr::from_triplets(3, 3, &[(0, 0, 1.0), (2, 2, 5.0)]).is_diagonal());
        assert!(!Csr::from_triplets(2, 3, &[(0, 0, 1.0)]).is_diagonal());
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn csr_from_triplets_out_of_range_panics() {
        Csr::from_triplets(2, 2, &[(2, 0, 1.0)]);
    }

    #[test]
    fn matrix_data_accessors() {
        let d = MatrixData::Dense {
            rows: 2,
            cols: 3,
            data: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        };
        assert_eq!((d.rows(), d.cols(), d.get(1, 0)), (2, 3, 4.0));
        let s = MatrixData::Sparse(Csr::from_triplets(2, 3, &[(1, 2, 6.0)]));
        assert_eq!(
            (s.rows(), s.cols(), s.get(1, 2), s.get(0, 0)),
            (2, 3, 6.0, 0.0)
        );
        assert_eq!(s.to_dense(), vec![0.0, 0.0, 0.0, 0.0, 0.0, 6.0]);
    }

    // --------------------------------------------------------- Display ---

    #[test]
    fn display_file_and_line() {
        let text = format!("{COORD}4 4 1\n3 9 1.0\n");
        let e = parse_matrix_market("--stiffness", Some(Path::new("k.mtx")), &text).unwrap_err();
        let shown = "--stiffness: file 'k.mtx', line 3: entry (3, 9) is outside the 4 x 4 matrix";
        assert_eq!(e.to_string(), shown);
        assert!(mm("").unwrap_err().to_string().starts_with("--k: line 1: "));
    }

    #[test]
    fn display_inline() {
        let e = parse_matrix("--mass", " [[1,2],[3]] ").unwrap_err();
        let shown = "--mass '[[1,2],[3]]': row 2 has 1 entry but row 1 has 2; a matrix needs rows of equal length";
        assert_eq!(
            (e.to_string().as_str(), e.file, e.line),
            (shown, None, None)
        );
        let long = format!("[[{}1,]]", "1,".repeat(50));
        let shown = parse_matrix("--m", &long).unwrap_err().to_string();
        assert!(shown.starts_with("--m '[[1,1,"), "{shown}");
        assert!(shown.contains("...': row 1, entry 52 is empty"), "{shown}");
    }

    // ---------------------------------------------------------- inline ---

    #[test]
    fn inline_accepts_whitespace_and_number_syntax() {
        let m = parse_matrix("--m", " [ [ 2 , -1e-3 ] ,\n[ .5,-2.5E+4 ] ] ").unwrap();
        assert_eq!(dense(&m), (2, 2, vec![2.0, -1e-3, 0.5, -2.5e4]));
        let m = parse_matrix("--m", "[[+1, 5.]]").unwrap();
        assert_eq!(dense(&m), (1, 2, vec![1.0, 5.0]));
        assert_eq!(parse_vector("--x0", "[1, 0.5]").unwrap(), vec![1.0, 0.5]);
        assert_eq!(parse_vector("--x0", "[[1], [2]]").unwrap(), vec![1.0, 2.0]);
        assert_eq!(
            parse_vector("--x0", "[[1, 2, 3]]").unwrap(),
            vec![1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn inline_matrix_errors() {
        #[rustfmt::skip]
        let cases = [
            ("[[1,2],[3]]", "row 2 has 1 entry but row 1 has 2"),
            ("[[1],[2,3]]", "row 2 has 2 entries but row 1 has 1"),
            ("[]", "the matrix is empty"),
            ("[ ]", "at least one row and one column"),
            ("[[]]", "row 1 is empty"),
            ("[[1],[]]", "row 2 is empty"),
            ("[[[1]]]", "row 1, entry 1 opens another '[' at character 3"),
            ("[[1,[2]]]", "nest lists only 2 deep"),
            ("[[1,2]]x", "unexpected 'x' after the closing ']' at character 8"),
            ("[[1]] [[2]]", "after the closing"),
            ("[[1,2]", "missing ']' to close the matrix"),
            ("[[1,2", "missing ']' to close row 1"),
            ("[[1,", "missing ']' to close row 1"),
            ("[[1,abc]]", "row 1, entry 2 (at character 5): 'abc' is not a number"),
            ("[[1],[0x10]]", "row 2, entry 1 (at character 7): '0x10' is not a number"),
            ("[[é,x]]", "entry 1 (at character 3): 'é' is not a number"),
            ("[[inf]]", "'inf' is not a finite number"),
            ("[[1,-NaN]]", "row 1, entry 2 (at character 5): '-NaN' is not a finite number"),
            ("[[infinity]]", "not a finite number"),
            ("[[1e400]]", "not a finite number"),
            ("[[1,,2]]", "row 1, entry 2 is empty (at character 5)"),
            ("[[1,2,]]", "row 1, entry 3 is empty"),
            ("[[,1]]", "row 1, entry 1 is empty"),
            ("[[1],]", "ends with ','"),
            ("[[1 2]]", "expected ',' or ']' after row 1, entry 1, found '2' at character 5"),
            ("[[1] [2]]", "expected ',' or ']' after row 1, found '['"),
            ("[[1],2]", "row 2 starts with '2'"),
            ("[1,2]", "a matrix is a list of rows"),
            ("[1,[2]]", "entry 2 is a list"),
            ("[", "missing ']' to close the list"),
            (" 2 ", "a bare number is not a matrix; write a 1 x 1 matrix as [[2]]"),
            ("", "the value is empty"),
        ];
        for (input, phrase) in cases {
            let e = parse_matrix("--mass", input).unwrap_err();
            assert!(
                e.message.contains(phrase),
                "{input}: {phrase:?} not in: {e}"
            );
            assert_eq!(e.inline.as_deref(), Some(input.trim()), "{input}");
            assert_eq!((e.file, e.line), (None, None), "{input}");
        }
    }

    #[test]
    fn inline_vector_errors() {
        #[rustfmt::skip]
        let cases = [
            ("0.5", "write a vector of one entry as [0.5]"),
            ("-3", "[-3]"),
            ("[]", "the vector is empty"),
            ("[[1,2],[3,4]]", "this is a 2 x 2 matrix"),
            ("[1,,2]", "entry 2 is empty"),
            ("[1,nan]", "entry 2 (at character 4): 'nan' is not a finite number"),
            ("[1,2]]", "unexpected ']'"),
            ("", "the value is empty"),
        ];
        for (input, phrase) in cases {
            check(parse_vector("--x0", input), None, phrase);
        }
    }

    // ------------------------------------------------------------- CSV ---

    #[test]
    fn csv_reads_rows_comments_blank_lines() {
        let m = csv("\u{feff}# K\n\n 1, 2 ,3\r\n  # mid\n4,5,6\n\n").unwrap();
        assert_eq!(dense(&m), (2, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
        assert_eq!(dense(&csv("7\n").unwrap()), (1, 1, vec![7.0]));
    }

    #[test]
    fn csv_errors() {
        #[rustfmt::skip]
        let cases = [
            ("1,,2\n", Some(1), "column 2 is empty"),
            ("1,2\n3,4,\n", Some(2), "column 3 is empty"),
            (",1\n", Some(1), "column 1 is empty"),
            ("x,y\n1,2\n", Some(1), "CSV files hold numbers only"),
            ("# c\n\ntime\n1\n", Some(3), "no header row"),
            ("1;2;3\n", Some(1), "expected comma-separated numbers"),
            ("1 2 3\n", Some(1), "separated by spaces"),
            ("1\t2\n", Some(1), "separated by tabs"),
            ("1,5;2,5\n", Some(1), "separated by semicolons"),
            ("1,2\n3,4 5\n", Some(2), "expected comma-separated numbers"),
            ("1,2\n3,4\n5\n", Some(3), "row 3 has 1 entry but row 1 has 2"),
            ("1\n\n# c\n2,3\n", Some(4), "row 2 has 2 entries but row 1 has 1"),
            ("1,2\n3,inf\n", Some(2), "column 2: 'inf' is not a finite number"),
            ("1,2\n3,abc\n", Some(2), "column 2: 'abc' is not a number"),
            ("", None, "holds no numbers"),
            ("# only\n\n  \n", None, "at least one row"),
        ];
        for (text, line, phrase) in cases {
            check(csv(text), line, phrase);
        }
    }

    // --------------------------------------------------- Matrix Market ---

    /// `(header, body, line, phrase)`; the text is `body` alone when
    /// `header` is empty, else `%%MatrixMarket matrix <header>` and `body`.
    fn mm_table(cases: &[(&str, &str, usize, &str)]) {
        for &(header, body, line, phrase) in cases {
            let text = match header {
                "" => body.to_string(),
                _ => format!("%%MatrixMarket matrix {header}\n{body}"),
            };
            let e = mm(&text).unwrap_err();
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(
                e.message.contains(phrase),
                "{text:?}: {phrase:?} not in: {e}"
            );
        }
    }

    const G: &str = "coordinate real general";
    const A: &str = "array real general";

    #[test]
    fn mm_banner_errors() {
        #[rustfmt::skip]
        mm_table(&[
            ("", "", 1, "line 1 is empty"),
            ("", "\n3 3 0\n", 1, "line 1 is empty"),
            ("", "3 3 1\n1 1 1\n", 1, "missing Matrix Market banner"),
            ("", "% comment\n", 1, "missing Matrix Market banner"),
            ("coordinate real", "1 1 0\n", 1, "incomplete banner"),
            ("", "%%MatrixMarket vector coordinate real general\n", 1, "only 'matrix' objects"),
            ("dense real general", "", 1, "expected 'coordinate' or 'array'"),
            ("coordinate complex general", "", 1, "complex matrices are not supported"),
            ("coordinate real hermitian", "", 1, "complex matrices are not supported"),
            ("array complex hermitian", "", 1, "complex matrices are not supported"),
            ("coordinate pattern general", "", 1, "a pattern matrix has no values; teq needs numeric entries"),
            ("array double general", "", 1, "unknown field 'double'"),
            ("coordinate real lower", "", 1, "unknown symmetry 'lower'"),
            ("coordinate real general extra", "", 1, "unexpected 'extra'"),
        ]);
    }

    #[test]
    fn mm_size_line_errors() {
        #[rustfmt::skip]
        mm_table(&[
            (G, "", 1, "missing size line 'rows columns entries'"),
            (G, "% only a comment\n\n", 3, "missing size line"),
            (G, "3 3\n", 2, "must be 'rows columns entries', found 2 field(s)"),
            (A, "3 3 9\n", 2, "must be 'rows columns', found 3 field(s)"),
            (G, "3 x 1\n", 2, "the number of columns 'x' is not a non-negative integer"),
            (G, "-3 3 1\n", 2, "the number of rows '-3' is not a non-negative integer"),
            (G, "3 3 99999999999999999999999\n", 2, "is too large"),
            (G, "0 3 0\n", 2, "at least one row and one column"),
            (A, "3 0\n", 2, "declares a 3 x 0 matrix"),
            ("coordinate real symmetric", "2 3 0\n", 2, "a symmetric matrix must be square"),
            ("array real skew-symmetric", "3 2\n", 2, "a skew-symmetric matrix must be square"),
            // limits, checked before anything is allocated
            (A, "%c\n100000 100000\n1\n", 3, "100000 x 100000 array, more than the limit of 50000000 entries"),
            (A, "18446744073709551615 3\n", 2, "more than the limit"),
            (G, "10 10 1000000000000\n1 1 1\n", 2, "declares 1000000000000 entries; the limit is 50000000"),
            (G, "1000000000000 1 1\n1 1 1\n", 2, "the limit is 50000000 rows and columns"),
        ]);
    }

    #[test]
    fn mm_coordinate_entry_errors() {
        #[rustfmt::skip]
        mm_table(&[
            (G, "4 4 1\n0 1 1.0\n", 3, "row index 0 is invalid; Matrix Market indices start at 1"),
            (G, "4 4 1\n1 0 1.0\n", 3, "column index 0 is invalid"),
            (G, "4 4 1\n3 9 1.0\n", 3, "entry (3, 9) is outside the 4 x 4 matrix"),
            (G, "4 4 1\n5 1 1.0\n", 3, "entry (5, 1) is outside"),
            (G, "4 4 1\n1 1\n", 3, "expected 3 fields 'row column value', found 2"),
            (G, "4 4 1\n1 1 1 0\n", 3, "found 4"),
            (G, "4 4 1\n1.5 1 1\n", 3, "row index '1.5' is not a positive integer"),
            (G, "4 4 1\n-1 1 1\n", 3, "row index '-1' is not a positive integer"),
            (G, "4 4 1\n1 1 abc\n", 3, "entry (1, 1): the value 'abc' is not a number"),
            (G, "4 4 1\n1 1 NaN\n", 3, "'NaN' is not a finite number"),
            (G, "4 4 1\n1 1 -inf\n", 3, "not a finite number"),
            (G, "4 4 1\n1 1 1e999\n", 3, "not a finite number"),
            (G, "4 4 2\n\n1 1 1\n% c\n", 5, "fewer entries than declared: the size line (line 2) declares 2, but the file has 1"),
            (G, "4 4 3\n", 2, "declares 3, but the file has 0"),
            (G, "4 4 2\n1 1 1\n2 2 2\n\n3 3 3\n", 6, "more entries than declared: the size line (line 2) declares 2; this is entry 3"),
            ("coordinate real symmetric", "3 3 6\n1 1 4\n2 1 -1\n3 1 0.5\n2 2 4\n3 2 -1\n3 3 4\n9 9 9\n", 9, "declares 6; this is entry 7"),
            ("coordinate real symmetric", "3 3 2\n1 1 1\n1 2 5\n", 4, "entry (1, 2) is above the diagonal; a symmetric Matrix Market file lists only the lower triangle"),
            ("coordinate real skew-symmetric", "3 3 1\n2 2 1\n", 3, "entry (2, 2) is on the diagonal"),
            ("coordinate real skew-symmetric", "3 3 1\n1 3 1\n", 3, "entry (1, 3) is above the diagonal; a skew-symmetric"),
        ]);
    }

    #[test]
    fn mm_array_errors() {
        #[rustfmt::skip]
        mm_table(&[
            (A, "2 2\n1\n2\n3\n", 5, "fewer values than declared: the size line (line 2) declares a 2 x 2 array of 4 values, but the file has 3"),
            (A, "2 1\n1\n2\n3\n", 5, "more values than declared: the size line (line 2) declares a 2 x 1 array of 2 values; this is value 3"),
            (A, "2 1\n1 2\n", 3, "expected one value per line (column-major order), found 2"),
            (A, "2 1\n1\ninf\n", 4, "value 2: 'inf' is not a finite number"),
            (A, "2 1\n1\ntwo\n", 4, "value 2: 'two' is not a number"),
            ("array real symmetric", "3 3\n1\n2\n3\n4\n5\n", 7, "n(n+1)/2 = 6 values, but the file has 5"),
            ("array real symmetric", "2 2\n1\n2\n3\n4\n", 6, "n(n+1)/2 = 3 values"),
            ("array real skew-symmetric", "2 2\n1\n2\n", 4, "n(n-1)/2 = 1 values; this is value 2"),
            ("coordinate integer general", "1 1 1\n1 1 1.5\n", 3, "'1.5' is not an integer"),
            ("array integer general", "1 1\n2e0\n", 3, "'2e0' is not an integer"),
        ]);
    }

    #[test]
    fn mm_reads_case_insensitive_banner_comments_duplicates_crlf() {
        let m = mm("%%matrixmarket MATRIX Coordinate INTEGER General\n1 1 1\n1 1 3\n").unwrap();
        assert_eq!(dense(&m), (1, 1, vec![3.0]));
        let text = "%%MatrixMarket matrix coordinate real general\r\n% c\r\n\r\n2 3 4\r\n1 1 1.5\r\n% between\r\n\r\n2 3 -2\r\n1 1 0.5\r\n2 1 7";
        let c = sparse(mm(text).unwrap());
        assert_eq!((c.rows, c.cols, c.nnz()), (2, 3, 3));
        assert_eq!(c.to_dense(), vec![2.0, 0.0, 0.0, 7.0, 0.0, -2.0]);
        // duplicates that cancel leave no stored entry
        assert_eq!(
            sparse(mm(&format!("{COORD}2 2 2\n1 2 1\n1 2 -1\n")).unwrap()).nnz(),
            0
        );
    }

    #[test]
    fn mm_skew_symmetric_mirrors_negated() {
        let expect = vec![0.0, -4.0, 0.0, 4.0, 0.0, 1.0, 0.0, -1.0, 0.0];
        let coord = "%%MatrixMarket matrix coordinate real skew-symmetric\n3 3 2\n2 1 4\n3 2 -1\n";
        assert_eq!(mm(coord).unwrap().to_dense(), expect);
        let array = "%%MatrixMarket matrix array real skew-symmetric\n3 3\n4\n0\n-1\n";
        assert_eq!(mm(array).unwrap().to_dense(), expect);
        let one = mm("%%MatrixMarket matrix array integer skew-symmetric\n1 1\n").unwrap();
        assert_eq!(dense(&one), (1, 1, vec![0.0]));
    }

    #[test]
    fn mm_array_is_column_major() {
        let m = mm(&format!("{ARRAY}% c\n2 3\n1\n4\n2\n\n5\n3\n6\n")).unwrap();
        let data = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(
            m,
            MatrixData::Dense {
                rows: 2,
                cols: 3,
                data
            }
        );
    }

    #[test]
    fn round_trip_symmetric_3x3_all_formats() {
        let expect = (3, 3, vec![4.0, -1.0, 0.5, -1.0, 4.0, -1.0, 0.5, -1.0, 4.0]);
        let coord = "%%MatrixMarket matrix coordinate real symmetric\n% K\n3 3 6\n1 1 4\n2 1 -1\n3 1 0.5\n2 2 4\n3 2 -1\n3 3 4\n";
        let coord = mm(coord).unwrap();
        assert!(matches!(&coord, MatrixData::Sparse(c) if c.is_symmetric(0.0) && c.nnz() == 9));
        let sym =
            mm("%%MatrixMarket matrix array real symmetric\n3 3\n4\n-1\n0.5\n4\n-1\n4\n").unwrap();
        let general = mm(&format!("{ARRAY}3 3\n4\n-1\n0.5\n-1\n4\n-1\n0.5\n-1\n4\n")).unwrap();
        let from_csv = csv("4,-1,0.5\n-1,4,-1\n0.5,-1,4\n").unwrap();
        let inline = parse_matrix("--k", "[[4,-1,0.5],[-1,4,-1],[0.5,-1,4]]").unwrap();
        for m in [&coord, &sym, &general, &from_csv, &inline] {
            assert_eq!(dense(m), expect);
        }
        assert!(sym == inline && general == inline && from_csv == inline);
    }

    // ----------------------------------------------------------- files ---

    fn write(dir: &tempfile::TempDir, name: &str, body: &[u8]) -> String {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p.to_str().unwrap().to_string()
    }

    #[test]
    fn files_dispatch_by_extension() {
        let dir = tempfile::tempdir().unwrap();
        let k = write(&dir, "k.MTX", format!("{COORD}2 2 1\n2 2 3\n").as_bytes());
        assert_eq!(parse_matrix("--k", &k).unwrap().get(1, 1), 3.0);
        let c = write(&dir, "m.csv", b"1,0\n0,2\n");
        let m = parse_matrix("--mass", &format!(" {c} ")).unwrap();
        assert_eq!(dense(&m), (2, 2, vec![1.0, 0.0, 0.0, 2.0]));
        let e = parse_matrix("--mass", &write(&dir, "bad.csv", b"1,0\n0;2\n")).unwrap_err();
        assert_eq!(
            e.file.as_deref(),
            Some(dir.path().join("bad.csv").as_path())
        );
        assert!(
            e.to_string()
                .contains("bad.csv', line 2: expected comma-separated"),
            "{e}"
        );
    }

    #[test]
    fn file_errors() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope.mtx");
        let e = parse_matrix("--stiffness", missing.to_str().unwrap()).unwrap_err();
        assert_eq!(e.file.as_deref(), Some(missing.as_path()));
        assert!(
            e.message
                .contains("cannot read the file: it does not exist"),
            "{e}"
        );
        check(
            read_csv_matrix("--d", dir.path()),
            None,
            "cannot read the file",
        );
        let txt = write(&dir, "k.txt", b"1");
        let allowed =
            "unsupported file type '.txt'; matrix files must end in .mtx (Matrix Market) or .csv";
        check(parse_matrix("--k", &txt), None, allowed);
        check(parse_matrix("--k", "chain"), None, "has no extension");
        check(
            parse_vector("--x0", &txt),
            None,
            "vector files must end in .mtx",
        );
        let bin = write(&dir, "b.csv", b"1,2\n3,\xff\n");
        check(parse_matrix("--k", &bin), Some(2), "not UTF-8 text");
    }

    #[test]
    fn vectors_from_files() {
        let dir = tempfile::tempdir().unwrap();
        let vector =
            |name: &str, body: &str| parse_vector("--x0", &write(&dir, name, body.as_bytes()));
        assert_eq!(vector("c.csv", "# x0\n1\n0.5\n").unwrap(), vec![1.0, 0.5]);
        assert_eq!(vector("r.csv", "1, 2, 3\n").unwrap(), vec![1.0, 2.0, 3.0]);
        let arr = vector("a.mtx", &format!("{ARRAY}3 1\n1\n2\n3\n"));
        assert_eq!(arr.unwrap(), vec![1.0, 2.0, 3.0]);
        let coord = vector("c.mtx", &format!("{COORD}1 3 1\n1 2 5\n"));
        assert_eq!(coord.unwrap(), vec![0.0, 5.0, 0.0]);
        check(vector("s.csv", "1,2\n3,4\n"), None, "n x 1 or 1 x n matrix");
        check(
            vector("bad.mtx", &format!("{ARRAY}2 1\n1\n")),
            Some(3),
            "fewer values",
        );
    }

    // ----------------------------------------------------- performance ---

    #[test]
    fn coordinate_500k_entries_is_fast() {
        let n = 100_000usize;
        let mut text = format!("%%MatrixMarket matrix coordinate real symmetric\n{n} {n} 500000\n");
        for k in 0..500_000usize {
            let i = k % n + 1;
            let j = i.saturating_sub(k / n).max(1);
            text.push_str(&format!("{i} {j} {}.25\n", k % 7 + 1));
        }
        // Speed is measured by `cargo bench`, never asserted in a test.
        let c = sparse(mm(&text).unwrap());
        assert!(c.is_symmetric(0.0) && c.nnz() > 500_000);
    }

    // -------------------------------------------------- property tests ---

    fn fuzz_inline(s: &str) {
        let _ = parse_inline(Ctx::new("--k", None), s);
        let _ = parse_matrix("--k", &format!("[{s}"));
        let _ = parse_vector("--k", &format!("[{s}"));
    }

    fn mm_like() -> impl Strategy<Value = String> {
        let banner = prop::sample::select(vec![
            "coordinate real general",
            "coordinate integer symmetric",
            "coordinate real skew-symmetric",
            "array real general",
            "array real symmetric",
            "array integer skew-symmetric",
        ]);
        let line =
            "[0-9 .e%+-]{0,12}|[0-9]{1,2} [0-9]{1,2}( [0-9]{1,3})?|18446744073709551615 [0-9]";
        (banner, prop::collection::vec(line, 0..12))
            .prop_map(|(b, ls)| format!("%%MatrixMarket matrix {b}\n{}", ls.join("\n")))
    }

    /// The inline, CSV, array and coordinate forms of a dense matrix.
    fn all_forms(rows: usize, cols: usize, a: &[f64]) -> [String; 4] {
        let row = |i: usize| {
            a[i * cols..(i + 1) * cols]
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
        };
        let inline: Vec<String> = (0..rows)
            .map(|i| format!("[{}]", row(i).join(", ")))
            .collect();
        let text_csv: String = (0..rows).map(|i| row(i).join(",") + "\n").collect();
        let mut array = format!("{ARRAY}{rows} {cols}\n");
        let mut coord = format!("{COORD}{rows} {cols} {}\n", rows * cols);
        for j in 0..cols {
            for i in 0..rows {
                array.push_str(&format!("{}\n", a[i * cols + j]));
                coord.push_str(&format!("{} {} {}\n", i + 1, j + 1, a[i * cols + j]));
            }
        }
        [format!("[{}]", inline.join(",")), text_csv, array, coord]
    }

    proptest! {
        #[test]
        fn no_panic_on_arbitrary_strings(s in any::<String>()) {
            let _ = parse_matrix_market("--k", None, &s);
            let _ = parse_csv_matrix("--k", None, &s);
            fuzz_inline(&s);
        }

        #[test]
        fn no_panic_on_arbitrary_bytes(b in prop::collection::vec(any::<u8>(), 0..300)) {
            let s = String::from_utf8_lossy(&b);
            let _ = parse_matrix_market("--k", None, &s);
            let _ = parse_csv_matrix("--k", None, &s);
            fuzz_inline(&s);
        }

        #[test]
        fn no_panic_on_bracket_soup(s in "[\\[\\], 0-9.eE+a-z\u{e9}-]{0,40}") {
            fuzz_inline(&s);
            let _ = parse_csv_matrix("--k", None, &s.replace(['[', ']'], "\n"));
        }

        #[test]
        fn no_panic_on_matrix_market_like_text(s in mm_like()) {
            if let Ok(m) = parse_matrix_market("--k", None, &s) {
                prop_assert_eq!(m.to_dense().len(), m.rows() * m.cols());
            }
        }

        #[test]
        fn formats_agree(rows in 1usize..5, cols in 1usize..5, seed in prop::collection::vec(-1e6f64..1e6, 16)) {
            let a = &seed[..rows * cols];
            let [inline, text_csv, array, coord] = all_forms(rows, cols, a);
            let expect = (rows, cols, a.to_vec());
            prop_assert_eq!(dense(&parse_matrix("--k", &inline).unwrap()), expect.clone());
            prop_assert_eq!(dense(&csv(&text_csv).unwrap()), expect.clone());
            prop_assert_eq!(dense(&mm(&array).unwrap()), expect.clone());
            prop_assert_eq!(dense(&mm(&coord).unwrap()), expect);
        }

        #[test]
        fn csr_matches_dense_accumulation(
            rows in 1usize..6,
            cols in 1usize..6,
            raw in prop::collection::vec((0usize..6, 0usize..6, -3i32..4), 0..30),
        ) {
            let trip: Vec<(usize, usize, f64)> =
                raw.iter().map(|&(i, j, v)| (i % rows, j % cols, f64::from(v))).collect();
            let mut d = vec![0.0; rows * cols];
            for &(i, j, v) in &trip {
                d[i * cols + j] += v;
            }
            let c = Csr::from_triplets(rows, cols, &trip);
            prop_assert_eq!(c.to_dense(), d.clone());
            prop_assert!(c.values.iter().all(|&v| v != 0.0));
            prop_assert!(c.indptr.windows(2).all(|w| c.indices[w[0]..w[1]].is_sorted_by(|a, b| a < b)));
            prop_assert_eq!(c.transpose().transpose(), c.clone());
            let x: Vec<f64> = (0..cols).map(|k| k as f64 + 1.0).collect();
            let mut y = vec![0.0; rows];
            c.matvec(&x, &mut y);
            for (i, yi) in y.iter().enumerate() {
                prop_assert_eq!(*yi, (0..cols).map(|j| d[i * cols + j] * x[j]).sum::<f64>());
            }
        }
    }
}
