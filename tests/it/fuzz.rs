//! Fuzzing the parsers with proptest: the case-file TOML parser, the Butcher tableau loader, the
//! matrix parsers (inline, CSV, Matrix Market), the scene TOML parser (through the binary: it is
//! not public) and the argument parser (`Cli::try_parse_from`, and the binary end to end).
//!
//! The property everywhere: no panic; an error is an `Err` (or exit 2) with a non-empty message
//! that names the argument or file. Inputs mix structured near-misses (real field names, flags
//! and formats with hostile values) with arbitrary text. Deterministic: a fixed seed and no
//! failure-persistence file. Each property appends how many inputs it tried and the slowest
//! one to `$CARGO_TARGET_TMPDIR/fuzz.tsv` for the report.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestCaseError, TestRunner};

use teq::input::matrix::{parse_csv_matrix, parse_matrix_market};
use teq::input::{parse_matrix, parse_vector};

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x7e9_5eed),
        max_shrink_iters: 256,
        ..Config::default()
    }
}

/// Run `test` on `cases` inputs of `strategy`; record the count and the slowest input.
fn fuzz<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let mut runner = TestRunner::new(config(cases));
    let tried = AtomicUsize::new(0);
    let worst = std::sync::Mutex::new((Duration::ZERO, String::new()));
    let result = runner.run(&strategy, |v| {
        let shown = format!("{v:?}");
        let start = Instant::now();
        let r = test(v);
        let t = start.elapsed();
        tried.fetch_add(1, Ordering::Relaxed);
        let mut w = worst.lock().unwrap();
        if t > w.0 {
            *w = (t, shown.chars().take(200).collect());
        }
        r
    });
    let (t, input) = worst.into_inner().unwrap();
    let line = format!(
        "{name}\t{}\t{:.4}\t{}\t{}\n",
        tried.into_inner(),
        t.as_secs_f64(),
        if result.is_ok() { "pass" } else { "FAIL" },
        input.replace(['\t', '\n'], " ")
    );
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz.tsv"))
    {
        let _ = f.write_all(line.as_bytes());
    }
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

/// Whether a message's `value` quotes `given`: whole when it has at most 60 characters, else
/// its beginning and `...`, at most 60 characters in all (issue 15: a message stays short).
fn quotes(value: &str, given: &str) -> bool {
    if given.chars().count() <= 60 {
        return value == given;
    }
    value.chars().count() <= 60
        && value
            .strip_suffix("...")
            .is_some_and(|head| !head.is_empty() && given.starts_with(head))
}

// ------------------------------------------------------------------------- value pools ---

/// Number-like tokens: ordinary, extreme, non-finite, malformed.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => any::<f64>().prop_map(|v| format!("{v}")),
        2 => (-1000i64..1000).prop_map(|v| v.to_string()),
        3 => prop::sample::select(vec![
            "0", "-0", "1", "-1", ".5", "1.", "1e-320", "-1e-320", "1e308", "1e400", "-1e400",
            "nan", "NaN", "inf", "-inf", "infinity", "+1", "1e", "e1", "--1", "1_000", "0x10",
            "18446744073709551615", "18446744073709551616", "-9223372036854775809", "1,5", "",
            " ", "abc", "1.5.5", "2i", "-1+2i", "i", "[1]", "'1'", "\"1\"", "true",
        ])
        .prop_map(String::from),
    ]
}

fn any_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<String>(),
        prop::collection::vec(any::<u8>(), 0..64)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ]
}

/// Join tokens with random separators.
fn joined(
    items: impl Strategy<Value = String>,
    seps: &'static [&'static str],
    len: std::ops::Range<usize>,
) -> impl Strategy<Value = String> {
    prop::collection::vec((items, prop::sample::select(seps)), len).prop_map(|v| {
        v.into_iter()
            .enumerate()
            .map(|(i, (t, s))| if i == 0 { t } else { format!("{s}{t}") })
            .collect()
    })
}

/// Inline matrix or vector text: bracketed rows of tokens, with mutations.
fn inline_text() -> impl Strategy<Value = String> {
    let row =
        joined(number(), &[",", ", ", " ", ",,", ";", ""], 0..5).prop_map(|r| format!("[{r}]"));
    let matrix = joined(row, &[",", ", ", "", " ,"], 0..5).boxed();
    prop_oneof![
        3 => matrix.clone().prop_map(|m| format!("[{m}]")),
        1 => joined(number(), &[",", " "], 0..6).prop_map(|r| format!("[{r}]")),
        1 => (matrix, prop::sample::select(vec!["[", "]", "[[", "]]", "]]]", "[[[", ",", " x"]), any::<prop::sample::Index>())
            .prop_map(|(m, junk, at)| {
                let mut s = format!("[{m}]");
                let i = at.index(s.len() + 1);
                let i = (0..=i).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
                s.insert_str(i, junk);
                s
            }),
        1 => any_text().prop_map(|s| format!("[{s}")),
        1 => any_text(),
    ]
}

/// CSV text.
fn csv_text() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        6 => joined(number(), &[",", ", ", ";", "\t", " ", ",,", ""], 0..5),
        1 => Just(String::new()),
        1 => any_text().prop_map(|s| format!("# {s}")),
        1 => any_text(),
    ];
    (any::<bool>(), joined(line, &["\n", "\r\n", "\n\n"], 0..6))
        .prop_map(|(bom, t)| if bom { format!("\u{feff}{t}") } else { t })
}

/// Matrix Market text: a banner from real and wrong words, a size line and entries.
fn mtx_text() -> impl Strategy<Value = String> {
    let word = |v: Vec<&'static str>| prop::sample::select(v).prop_map(String::from);
    let banner = (
        word(vec![
            "%%MatrixMarket",
            "%%matrixmarket",
            "%MatrixMarket",
            "%%MatrixMarket ",
            "",
        ]),
        word(vec!["matrix", "vector", "Matrix", ""]),
        word(vec!["coordinate", "array", "foo", ""]),
        word(vec!["real", "integer", "complex", "pattern", "double", ""]),
        word(vec![
            "general",
            "symmetric",
            "skew-symmetric",
            "hermitian",
            "SYMMETRIC",
            "",
        ]),
    )
        .prop_map(|(a, b, c, d, e)| format!("{a} {b} {c} {d} {e}"));
    let dim = prop_oneof![
        4 => (0usize..6).prop_map(|v| v.to_string()),
        1 => word(vec![
            "-1", "50000000", "50000001", "7071", "18446744073709551615", "1e3", "two", "1.5",
        ]),
    ];
    let size = joined(dim.clone(), &[" ", "  ", "\t", ","], 1..5);
    let entry = joined(
        prop_oneof![3 => dim, 2 => number()],
        &[" ", "\t", "  "],
        1..5,
    );
    (
        banner,
        prop::collection::vec(any_text().prop_map(|s| format!("%{s}")), 0..2),
        size,
        prop::collection::vec(entry, 0..8),
        any::<bool>(),
    )
        .prop_map(|(b, comments, size, entries, crlf)| {
            let nl = if crlf { "\r\n" } else { "\n" };
            let mut lines = vec![b];
            lines.extend(comments);
            lines.push(size);
            lines.extend(entries);
            lines.join(nl)
        })
}

// ------------------------------------------------------------------- matrix parsers ---

fn check_input_error(arg: &str, e: &teq::input::InputError) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(!e.message.trim().is_empty(), "empty message: {msg:?}");
    prop_assert!(msg.contains(arg), "{msg:?} does not name {arg}");
    Ok(())
}

#[test]
fn fuzz_inline_matrix() {
    fuzz("inline matrix", 512, inline_text(), |s| {
        if let Err(e) = parse_matrix("--stiffness", &s) {
            check_input_error("--stiffness", &e)?;
        }
        Ok(())
    });
}

#[test]
fn fuzz_inline_vector() {
    fuzz("inline vector", 512, inline_text(), |s| {
        if let Err(e) = parse_vector("--x0", &s) {
            check_input_error("--x0", &e)?;
        }
        Ok(())
    });
}

#[test]
fn fuzz_csv_matrix() {
    fuzz("csv matrix", 512, csv_text(), |s| {
        match parse_csv_matrix("--mass", Some(Path::new("m.csv")), &s) {
            Ok(m) => prop_assert!(m.rows() >= 1 && m.cols() >= 1),
            Err(e) => {
                check_input_error("--mass", &e)?;
                prop_assert!(e.to_string().contains("m.csv"));
            }
        }
        Ok(())
    });
}

#[test]
fn fuzz_matrix_market() {
    fuzz("matrix market", 512, mtx_text(), |s| {
        match parse_matrix_market("--damping", Some(Path::new("d.mtx")), &s) {
            Ok(m) => prop_assert!(m.rows() >= 1 && m.cols() >= 1),
            Err(e) => {
                check_input_error("--damping", &e)?;
                prop_assert!(e.to_string().contains("d.mtx"));
            }
        }
        Ok(())
    });
}

/// Matrix files through the path dispatch (`parse_matrix` with a .csv / .mtx path).
#[test]
fn fuzz_matrix_files() {
    let dir = tempfile::tempdir().unwrap();
    let n = AtomicUsize::new(0);
    let strategy = prop_oneof![
        csv_text().prop_map(|t| ("csv", t)),
        mtx_text().prop_map(|t| ("mtx", t)),
        mtx_text().prop_map(|t| ("MTX", t)),
    ];
    fuzz("matrix files", 256, strategy, |(ext, text)| {
        let p = dir
            .path()
            .join(format!("f{}.{ext}", n.fetch_add(1, Ordering::Relaxed)));
        std::fs::write(&p, &text).unwrap();
        if let Err(e) = parse_matrix("--jacobian", &p.display().to_string()) {
            check_input_error("--jacobian", &e)?;
            prop_assert!(e.to_string().contains(&p.display().to_string()));
        }
        Ok(())
    });
}

// -------------------------------------------------------------------------- tableaux ---

fn toml_value() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        4 => number().prop_filter("a TOML-ish number", |s| !s.is_empty()),
        1 => any::<String>().prop_map(|s| format!("{s:?}")),
        1 => prop::sample::select(vec!["true", "false", "nan", "+inf", "-inf", "1979-05-27", "{}", "[]"])
            .prop_map(String::from),
    ];
    leaf.prop_recursive(3, 24, 5, |inner| {
        prop::collection::vec(inner, 0..5).prop_map(|v| format!("[{}]", v.join(", ")))
    })
}

fn numbers_array(len: std::ops::Range<usize>) -> impl Strategy<Value = String> {
    prop::collection::vec(number(), len).prop_map(|v| {
        let v: Vec<String> = v
            .into_iter()
            .map(|s| if s.is_empty() { "0".into() } else { s })
            .collect();
        format!("[{}]", v.join(", "))
    })
}

fn tableau_text() -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec!["name", "order", "a", "b", "c", "d", "A", "stages"]);
    let field = prop_oneof![
        3 => (0usize..5).prop_flat_map(|s| {
            (
                prop::collection::vec(numbers_array(s..s + 2), s..s + 2),
                numbers_array(s..s + 1),
                numbers_array(s..s + 2),
            )
        })
        .prop_map(|(a, b, c)| format!("a = [{}]\nb = {b}\nc = {c}", a.join(", "))),
        2 => (key, toml_value()).prop_map(|(k, v)| format!("{k} = {v}")),
    ];
    let doc = prop::collection::vec(field, 0..4)
        .prop_map(|f| f.join("\n"))
        .boxed();
    prop_oneof![
        5 => doc.clone(),
        1 => (doc, any::<prop::sample::Index>()).prop_map(|(d, i)| {
            let mut at = i.index(d.len() + 1);
            while !d.is_char_boundary(at) {
                at -= 1;
            }
            d[..at].to_string()
        }),
        1 => any_text(),
    ]
}

fn tableau_json() -> impl Strategy<Value = String> {
    let num = prop_oneof![
        3 => any::<f64>().prop_filter("finite", |v| v.is_finite()).prop_map(|v| format!("{v}")),
        1 => prop::sample::select(vec!["1e999", "-1e999", "NaN", "null", "\"1\"", "true", "[]", "{}"])
            .prop_map(String::from),
    ]
    .boxed();
    let arr = |n: std::ops::Range<usize>| {
        prop::collection::vec(num.clone(), n).prop_map(|v| format!("[{}]", v.join(",")))
    };
    prop_oneof![
        4 => (prop::collection::vec(arr(0..4), 0..4), arr(0..4), arr(0..4), any::<bool>())
            .prop_map(|(a, b, c, extra)| {
                let extra = if extra { ", \"x\": 1" } else { "" };
                format!("{{\"a\": [{}], \"b\": {b}, \"c\": {c}{extra}}}", a.join(","))
            }),
        1 => any_text(),
    ]
}

#[test]
fn fuzz_tableau_files() {
    let dir = tempfile::tempdir().unwrap();
    let n = AtomicUsize::new(0);
    let strategy = prop_oneof![
        3 => tableau_text().prop_map(|t| ("toml", t)),
        1 => tableau_text().prop_map(|t| ("txt", t)),
        2 => tableau_json().prop_map(|t| ("json", t)),
        1 => tableau_json().prop_map(|t| ("JSON", t)),
    ];
    fuzz("tableau files", 512, strategy, |(ext, text)| {
        let p = dir
            .path()
            .join(format!("t{}.{ext}", n.fetch_add(1, Ordering::Relaxed)));
        std::fs::write(&p, &text).unwrap();
        match teq::methods::tableau::load(&p) {
            Ok(t) => {
                let s = t.tableau.stages();
                prop_assert!(s >= 1);
                prop_assert_eq!(t.tableau.b.len(), s);
                prop_assert_eq!(t.tableau.c.len(), s);
                let _ = t
                    .tableau
                    .stability_function(nalgebra::Complex::new(-1.0, 0.5));
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(&p.display().to_string()), "{msg:?}");
                prop_assert!(msg.len() > p.display().to_string().len() + 20, "{msg:?}");
            }
        }
        // The same file through the method catalogue.
        if let Err(e) = teq::methods::Method::from_name(
            &format!("tableau:{}", p.display()),
            &Default::default(),
        ) {
            prop_assert!(!e.to_string().trim().is_empty());
        }
        Ok(())
    });
}

// ------------------------------------------------------------------------ case files ---

const CASE_FIELDS: &[&str] = &[
    "name",
    "method",
    "beta",
    "gamma",
    "equation",
    "lambda",
    "g",
    "k",
    "d",
    "c",
    "x0",
    "v0",
    "jacobian",
    "mass",
    "stiffness",
    "damping",
    "rayleigh",
    "check",
    "expect",
    "tol",
    "t_end",
    "fps",
    "amplitude_loss_per_second",
    "period_error",
    "no_overshoot",
    "comment",
    "source",
    "colour",
    "case",
];

fn case_value(field: &'static str) -> BoxedStrategy<String> {
    let words = |v: Vec<&'static str>| {
        prop::sample::select(v)
            .prop_map(|s| format!("{s:?}"))
            .boxed()
    };
    let specific = match field {
        "method" => words(vec![
            "forward-euler",
            "rk4",
            "newmark",
            "all",
            "notes",
            "xnotesx",
            "",
            "fe,,rk4",
            "tableau:missing.toml",
            "tableau:",
            "tableau:/dev/null",
        ]),
        "equation" => words(vec![
            "scalar",
            "constant",
            "spring",
            "damping",
            "oscillator",
            "drag",
            "linear",
            "system",
            "nope",
            "",
        ]),
        "check" => words(vec![
            "stability",
            "stability-dt",
            "monotonicity",
            "simulated-stability",
            "simulated-monotonicity",
            "order-x",
            "order-v",
            "ssp",
            "rho-inf",
            "substeps-per-frame",
            "k-max",
            "stabilty",
            "",
        ]),
        "expect" => words(vec![
            "never",
            "unconditional",
            "not-applicable",
            "exact",
            "floor",
            "none",
            "inf",
            "sometimes",
            "",
        ]),
        "jacobian" | "mass" | "stiffness" | "damping" => {
            inline_text().prop_map(|s| format!("{s:?}")).boxed()
        }
        "lambda" => words(vec!["-1", "2i", "-1+2i", "abc", "", "nan", "1e400i"]),
        _ => toml_value().boxed(),
    };
    prop_oneof![3 => specific, 2 => toml_value()].boxed()
}

fn case_text() -> impl Strategy<Value = String> {
    let field = prop::sample::select(CASE_FIELDS)
        .prop_flat_map(|f| case_value(f).prop_map(move |v| format!("{f} = {v}")));
    let table =
        prop::collection::vec(field, 0..10).prop_map(|f| format!("[[case]]\n{}", f.join("\n")));
    let doc = prop::collection::vec(
        prop_oneof![
            8 => table,
            1 => Just("[case]".to_string()),
            1 => Just("[case.sub]\nx = 1".to_string()),
            1 => Just("title = \"x\"".to_string()),
        ],
        0..3,
    )
    .prop_map(|t| t.join("\n"))
    .boxed();
    prop_oneof![
        6 => doc.clone(),
        1 => (doc, any::<prop::sample::Index>()).prop_map(|(d, i)| {
            let mut at = i.index(d.len() + 1);
            while !d.is_char_boundary(at) {
                at -= 1;
            }
            d[..at].to_string()
        }),
        1 => any_text(),
    ]
}

#[test]
fn fuzz_case_files() {
    let dir = tempfile::tempdir().unwrap();
    fuzz("case files", 512, case_text(), |text| {
        match teq::analysis::check::parse("fuzz.toml", dir.path(), &text) {
            Ok(cases) => {
                for c in &cases {
                    prop_assert!(c.tol.is_finite() && c.tol >= 0.0, "tol {}", c.tol);
                    if let Some(t) = c.t_end {
                        prop_assert!(t.is_finite() && t > 0.0, "t_end {t}");
                    }
                    if let teq::analysis::check::Expect::Number(v) = &c.expect {
                        prop_assert!(!v.is_nan(), "expect nan accepted");
                    }
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("fuzz.toml"), "{msg:?}");
                prop_assert!(msg.contains("line "), "{msg:?}");
            }
        }
        Ok(())
    });
}

// ------------------------------------------------------------- the argument parser ---

const COMMANDS: &[&str] = &[
    "methods",
    "equations",
    "sweep",
    "limits",
    "order",
    "table",
    "plot",
    "advise",
    "check",
    "work",
    "completions",
    "man",
    "help",
    "bogus",
    "",
];

const FLAGS: &[&str] = &[
    "-m",
    "--methods",
    "--beta",
    "--gamma",
    "-e",
    "--equation",
    "--lambda",
    "--g",
    "--k",
    "--d",
    "--c",
    "--x0",
    "--v0",
    "--jacobian",
    "--mass",
    "--stiffness",
    "--damping",
    "--rayleigh",
    "--dt",
    "--points",
    "--spacing",
    "--t-end",
    "--periods",
    "-f",
    "--format",
    "-o",
    "--output",
    "--damping-tol",
    "--velocity",
    "--width",
    "--height",
    "--title",
    "--scene",
    "--fps",
    "--amplitude-loss",
    "--period-error",
    "--no-overshoot",
    "--gravity",
    "--baseline",
    "--update",
    "--tol",
    "--max-steps",
    "--target",
    "--cost",
    "--error",
    "--no-timings",
    "--color",
    "--threads",
    "-h",
    "--help",
    "-V",
    "--version",
    "--",
    "-",
];

fn arg_value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => number(),
        2 => prop::sample::select(vec![
            "fe", "rk4", "newmark", "all", "notes", "xnotesx", "tableau:", "spring", "scalar",
            "system", "linear", "log", "lin", "json", "csv", "table", "markdown", "xml",
            "trajectory", "region", "1:2", "0:1", "-1:1", "1e-300:1e-299", "[[1]]", "[[1,2],[3]]",
            "1,1", "a=1", "=", ":", "-", "--", "-1", "-0.5", "--k",
        ])
        .prop_map(String::from),
        1 => any::<String>(),
    ]
}

fn argv() -> impl Strategy<Value = Vec<String>> {
    (
        prop::sample::select(COMMANDS),
        prop::option::of(prop::sample::select(vec!["trajectory", "convergence", "amplification", "region", "x"])),
        prop::collection::vec(
            prop_oneof![
                3 => (prop::sample::select(FLAGS), arg_value()).prop_map(|(f, v)| vec![f.to_string(), v]),
                1 => (prop::sample::select(FLAGS), arg_value()).prop_map(|(f, v)| vec![format!("{f}={v}")]),
                1 => prop::sample::select(FLAGS).prop_map(|f| vec![f.to_string()]),
                1 => arg_value().prop_map(|v| vec![v]),
            ],
            0..6,
        ),
    )
        .prop_map(|(cmd, kind, rest)| {
            let mut v = vec!["teq".to_string(), cmd.to_string()];
            if cmd == "plot" {
                v.extend(kind.map(String::from));
            }
            v.extend(rest.into_iter().flatten());
            v
        })
}

#[test]
fn fuzz_argument_parser() {
    use clap::Parser;
    fuzz("argument parser", 2048, argv(), |v| {
        if let Err(e) = teq::cli::Cli::try_parse_from(&v) {
            prop_assert!(!e.to_string().trim().is_empty(), "{v:?}");
        }
        Ok(())
    });
}

/// The binary end to end on random argument vectors of cheap commands: exit 0, 1 or 2, never
/// a panic or a signal, and exit 2 says why.
#[test]
fn fuzz_binary_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let cheap = (
        prop::sample::select(vec![
            "sweep", "limits", "order", "advise", "table", "check", "plot", "work",
        ]),
        prop::collection::vec(
            (
                prop::sample::select(vec![
                    "-e",
                    "--lambda",
                    "--k",
                    "--d",
                    "--c",
                    "--g",
                    "--x0",
                    "--v0",
                    "--dt",
                    "--points",
                    "--t-end",
                    "--periods",
                    "--beta",
                    "--gamma",
                    "--fps",
                    "--damping-tol",
                    "--rayleigh",
                    "--stiffness",
                    "--tol",
                    "-f",
                    "--max-steps",
                    "--threads",
                    "--target",
                ]),
                arg_value(),
            ),
            0..4,
        ),
    );
    fuzz("binary arguments", 64, cheap, |(cmd, flags)| {
        let mut args: Vec<String> = vec![cmd.to_string()];
        match cmd {
            "plot" => args.extend([
                "trajectory".into(),
                "-o".into(),
                dir.path().join("p.svg").display().to_string(),
            ]),
            "check" => args.push("-".into()),
            "table" => {}
            _ => args.extend(["-m".into(), "fe".into()]),
        }
        for (f, v) in flags {
            args.push(f.to_string());
            args.push(v);
        }
        let out = super::teq()
            .args(&args)
            .current_dir(dir.path())
            .write_stdin("[[case]]\nname = \"x\"\nmethod = \"fe\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 2\n")
            .timeout(Duration::from_secs(20))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!stderr.contains("panicked"), "teq {args:?}: {stderr}");
        let code = out.status.code();
        prop_assert!(
            matches!(code, Some(0..=2)),
            "teq {args:?}: exit {code:?}: {stderr}"
        );
        if code == Some(2) {
            prop_assert!(!stderr.trim().is_empty(), "teq {args:?}: exit 2 in silence");
        }
        Ok(())
    });
}

// ---------------------------------------------------------------------------- scenes ---

fn scene_text() -> impl Strategy<Value = String> {
    let top = prop::sample::select(vec![
        "fps",
        "methods",
        "gravity",
        "stiffest_k",
        "largest_d",
        "visible_k",
        "visible_d",
        "colour",
    ]);
    let eq_key = prop::sample::select(vec![
        "name",
        "mass",
        "stiffness",
        "damping",
        "rayleigh",
        "jacobian",
        "k",
        "d",
        "x0",
        "v0",
        "lambda",
    ]);
    let tol_key = prop::sample::select(vec![
        "amplitude_loss_per_second",
        "period_error",
        "no_overshoot",
        "loss",
    ]);
    let value = prop_oneof![
        3 => toml_value(),
        1 => prop::sample::select(vec![
            "\"system\"", "\"spring\"", "\"sprnig\"", "\"[[4,-1],[-1,4]]\"", "\"[[-1]]\"",
            "\"missing.mtx\"", "\"fe,rk4\"", "\"xnotesx\"", "[0.1, 0.01]", "[1, 2, 3]",
        ])
        .prop_map(String::from),
    ];
    (
        prop::collection::vec((top, value.clone()), 0..4),
        prop::option::of(prop::collection::vec((eq_key, value.clone()), 0..4)),
        prop::option::of(prop::collection::vec((tol_key, value), 0..3)),
    )
        .prop_map(|(top, eq, tol)| {
            let mut s: String = top.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
            if let Some(eq) = eq {
                s += "[equation]\n";
                s += &eq
                    .iter()
                    .map(|(k, v)| format!("{k} = {v}\n"))
                    .collect::<String>();
            }
            if let Some(t) = tol {
                s += "[tolerances]\n";
                s += &t
                    .iter()
                    .map(|(k, v)| format!("{k} = {v}\n"))
                    .collect::<String>();
            }
            s
        })
}

#[test]
fn fuzz_scene_files() {
    let dir = tempfile::tempdir().unwrap();
    let n = AtomicUsize::new(0);
    fuzz("scene files", 48, scene_text(), |text| {
        let p = dir
            .path()
            .join(format!("s{}.toml", n.fetch_add(1, Ordering::Relaxed)));
        std::fs::write(&p, &text).unwrap();
        let out = super::teq()
            .args(["advise", "--no-timings", "-m", "fe,se,be", "--scene"])
            .arg(&p)
            .timeout(Duration::from_secs(20))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!stderr.contains("panicked"), "{text}\n{stderr}");
        let code = out.status.code();
        prop_assert!(
            matches!(code, Some(0 | 2)),
            "{text}\nexit {code:?}: {stderr}"
        );
        if code == Some(2) {
            prop_assert!(!stderr.trim().is_empty());
        }
        Ok(())
    });
}

// ------------------------------------------------------- ranges, complex numbers, lists ---

/// `--dt` text: `MIN:MAX` from number tokens, a single number, or junk.
fn range_text() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (number(), prop::sample::select(vec![":", "::", " : ", ";", "..", "-"]), number())
            .prop_map(|(a, s, b)| format!("{a}{s}{b}")),
        2 => number(),
        1 => joined(number(), &[":"], 0..5),
        1 => any_text(),
    ]
}

/// `parse_range` and the grid it feeds: an error is `InvalidArgument` naming `--dt` (or
/// `--points`) and quoting the text given; a grid that validates has finite, positive,
/// ordered ends and as many steps as asked (one when the ends coincide), ascending from MIN
/// exactly (to MAX exactly when there are two or more).
#[test]
fn fuzz_ranges() {
    use teq::analysis::{Grid, Spacing, parse_range};
    let points = prop_oneof![
        3 => 0usize..12,
        1 => prop::sample::select(vec![1_000_000usize, 1_000_001, usize::MAX]),
    ];
    let spacing = prop::sample::select(vec![Spacing::Log, Spacing::Lin]);
    fuzz(
        "ranges",
        2048,
        (range_text(), points, spacing),
        |(s, n, sp)| {
            match parse_range(&s) {
                Ok((a, b)) => match Grid::new(a, b, n, sp) {
                    Ok(g) => {
                        prop_assert!(g.min.is_finite() && g.min > 0.0 && g.min <= g.max, "{s:?}");
                        prop_assert!(g.max.is_finite(), "{s:?}");
                        // A single value when the ends coincide (documented on `Grid::new`).
                        prop_assert_eq!(g.points, if a == b { 1 } else { n });
                        // Log grids whose MAX/MIN overflows are `log_grid_spanning_the_range`.
                        if n <= 1000 && (sp == Spacing::Lin || (b / a).is_finite()) {
                            let v = g.values();
                            prop_assert_eq!(v.len(), g.points);
                            prop_assert!(
                                v.iter().all(|x| x.is_finite() && *x > 0.0),
                                "{s:?}: {v:?}"
                            );
                            prop_assert!(v.windows(2).all(|w| w[0] <= w[1]), "{s:?}: {v:?}");
                            prop_assert_eq!(v[0], a);
                            if g.points > 1 {
                                prop_assert_eq!(v[v.len() - 1], b);
                            }
                        }
                    }
                    Err(teq::Error::InvalidArgument { arg, .. }) => {
                        prop_assert!(arg == "--dt" || arg == "--points", "{s:?}: {arg}");
                    }
                    Err(e) => prop_assert!(false, "{s:?}: untyped grid error {e}"),
                },
                Err(teq::Error::InvalidArgument { arg, value, .. }) => {
                    prop_assert_eq!(arg, "--dt");
                    prop_assert!(quotes(&value, &s), "{s:?} quoted as {value:?}");
                }
                Err(e) => prop_assert!(false, "{s:?}: unexpected error kind {e}"),
            }
            Ok(())
        },
    );
}

/// `--lambda` text: real and imaginary parts from number tokens, or junk.
fn complex_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => (number(), prop::sample::select(vec!["+", "-", "", " + ", "e", "E-"]), number(), prop::sample::select(vec!["i", "j", "I", "", "ii"]))
            .prop_map(|(a, s, b, i)| format!("{a}{s}{b}{i}")),
        2 => (number(), prop::sample::select(vec!["i", "j", ""])).prop_map(|(a, i)| format!("{a}{i}")),
        1 => prop::sample::select(vec!["i", "-i", "+i", "+", "-", "e", "1e+i", "1e-i", "--1i", "1+-2i", "1e308+1e308i", "1e-320i", " - i "])
            .prop_map(String::from),
        1 => any_text(),
    ]
}

/// `parse_complex`: finite values or `InvalidArgument` naming `--lambda` with the text given.
#[test]
fn fuzz_complex_numbers() {
    fuzz("complex numbers", 2048, complex_text(), |s| {
        match teq::equations::parse_complex(&s) {
            Ok(z) => prop_assert!(z.re.is_finite() && z.im.is_finite(), "{s:?}: {z}"),
            Err(teq::Error::InvalidArgument { arg, value, .. }) => {
                prop_assert_eq!(arg, "--lambda");
                prop_assert!(quotes(&value, &s), "{s:?} quoted as {value:?}");
            }
            Err(e) => prop_assert!(false, "{s:?}: unexpected error kind {e}"),
        }
        Ok(())
    });
}

/// `-m` lists: real names, aliases in any case, `all`, `notes`, near misses, tableau paths
/// and junk; with random Newmark parameters. Errors are typed, and an unknown name is quoted
/// exactly as it appears in the list.
#[test]
fn fuzz_method_lists() {
    use teq::methods::{Method, MethodOptions};
    let name = prop_oneof![
        5 => prop::sample::select(vec![
            "fe", "forward-euler", "FE", "Rk4", "rk3", "tvd-rk3", "midpoint", "heun", "be",
            "backward-euler", "trapezoidal", "implicit-midpoint", "se", "symplectic-euler",
            "staggered-euler", "common-explicit", "implicit-compromise", "newmark", "NEWMARK",
            "all", "ALL", "notes", "Notes", "xnotesx", "notesx", "allx", "rk5", "", " ",
            "tableau:", "tableau:/nonexistent/notes.toml", "tableau:/dev/null", "tableau:notes",
        ])
        .prop_map(String::from),
        1 => any_text().prop_filter("no comma", |s| !s.contains(',')),
    ];
    let list = joined(name, &[",", ", ", " ,", ",,"], 0..5);
    let param = prop_oneof![
        2 => Just(None),
        2 => prop::sample::select(vec![0.0, 0.25, 0.5, 1.0, -1.0, 1e308, f64::NAN, f64::INFINITY, -0.0])
            .prop_map(Some),
        1 => any::<f64>().prop_map(Some),
    ];
    fuzz(
        "method lists",
        1024,
        (list, param.clone(), param),
        |(list, beta, gamma)| {
            let opts = MethodOptions { beta, gamma };
            match Method::parse_list(&list, &opts) {
                Ok(ms) => {
                    prop_assert!(!ms.is_empty(), "{list:?}: empty list accepted");
                    for m in &ms {
                        prop_assert!(!m.name.is_empty());
                        let _ = m.info();
                    }
                }
                Err(teq::Error::UnknownMethod { name, .. }) => {
                    prop_assert!(list.contains(name.as_str()), "{list:?}: quoted as {name:?}");
                }
                Err(teq::Error::InvalidArgument { arg, value, .. }) => {
                    prop_assert!(
                        ["--methods", "--beta", "--gamma"].contains(&arg.as_str()),
                        "{list:?}: {arg}"
                    );
                    if arg == "--methods" {
                        prop_assert!(quotes(&value, &list), "{list:?} quoted as {value:?}");
                    }
                }
                Err(teq::Error::Tableau { .. }) => {}
                Err(e) => prop_assert!(false, "{list:?}: unexpected error kind {e}"),
            }
            Ok(())
        },
    );
}

/// A log grid whose ends are 1e308 apart (MAX / MIN overflows) still holds finite steps.
#[test]
fn log_grid_spanning_the_range() {
    use teq::analysis::{Grid, Spacing};
    fuzz(
        "log grid values",
        256,
        (1e-308f64..1e-300, 1.0f64..1e10, 3usize..50),
        |(a, b, n)| {
            let g = Grid::new(a, b, n, Spacing::Log).unwrap();
            let v = g.values();
            prop_assert!(
                v.iter().all(|x| x.is_finite() && *x > 0.0),
                "{a:e}:{b:e} x {n}: {v:?}"
            );
            Ok(())
        },
    );
}
