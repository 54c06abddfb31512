//! Bad and extreme inputs, end to end: every command and every file parser (tableau, case file,
//! scene, inline / CSV / Matrix Market matrices, baselines). Each row of the table below is one
//! test: the arguments (fixture files are written once to a folder, `@` in an argument is that
//! folder), the exit code wanted, and the fragments the standard error must hold (the flag or
//! file, line and field, the value quoted as given). Every case also checks that nothing
//! panicked.
//!
//! The conventions (docs/guide.md, the issue): a usage or input error exits 2 with a message
//! naming the argument and the value; a failed check exits 1; a parameter that the command does
//! not use is an error; negative numbers parse as values; an extreme but legal input either runs
//! or is refused with exit 2 and a message naming `--max-steps`, the flag that raises the work
//! budget; a closed or full standard output is an error, a broken pipe is quiet.
//!
//! Tests never depend on timing, but each run is bounded by a 20 s timeout (so a hang is a
//! failure, not a stuck CI) and by an 8 GB address-space limit (so a runaway allocation aborts
//! instead of exhausting the machine). Each case appends its exit code and wall time to
//! `$CARGO_TARGET_TMPDIR/bad_inputs.tsv` for the report; `tests/bad_inputs/explore.sh` is the
//! wider exploration the table was drawn from.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// What a case must do.
#[derive(Clone, Copy, Debug)]
enum Want {
    /// Exit with this code, and standard error holds every fragment.
    Exit(i32),
    /// Extreme but legal: either runs (exit 0) or is refused with exit 2 and a message naming
    /// `--max-steps`.
    RunOrBudget,
    /// Astronomical work: refused with exit 2, naming `--max-steps`.
    Budget,
    /// Exit 0 and say nothing on standard error (a broken pipe).
    Quiet,
    /// Absurd but well-formed: refused with exit 2, either as out of range (standard error
    /// holds every fragment) or as over the work budget (naming `--max-steps`).
    Refused,
}

const USAGE: Want = Want::Exit(2);
const FAILED: Want = Want::Exit(1);
const OK: Want = Want::Exit(0);
const RUN_OR_BUDGET: Want = Want::RunOrBudget;
const BUDGET: Want = Want::Budget;
const QUIET: Want = Want::Quiet;
const REFUSED: Want = Want::Refused;

/// One row of the table.
struct Case {
    name: &'static str,
    /// Arguments after `teq`; or `["sh", SCRIPT]`: a shell script run with `$0` the binary.
    args: &'static [&'static str],
    want: Want,
    /// Fragments standard error must contain.
    has: &'static [&'static str],
    /// Fragments it must not contain (besides "panicked").
    not: &'static [&'static str],
}

const TIMEOUT: Duration = Duration::from_secs(20);
/// `ulimit -v` of every run, in KiB.
const MEMORY_KIB: u64 = 8_000_000;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_teq")
}

fn report_file() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_inputs.tsv")
}

/// The fixture folder, written once per test process, in a folder of its own so that two test
/// runs at once (two checkouts' CI, a developer's second terminal) never share one. It is
/// deliberately deep (more than 100 characters however short the checkout's path), so that a
/// message that cuts a long path short fails here as it would in a deep CI checkout.
fn dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("bad_inputs.{}", std::process::id()))
            .join(
                "a-folder-name-long-enough-that-every-fixture-path-is-longer-than-a-clipped-quote",
            );
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        write_fixtures(&d);
        let _ = std::fs::remove_file(report_file());
        d
    })
}

fn subst(s: &str) -> String {
    s.replace('@', &dir().display().to_string())
}

fn run(c: &Case) {
    let mut cmd = assert_cmd::Command::new("sh");
    let script = match c.args {
        ["sh", script] => subst(script),
        _ => r#"exec "$0" "$@""#.to_string(),
    };
    cmd.arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB}; {script}"))
        .arg(bin());
    if !matches!(c.args, ["sh", _]) {
        cmd.args(c.args.iter().map(|a| subst(a)));
    }
    cmd.current_dir(dir()).timeout(TIMEOUT);
    let start = Instant::now();
    let out = cmd.output().expect("run teq");
    let secs = start.elapsed().as_secs_f64();
    let code = out.status.code();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let first = stderr
        .lines()
        .find(|l| !l.trim().is_empty() && !l.starts_with("warning"))
        .unwrap_or("")
        .chars()
        .take(300)
        .collect::<String>();
    let mut problems = Vec::new();
    if stderr.contains("panicked") {
        problems.push("it panicked".to_string());
    }
    // Every message stays a few lines, whatever value it quotes (teq's LINES_MAX, LINE_MAX).
    if stderr.len() > 2000 || stderr.lines().count() > 13 {
        problems.push(format!(
            "standard error is {} bytes in {} lines (at most 2000 in 13)",
            stderr.len(),
            stderr.lines().count()
        ));
    }
    let has_all = |frags: &[&str]| -> Vec<String> {
        frags
            .iter()
            .map(|f| subst(f))
            .filter(|f| !stderr.contains(f.as_str()))
            .map(|f| format!("standard error lacks {f:?}"))
            .collect()
    };
    match c.want {
        Want::Exit(n) => {
            if code != Some(n) {
                problems.push(format!("exit code {code:?}, wanted {n}"));
            }
            problems.extend(has_all(c.has));
        }
        Want::Budget => {
            if code != Some(2) {
                problems.push(format!(
                    "exit code {code:?}, wanted 2 (a work-budget refusal)"
                ));
            }
            problems.extend(has_all(c.has));
            problems.extend(has_all(&["--max-steps"]));
        }
        Want::RunOrBudget => match code {
            Some(0) => {}
            // Refused for its work, or for a rate that double precision cannot carry (the
            // documented 1e-150..1e150 range), naming the argument.
            Some(2) if stderr.contains("lies within 1e-150 to 1e150") => {
                problems.extend(has_all(c.has));
                problems.extend(has_all(&["invalid value '"]));
            }
            Some(2) => {
                problems.extend(has_all(c.has));
                problems.extend(has_all(&["--max-steps"]));
            }
            _ => problems.push(format!(
                "exit code {code:?}, wanted 0 (ran) or 2 naming --max-steps (refused)"
            )),
        },
        Want::Refused => {
            if code != Some(2) {
                problems.push(format!("exit code {code:?}, wanted 2 (refused)"));
            } else if !stderr.contains("--max-steps") {
                problems.extend(has_all(c.has));
            }
        }
        Want::Quiet => {
            if code != Some(0) {
                problems.push(format!("exit code {code:?}, wanted 0"));
            }
            if !stderr.trim().is_empty() {
                problems.push("standard error is not empty".to_string());
            }
        }
    }
    for f in c.not {
        if stderr.contains(f) {
            problems.push(format!("standard error holds {f:?}"));
        }
    }
    let shown = match c.args {
        ["sh", s] => format!("sh -c '{s}'"),
        a => format!("teq {}", shell_words(a)),
    };
    record(c.name, code, secs, problems.is_empty(), &shown, &first);
    assert!(
        problems.is_empty(),
        "{}: {shown}\n  {}\n  exit {code:?} after {secs:.2} s; stderr:\n{}",
        c.name,
        problems.join("\n  "),
        stderr.chars().take(2000).collect::<String>()
    );
}

fn shell_words(a: &[&str]) -> String {
    a.iter()
        .map(|s| {
            if s.is_empty() || s.contains(|c: char| " [](){}|&;<>'\"$*?".contains(c)) {
                format!("'{s}'")
            } else {
                s.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn record(name: &str, code: Option<i32>, secs: f64, pass: bool, cmd: &str, first: &str) {
    let code = code.map_or("killed".to_string(), |c| c.to_string());
    let line = format!(
        "{name}\t{code}\t{secs:.3}\t{}\t{cmd}\t{first}\n",
        if pass { "pass" } else { "FAIL" }
    );
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(report_file())
    {
        let _ = f.write_all(line.as_bytes());
    }
}

/// The table: `name: [args] => WANT [fragments] (not [fragments]);`, one test per row.
macro_rules! cases {
    ($($(#[$attr:meta])* $name:ident: [$($a:expr),* $(,)?] => $want:expr, [$($h:expr),* $(,)?] $(not [$($n:expr),* $(,)?])?;)*) => {
        $(
            $(#[$attr])*
            #[test]
            fn $name() {
                run(&Case {
                    name: stringify!($name),
                    args: &[$($a),*],
                    want: $want,
                    has: &[$($h),*],
                    not: &[$($($n),*)?],
                });
            }
        )*
        /// Every case: its name and arguments.
        const CASES: &[(&str, &[&str])] = &[$((stringify!($name), &[$($a),*])),*];
    };
}

/// clap's message for a negative number taken as a flag.
const UNEXPECTED: &str = "unexpected argument";

cases! {
    // ---------------------------------------------------------------- clap, every command ---
    no_subcommand: [] => USAGE, ["Usage"];
    unknown_subcommand: ["bogus"] => USAGE, ["'bogus'"];
    sweep_unknown_flag: ["sweep", "--bogus"] => USAGE, ["--bogus"];
    sweep_stray_positional: ["sweep", "extra"] => USAGE, ["'extra'"];
    methods_stray_positional: ["methods", "extra"] => USAGE, ["'extra'"];
    methods_bad_format: ["methods", "-f", "xml"] => USAGE, ["--format", "'xml'"];
    equations_bad_format: ["equations", "-f", "xml"] => USAGE, ["--format", "'xml'"];
    methods_reports_the_algebra_of_methods: ["methods", "-m", "rk4"] => OK, [];
    methods_unknown_method: ["methods", "-m", "rk5"] => USAGE, ["'rk5'", "rk4"];
    equations_takes_no_equation_flag: ["equations", "-e", "spring"] => USAGE, ["-e"];
    sweep_bad_spacing: ["sweep", "--spacing", "cubic"] => USAGE, ["--spacing", "'cubic'"];
    sweep_missing_value: ["sweep", "-m"] => USAGE, ["--methods"];
    sweep_points_word: ["sweep", "--points", "abc"] => USAGE, ["--points", "'abc'"];
    sweep_points_negative: ["sweep", "--points", "-1"] => USAGE, ["--points", "'-1'"] not [UNEXPECTED];
    sweep_points_zero: ["sweep", "--points", "0"] => USAGE, ["--points", "'0'"];
    sweep_points_1e9: ["sweep", "--points", "1e9"] => REFUSED, ["--points", "'1e9'"];
    sweep_points_billion: ["sweep", "--points", "1000000000"] => REFUSED, ["--points", "'1000000000'"];
    sweep_points_u64_max: ["sweep", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    sweep_points_past_u64: ["sweep", "--points", "18446744073709551616"] => USAGE, ["--points", "'18446744073709551616'"];

    // ------------------------------------------------------------------------ -m, --beta ---
    sweep_unknown_method: ["sweep", "-m", "xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    sweep_empty_method_list: ["sweep", "-m", ""] => USAGE, ["--methods", "''"];
    sweep_empty_method_entry: ["sweep", "-m", "fe,,rk4"] => USAGE, ["--methods", "'fe,,rk4'"];
    sweep_trailing_comma_method: ["sweep", "-m", "fe,"] => USAGE, ["--methods", "'fe,'"];
    sweep_method_typo: ["sweep", "-m", "rk5"] => USAGE, ["-m", "'rk5'", "rk4"];
    sweep_unknown_method_after_tableau: ["sweep", "-m", "tableau:@/t_ok.toml,xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    tableau_empty_path: ["sweep", "-m", "tableau:"] => USAGE, ["-m", "tableau:"];
    tableau_missing_file: ["sweep", "-m", "tableau:@/missing.toml"] => USAGE, ["missing.toml"];
    tableau_is_directory: ["sweep", "-m", "tableau:@/t_dir.toml"] => USAGE, ["t_dir.toml"];
    sweep_beta_without_newmark: ["sweep", "--beta", "nan"] => USAGE, ["--beta", "'nan'"];
    sweep_gamma_without_newmark: ["sweep", "--gamma", "0.5"] => USAGE, ["--gamma", "'0.5'"];
    sweep_rk4_with_beta: ["sweep", "-m", "rk4", "--beta", "0.25"] => USAGE, ["--beta", "'0.25'"];
    newmark_beta_negative: ["sweep", "-m", "newmark", "--beta", "-1"] => USAGE, ["--beta", "'-1'"] not [UNEXPECTED];
    newmark_gamma_negative: ["sweep", "-m", "newmark", "--gamma", "-0.5"] => USAGE, ["--gamma", "'-0.5'"] not [UNEXPECTED];
    newmark_beta_nan: ["sweep", "-m", "newmark", "--beta", "nan"] => USAGE, ["--beta", "'nan'"];
    newmark_beta_inf: ["sweep", "-m", "newmark", "--beta", "inf"] => USAGE, ["--beta", "'inf'"];
    newmark_beta_word: ["sweep", "-m", "newmark", "--beta", "abc"] => USAGE, ["--beta", "'abc'"];
    newmark_beta_huge: ["sweep", "-m", "newmark", "--beta", "1e308"] => RUN_OR_BUDGET, [];
    newmark_gamma_huge: ["sweep", "-m", "newmark", "--gamma", "1e308"] => RUN_OR_BUDGET, [];
    limits_newmark_beta_huge: ["limits", "-m", "newmark", "--beta", "1e308"] => RUN_OR_BUDGET, [];
    table_beta_without_newmark: ["table", "--beta", "nan"] => USAGE, ["--beta", "'nan'"];

    // -------------------------------------------------------------- -e and its parameters ---
    unknown_equation: ["sweep", "-e", "nope"] => USAGE, ["-e", "'nope'"];
    empty_equation: ["sweep", "-e", ""] => USAGE, ["-e", "''"];
    equation_typo: ["sweep", "-e", "sprnig"] => USAGE, ["-e", "'sprnig'", "spring"];
    spring_takes_no_lambda: ["sweep", "--lambda", "-1"] => USAGE, ["--lambda", "'-1'"] not [UNEXPECTED];
    scalar_lambda_word: ["sweep", "-e", "scalar", "--lambda", "abc"] => USAGE, ["--lambda", "'abc'"];
    scalar_lambda_empty: ["sweep", "-e", "scalar", "--lambda", ""] => USAGE, ["--lambda", "''"];
    scalar_lambda_nan: ["sweep", "-e", "scalar", "--lambda", "nan"] => USAGE, ["--lambda", "'nan'"];
    scalar_lambda_inf: ["sweep", "-e", "scalar", "--lambda", "inf"] => USAGE, ["--lambda", "'inf'"];
    scalar_lambda_two_imaginary: ["sweep", "-e", "scalar", "--lambda", "1+i+i"] => USAGE, ["--lambda", "'1+i+i'"];
    scalar_lambda_subnormal: ["sweep", "-e", "scalar", "--lambda", "-1e-320"] => RUN_OR_BUDGET, [];
    scalar_lambda_zero: ["sweep", "-e", "scalar", "--lambda", "0"] => RUN_OR_BUDGET, [];
    scalar_lambda_huge: ["sweep", "-e", "scalar", "--lambda", "1e308"] => RUN_OR_BUDGET, [];
    scalar_lambda_huge_imaginary: ["sweep", "-e", "scalar", "--lambda", "1e308i"] => RUN_OR_BUDGET, [];
    limits_scalar_lambda_subnormal: ["limits", "-e", "scalar", "--lambda", "-1e-320"] => RUN_OR_BUDGET, [];
    scalar_takes_no_k: ["sweep", "-e", "scalar", "--k", "1"] => USAGE, ["--k", "'1'"];
    scalar_takes_no_v0: ["sweep", "-e", "scalar", "--v0", "1"] => USAGE, ["--v0", "'1'"];
    spring_takes_no_d: ["sweep", "-e", "spring", "--d", "1"] => USAGE, ["--d", "'1'"];
    spring_takes_no_g: ["sweep", "-e", "spring", "--g", "1"] => USAGE, ["--g", "'1'"];
    spring_takes_no_c: ["sweep", "-e", "spring", "--c", "1"] => USAGE, ["--c", "'1'"];
    spring_takes_no_jacobian: ["sweep", "-e", "spring", "--jacobian", "[[1]]"] => USAGE, ["--jacobian", "'[[1]]'"];
    spring_takes_no_stiffness: ["sweep", "-e", "spring", "--stiffness", "[[1]]"] => USAGE, ["--stiffness", "'[[1]]'"];
    spring_takes_no_rayleigh: ["sweep", "-e", "spring", "--rayleigh", "1,1"] => USAGE, ["--rayleigh", "'1,1'"];
    damping_takes_no_k: ["sweep", "-e", "damping", "--k", "1"] => USAGE, ["--k", "'1'"];
    constant_takes_no_k: ["sweep", "-e", "constant", "--k", "1"] => USAGE, ["--k", "'1'"];
    drag_takes_no_d: ["sweep", "-e", "drag", "--d", "1"] => USAGE, ["--d", "'1'"];
    spring_k_zero: ["sweep", "--k", "0"] => USAGE, ["--k", "'0'"];
    spring_k_negative: ["sweep", "--k", "-1"] => USAGE, ["--k", "'-1'"] not [UNEXPECTED];
    spring_k_nan: ["sweep", "--k", "nan"] => USAGE, ["--k", "'nan'"];
    spring_k_inf: ["sweep", "--k", "inf"] => USAGE, ["--k", "'inf'"];
    spring_k_word: ["sweep", "--k", "abc"] => USAGE, ["--k", "'abc'"];
    spring_k_empty: ["sweep", "--k", ""] => USAGE, ["--k", "''"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    spring_k_tiny: ["sweep", "--k", "1e-300"] => RUN_OR_BUDGET, [];
    spring_k_huge: ["sweep", "--k", "1e300"] => RUN_OR_BUDGET, [];
    limits_spring_k_tiny: ["limits", "--k", "1e-300"] => RUN_OR_BUDGET, [];
    order_spring_k_huge: ["order", "--k", "1e300"] => RUN_OR_BUDGET, [];
    damping_d_huge: ["sweep", "-e", "damping", "--d", "1e300"] => RUN_OR_BUDGET, [];
    limits_damping_d_huge: ["limits", "-e", "damping", "--d", "1e300"] => RUN_OR_BUDGET, [];
    damping_d_negative: ["sweep", "-e", "damping", "--d", "-1"] => USAGE, ["--d", "'-1'"] not [UNEXPECTED];
    damping_d_nan: ["sweep", "-e", "damping", "--d", "nan"] => USAGE, ["--d", "'nan'"];
    oscillator_d_negative: ["sweep", "-e", "oscillator", "--d", "-1"] => USAGE, ["--d", "'-1'"];
    oscillator_extreme: ["sweep", "-e", "oscillator", "--k", "1e300", "--d", "1e-300"] => RUN_OR_BUDGET, [];
    drag_c_zero: ["sweep", "-e", "drag", "--c", "0"] => USAGE, ["--c", "'0'"];
    drag_c_negative: ["sweep", "-e", "drag", "--c", "-1"] => USAGE, ["--c", "'-1'"];
    drag_c_huge: ["sweep", "-e", "drag", "--c", "1e300"] => RUN_OR_BUDGET, [];
    constant_g_huge: ["sweep", "-e", "constant", "--g", "1e300"] => RUN_OR_BUDGET, [];
    constant_g_nan: ["sweep", "-e", "constant", "--g", "nan"] => USAGE, ["--g", "'nan'"];
    constant_g_negative_inf: ["sweep", "-e", "constant", "--g", "-inf"] => USAGE, ["--g", "'-inf'"];
    spring_x0_nan: ["sweep", "--x0", "nan"] => USAGE, ["--x0", "'nan'"];
    spring_x0_inf: ["sweep", "--x0", "inf"] => USAGE, ["--x0", "'inf'"];
    spring_x0_word: ["sweep", "--x0", "abc"] => USAGE, ["--x0", "'abc'"];
    spring_x0_empty: ["sweep", "--x0", ""] => USAGE, ["--x0", "''"];
    spring_x0_vector: ["sweep", "--x0", "[1,2]"] => USAGE, ["--x0", "'[1,2]'"];
    spring_v0_nan: ["sweep", "--v0", "nan"] => USAGE, ["--v0", "'nan'"];
    spring_x0_huge: ["sweep", "--x0", "1e151"] => OK, [];
    spring_v0_huge: ["sweep", "--v0", "1e200"] => OK, [];

    // -------------------------------------------------------------------- grid and time ---
    sweep_dt_empty: ["sweep", "--dt", ""] => USAGE, ["--dt", "''"];
    sweep_dt_word: ["sweep", "--dt", "abc"] => USAGE, ["--dt", "'abc'"];
    sweep_dt_no_max: ["sweep", "--dt", "1:"] => USAGE, ["--dt", "'1:'"];
    sweep_dt_zero_min: ["sweep", "--dt", "0:1"] => USAGE, ["--dt", "'0:1'"];
    sweep_dt_negative_min: ["sweep", "--dt", "-1:1"] => USAGE, ["--dt", "'-1:1'"] not [UNEXPECTED];
    sweep_dt_reversed: ["sweep", "--dt", "2:1"] => USAGE, ["--dt", "'2:1'"];
    sweep_dt_nan: ["sweep", "--dt", "nan:1"] => USAGE, ["--dt", "'nan:1'"];
    sweep_dt_inf: ["sweep", "--dt", "1:inf"] => USAGE, ["--dt", "'1:inf'"];
    sweep_dt_three_parts: ["sweep", "--dt", "1:2:3"] => USAGE, ["--dt", "'1:2:3'"];
    sweep_dt_negative: ["sweep", "--dt", "-0.1"] => USAGE, ["--dt", "'-0.1'"] not [UNEXPECTED];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_dt_astronomical: ["sweep", "--dt", "1e-300:1e-299"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_dt_single_astronomical: ["sweep", "--dt", "1e-300"] => BUDGET, [];
    sweep_dt_1e9_steps: ["sweep", "--dt", "1e-9"] => BUDGET, [];
    sweep_dt_huge: ["sweep", "--dt", "1e300"] => RUN_OR_BUDGET, [];
    sweep_t_end_negative: ["sweep", "--t-end", "-1"] => USAGE, ["--t-end", "'-1'"] not [UNEXPECTED];
    sweep_t_end_zero: ["sweep", "--t-end", "0"] => USAGE, ["--t-end", "'0'"];
    sweep_t_end_nan: ["sweep", "--t-end", "nan"] => USAGE, ["--t-end", "'nan'"];
    sweep_t_end_inf: ["sweep", "--t-end", "inf"] => USAGE, ["--t-end", "'inf'"];
    sweep_t_end_word: ["sweep", "--t-end", "abc"] => USAGE, ["--t-end", "'abc'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_t_end_astronomical: ["sweep", "--t-end", "1e300"] => BUDGET, [];
    sweep_t_end_1e12: ["sweep", "--t-end", "1e12"] => BUDGET, [];
    sweep_periods_negative: ["sweep", "--periods", "-1"] => USAGE, ["--periods", "'-1'"] not [UNEXPECTED];
    sweep_periods_zero: ["sweep", "--periods", "0"] => USAGE, ["--periods", "'0'"];
    sweep_periods_nan: ["sweep", "--periods", "nan"] => USAGE, ["--periods", "'nan'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_periods_astronomical: ["sweep", "--periods", "1e300"] => BUDGET, [];
    sweep_periods_1e9: ["sweep", "--periods", "1e9"] => BUDGET, [];
    damping_periods: ["sweep", "-e", "damping", "--periods", "5"] => USAGE, ["--periods", "'5'"];
    t_end_with_periods: ["sweep", "--t-end", "5", "--periods", "5"] => USAGE, ["--t-end", "--periods"];

    // ------------------------------------------------------------------------- output ---
    sweep_output_missing_dir: ["sweep", "-o", "/nonexistent/dir/x.csv"] => USAGE, ["/nonexistent/dir/x.csv"];
    sweep_output_is_dir: ["sweep", "-o", "@/emptydir"] => USAGE, ["emptydir"];
    sweep_output_empty: ["sweep", "-o", ""] => USAGE, ["--output"];
    limits_output_missing_dir: ["limits", "-m", "fe", "-e", "damping", "-o", "/nonexistent/x.json"] => USAGE, ["/nonexistent/x.json"];
    order_output_missing_dir: ["order", "-m", "fe", "-o", "/nonexistent/x.csv"] => USAGE, ["/nonexistent/x.csv"];
    table_output_missing_dir: ["table", "-m", "fe", "-o", "/nonexistent/x.md"] => USAGE, ["/nonexistent/x.md"];
    check_output_missing_dir: ["check", "-o", "/nonexistent/x.txt", "@/c_ok.toml"] => USAGE, ["/nonexistent/x.txt"];
    advise_output_missing_dir: ["advise", "-o", "/nonexistent/x.txt"] => USAGE, ["/nonexistent/x.txt"];
    check_output_is_dir: ["check", "-o", "@/emptydir", "@/c_ok.toml"] => USAGE, ["emptydir"];
    sweep_stdout_closed: ["sh", r#"exec "$0" sweep >&-"#] => USAGE, ["output"];
    equations_stdout_closed: ["sh", r#"exec "$0" equations >&-"#] => USAGE, ["output"];
    sweep_stdout_full: ["sh", r#"exec "$0" sweep > /dev/full"#] => USAGE, ["output"];
    methods_stdout_full: ["sh", r#"exec "$0" methods > /dev/full"#] => USAGE, ["output"];
    check_stdout_full: ["sh", r#"exec "$0" check @/c_ok.toml > /dev/full"#] => USAGE, ["output"];
    check_failed_stdout_full: ["sh", r#"exec "$0" check @/c_miss.toml > /dev/full"#] => USAGE, ["output"];
    sweep_broken_pipe: ["sh", r#"set -e; exec 3>&1; s=$( { "$0" sweep -m all --points 200 2>&3; echo $? >&4; } 4>&1 | head -c 10 >/dev/null); exit $s"#] => QUIET, [];
    methods_broken_pipe: ["sh", r#"s=$( { "$0" methods; echo $? >&4; } 4>&1 | head -c 1 >/dev/null); exit $s"#] => QUIET, [];

    // ------------------------------------------------------------------------- limits ---
    limits_dt_zero: ["limits", "--dt", "0"] => USAGE, ["--dt", "'0'"];
    limits_dt_negative: ["limits", "--dt", "-1"] => USAGE, ["--dt", "'-1'"] not [UNEXPECTED];
    limits_dt_nan: ["limits", "--dt", "nan"] => USAGE, ["--dt", "'nan'"];
    limits_dt_word: ["limits", "--dt", "abc"] => USAGE, ["--dt", "'abc'"];
    limits_damping_tol_zero: ["limits", "--damping-tol", "0"] => USAGE, ["--damping-tol", "'0'"];
    limits_damping_tol_one: ["limits", "--damping-tol", "1"] => USAGE, ["--damping-tol", "'1'"];
    limits_damping_tol_negative: ["limits", "--damping-tol", "-1"] => USAGE, ["--damping-tol", "'-1'"] not [UNEXPECTED];
    limits_damping_tol_nan: ["limits", "--damping-tol", "nan"] => USAGE, ["--damping-tol", "'nan'"];
    limits_dt_unused_on_damping: ["limits", "-e", "damping", "--dt", "0.5"] => USAGE, ["--dt", "'0.5'"];
    limits_damping_tol_unused_on_damping: ["limits", "-e", "damping", "--damping-tol", "0.1"] => USAGE, ["--damping-tol", "'0.1'"];
    limits_implicit_1000_stages: ["limits", "-m", "tableau:@/t_implicit1000.toml", "-e", "damping"] => RUN_OR_BUDGET, [];
    limits_explicit_1000_stages: ["limits", "-m", "tableau:@/t_explicit1000.toml", "-e", "damping"] => RUN_OR_BUDGET, [];
    limits_system_extreme_spread: ["limits", "-e", "system", "--stiffness", "[[1e300,0],[0,1e-300]]"] => RUN_OR_BUDGET, [];

    // ---------------------------------------------------------------- tableau files ---
    tableau_not_square: ["limits", "-m", "tableau:@/t_nonsquare.toml", "-e", "damping"] => USAGE, ["t_nonsquare.toml", "a[1]"];
    tableau_too_few_rows: ["limits", "-m", "tableau:@/t_rows.toml", "-e", "damping"] => USAGE, ["t_rows.toml"];
    tableau_b_length: ["limits", "-m", "tableau:@/t_blen.toml", "-e", "damping"] => USAGE, ["t_blen.toml"];
    tableau_c_length: ["limits", "-m", "tableau:@/t_clen.toml", "-e", "damping"] => USAGE, ["t_clen.toml"];
    tableau_string_entry: ["limits", "-m", "tableau:@/t_string.toml", "-e", "damping"] => USAGE, ["t_string.toml", "a[0][1]", "'x'", "\"1/6\""];
    tableau_nan_entry: ["limits", "-m", "tableau:@/t_nan.toml", "-e", "damping"] => USAGE, ["t_nan.toml", "a[1][0]"];
    tableau_inf_weight: ["limits", "-m", "tableau:@/t_inf.toml", "-e", "damping"] => USAGE, ["t_inf.toml", "b[0]"];
    tableau_negative_inf_node: ["limits", "-m", "tableau:@/t_cinf.toml", "-e", "damping"] => USAGE, ["t_cinf.toml", "c[1]"];
    tableau_zero_stages: ["limits", "-m", "tableau:@/t_zero.toml", "-e", "damping"] => USAGE, ["t_zero.toml"];
    tableau_missing_a: ["limits", "-m", "tableau:@/t_noa.toml", "-e", "damping"] => USAGE, ["t_noa.toml", "`a`"];
    tableau_missing_b: ["limits", "-m", "tableau:@/t_nob.toml", "-e", "damping"] => USAGE, ["t_nob.toml", "`b`"];
    tableau_unknown_field: ["limits", "-m", "tableau:@/t_unknown.toml", "-e", "damping"] => USAGE, ["t_unknown.toml", "line 4", "`d`"];
    tableau_negative_order: ["limits", "-m", "tableau:@/t_order_neg.toml", "-e", "damping"] => USAGE, ["t_order_neg.toml", "line 1", "order"];
    tableau_string_order: ["limits", "-m", "tableau:@/t_order_str.toml", "-e", "damping"] => USAGE, ["t_order_str.toml", "line 1", "order"];
    tableau_integer_name: ["limits", "-m", "tableau:@/t_name_int.toml", "-e", "damping"] => USAGE, ["t_name_int.toml", "line 1", "name"];
    tableau_syntax_error: ["limits", "-m", "tableau:@/t_syntax.toml", "-e", "damping"] => USAGE, ["t_syntax.toml", "line 2"];
    tableau_flat_a: ["limits", "-m", "tableau:@/t_flat.toml", "-e", "damping"] => USAGE, ["t_flat.toml", "line 1"];
    tableau_scalar_b: ["limits", "-m", "tableau:@/t_scalar_b.toml", "-e", "damping"] => USAGE, ["t_scalar_b.toml", "line 2"];
    tableau_binary_file: ["limits", "-m", "tableau:@/binary.toml", "-e", "damping"] => USAGE, ["binary.toml"];
    tableau_empty_file: ["limits", "-m", "tableau:@/empty.toml", "-e", "damping"] => USAGE, ["empty.toml"];
    tableau_huge_stage_count: ["limits", "-m", "tableau:@/t_longb.toml", "-e", "damping"] => USAGE, ["t_longb.toml"];
    tableau_deep_nesting: ["limits", "-m", "tableau:@/t_deep.toml", "-e", "damping"] => USAGE, ["t_deep.toml"];
    tableau_rows_do_not_sum_to_c: ["limits", "-m", "tableau:@/t_rowsum.toml", "-e", "damping"] => OK, ["warning", "t_rowsum.toml", "c[1]"];
    tableau_huge_entry: ["sweep", "-m", "tableau:@/t_huge_entry.toml", "-e", "damping"] => RUN_OR_BUDGET, [];
    tableau_json_syntax: ["limits", "-m", "tableau:@/t_syntax.json", "-e", "damping"] => USAGE, ["t_syntax.json", "line 2"];
    tableau_json_string_entry: ["limits", "-m", "tableau:@/t_str.json", "-e", "damping"] => USAGE, ["t_str.json", "c[1]", "'one'"];
    tableau_json_fraction_entry: ["limits", "-m", "tableau:@/t_frac.json", "-e", "damping"] => OK, [];
    tableau_json_out_of_range: ["limits", "-m", "tableau:@/t_big.json", "-e", "damping"] => USAGE, ["t_big.json"];
    tableau_json_array: ["limits", "-m", "tableau:@/t_array.json", "-e", "damping"] => USAGE, ["t_array.json"];
    tableau_json_in_toml_file: ["limits", "-m", "tableau:@/t_json_as.toml", "-e", "damping"] => USAGE, ["t_json_as.toml", "line 1"];
    table_tableau_nan: ["table", "-m", "tableau:@/t_nan.toml"] => USAGE, ["t_nan.toml", "a[1][0]"];
    order_tableau_b_length: ["order", "-m", "tableau:@/t_blen.toml"] => USAGE, ["t_blen.toml"];
    plot_tableau_not_square: ["plot", "region", "-m", "tableau:@/t_nonsquare.toml", "-o", "@/r.png"] => USAGE, ["t_nonsquare.toml", "a[1]"];
    advise_tableau_zero_stages: ["advise", "-m", "tableau:@/t_zero.toml"] => USAGE, ["t_zero.toml"];

    // ------------------------------------------------------- inline matrices, -e linear ---
    linear_missing_jacobian: ["limits", "-e", "linear"] => USAGE, ["--jacobian"];
    system_missing_stiffness: ["limits", "-e", "system"] => USAGE, ["--stiffness"];
    inline_ragged: ["limits", "-e", "linear", "--jacobian", "[[1,2],[3]]"] => USAGE, ["--jacobian", "'[[1,2],[3]]'"];
    inline_word: ["limits", "-e", "linear", "--jacobian", "[[1,a]]"] => USAGE, ["--jacobian", "'a'"];
    inline_nan: ["limits", "-e", "linear", "--jacobian", "[[nan]]"] => USAGE, ["--jacobian", "'nan'"];
    inline_inf: ["limits", "-e", "linear", "--jacobian", "[[inf]]"] => USAGE, ["--jacobian", "'inf'"];
    inline_overflow: ["limits", "-e", "linear", "--jacobian", "[[1e400]]"] => USAGE, ["--jacobian", "'1e400'"];
    inline_not_square: ["limits", "-e", "linear", "--jacobian", "[[1,2]]"] => USAGE, ["--jacobian", "'[[1,2]]'"];
    inline_empty_list: ["limits", "-e", "linear", "--jacobian", "[]"] => USAGE, ["--jacobian", "'[]'"];
    inline_empty_row: ["limits", "-e", "linear", "--jacobian", "[[]]"] => USAGE, ["--jacobian", "'[[]]'"];
    inline_unclosed: ["limits", "-e", "linear", "--jacobian", "[[1]"] => USAGE, ["--jacobian", "'[[1]'"];
    inline_trailing_bracket: ["limits", "-e", "linear", "--jacobian", "[[1]]]"] => USAGE, ["--jacobian", "'[[1]]]'"];
    inline_bare_number: ["limits", "-e", "linear", "--jacobian", "2"] => USAGE, ["--jacobian", "'2'"];
    inline_three_deep: ["limits", "-e", "linear", "--jacobian", "[[[1]]]"] => USAGE, ["--jacobian", "'[[[1]]]'"];
    inline_flat_list: ["limits", "-e", "linear", "--jacobian", "[1,2]"] => USAGE, ["--jacobian", "'[1,2]'"];
    inline_empty_value: ["limits", "-e", "linear", "--jacobian", ""] => USAGE, ["--jacobian", "''"];
    inline_huge_entries: ["limits", "-e", "linear", "--jacobian", "[[1e308,1e308],[1e308,1e308]]"] => USAGE, ["--jacobian", "1e150"];
    linear_x0_wrong_size: ["limits", "-e", "linear", "--jacobian", "[[0,1],[-1,0]]", "--x0", "[1,2,3]"] => USAGE, ["--x0", "'[1,2,3]'"];
    linear_takes_no_k: ["limits", "-e", "linear", "--jacobian", "[[0,1],[-1,0]]", "--k", "1"] => USAGE, ["--k", "'1'"];
    linear_partitioned_method: ["sweep", "-e", "linear", "--jacobian", "[[-1,100],[0,-1]]", "-m", "symplectic-euler"] => USAGE, ["symplectic-euler"];
    linear_csv_ragged: ["limits", "-e", "linear", "--jacobian", "@/k_ragged.csv"] => USAGE, ["--jacobian", "k_ragged.csv", "line 2"];
    linear_mtx_too_few: ["limits", "-e", "linear", "--jacobian", "@/m_few.mtx"] => USAGE, ["--jacobian", "m_few.mtx"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_linear_t_end_astronomical: ["sweep", "-e", "linear", "--jacobian", "[[0,1],[-1,0]]", "--t-end", "1e300"] => BUDGET, [];

    // --------------------------------------------------------- -e system: M, K, D, x0 ---
    system_stiffness_not_symmetric: ["limits", "-e", "system", "--stiffness", "[[2,1],[-1,2]]"] => USAGE, ["--stiffness", "'[[2,1],[-1,2]]'"];
    system_stiffness_negative: ["limits", "-e", "system", "--stiffness", "[[-1]]"] => USAGE, ["--stiffness", "'[[-1]]'"];
    system_stiffness_not_square: ["limits", "-e", "system", "--stiffness", "[[1,2]]"] => USAGE, ["--stiffness", "'[[1,2]]'"];
    system_mass_zero: ["limits", "-e", "system", "--stiffness", "[[1]]", "--mass", "[[0]]"] => USAGE, ["--mass", "'[[0]]'"];
    system_mass_negative: ["limits", "-e", "system", "--stiffness", "[[1]]", "--mass", "[[-1]]"] => USAGE, ["--mass", "'[[-1]]'"];
    system_mass_indefinite: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--mass", "[[1,2],[2,1]]"] => USAGE, ["--mass", "'[[1,2],[2,1]]'"];
    system_mass_wrong_size: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--mass", "[[1,0,0],[0,1,0],[0,0,1]]"] => USAGE, ["--mass", "'[[1,0,0],[0,1,0],[0,0,1]]'"];
    system_damping_wrong_size: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--damping", "[[1]]"] => USAGE, ["--damping", "'[[1]]'"];
    system_x0_wrong_size: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--x0", "[1,2,3]"] => USAGE, ["--x0", "'[1,2,3]'"];
    system_x0_matrix: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--x0", "[[1,2],[3,4]]"] => USAGE, ["--x0", "'[[1,2],[3,4]]'"];
    system_v0_nan: ["limits", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--v0", "[nan,1]"] => USAGE, ["--v0", "'nan'"];
    system_rayleigh_one_number: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "1"] => USAGE, ["--rayleigh", "'1'"];
    system_rayleigh_three_numbers: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "1,2,3"] => USAGE, ["--rayleigh", "'1,2,3'"];
    system_rayleigh_words: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "a,b"] => USAGE, ["--rayleigh", "'a,b'"];
    system_rayleigh_nan: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "nan,1"] => USAGE, ["--rayleigh", "'nan,1'"];
    system_rayleigh_negative: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "-1,0"] => USAGE, ["--rayleigh", "'-1,0'"] not [UNEXPECTED];
    system_rayleigh_and_damping: ["limits", "-e", "system", "--stiffness", "[[1]]", "--rayleigh", "1,1", "--damping", "[[1]]"] => USAGE, ["--rayleigh", "--damping"];
    system_takes_no_k: ["limits", "-e", "system", "--stiffness", "[[1]]", "--k", "1"] => USAGE, ["--k", "'1'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_system_astronomical_dt: ["sweep", "-e", "system", "--stiffness", "[[2,-1],[-1,2]]", "--dt", "1e-300:1e-299"] => BUDGET, [];

    // ------------------------------------------------------------------------ CSV files ---
    csv_empty: ["limits", "-e", "system", "--stiffness", "@/empty.csv"] => USAGE, ["--stiffness", "empty.csv"];
    csv_ragged: ["limits", "-e", "system", "--stiffness", "@/k_ragged.csv"] => USAGE, ["--stiffness", "k_ragged.csv", "line 2"];
    csv_word: ["limits", "-e", "system", "--stiffness", "@/k_word.csv"] => USAGE, ["--stiffness", "k_word.csv", "line 1", "'x'"];
    csv_nan: ["limits", "-e", "system", "--stiffness", "@/k_nan.csv"] => USAGE, ["--stiffness", "k_nan.csv", "line 1", "'nan'"];
    csv_inf: ["limits", "-e", "system", "--stiffness", "@/k_inf.csv"] => USAGE, ["--stiffness", "k_inf.csv", "line 1", "'inf'"];
    csv_semicolons: ["limits", "-e", "system", "--stiffness", "@/k_semicolon.csv"] => USAGE, ["--stiffness", "k_semicolon.csv", "line 1"];
    csv_header_row: ["limits", "-e", "system", "--stiffness", "@/k_header.csv"] => USAGE, ["--stiffness", "k_header.csv", "line 1"];
    csv_trailing_comma: ["limits", "-e", "system", "--stiffness", "@/k_trailing.csv"] => USAGE, ["--stiffness", "k_trailing.csv", "line 1"];
    csv_not_square: ["limits", "-e", "system", "--stiffness", "@/k_nonsquare.csv"] => USAGE, ["--stiffness", "k_nonsquare.csv"];
    csv_comments_only: ["limits", "-e", "system", "--stiffness", "@/k_comments.csv"] => USAGE, ["--stiffness", "k_comments.csv"];
    csv_not_symmetric: ["limits", "-e", "system", "--stiffness", "@/k_nonsym.csv"] => USAGE, ["--stiffness", "k_nonsym.csv"];
    csv_negative_definite: ["limits", "-e", "system", "--stiffness", "@/k_negdef.csv"] => USAGE, ["--stiffness", "k_negdef.csv"];
    csv_overflow: ["limits", "-e", "system", "--stiffness", "@/k_overflow.csv"] => USAGE, ["--stiffness", "k_overflow.csv", "'1e400'"];
    csv_binary: ["limits", "-e", "system", "--stiffness", "@/binary.csv"] => USAGE, ["--stiffness", "binary.csv"];
    csv_missing: ["limits", "-e", "system", "--stiffness", "@/missing.csv"] => USAGE, ["--stiffness", "missing.csv"];
    matrix_is_directory: ["limits", "-e", "system", "--stiffness", "@/emptydir"] => USAGE, ["--stiffness", "emptydir"];
    matrix_unknown_extension: ["limits", "-e", "system", "--stiffness", "@/k_ok.txt"] => USAGE, ["--stiffness", "k_ok.txt"];
    vector_csv_wrong_size: ["limits", "-e", "system", "--stiffness", "@/k_ok.csv", "--x0", "@/x_three.csv"] => USAGE, ["--x0", "x_three.csv"];
    vector_csv_matrix: ["limits", "-e", "system", "--stiffness", "@/k_ok.csv", "--x0", "@/x_matrix.csv"] => USAGE, ["--x0", "x_matrix.csv"];
    vector_csv_missing: ["limits", "-e", "system", "--stiffness", "@/k_ok.csv", "--x0", "@/missing.csv"] => USAGE, ["--x0", "missing.csv"];

    // --------------------------------------------------------------- Matrix Market files ---
    mtx_empty: ["limits", "-e", "system", "--stiffness", "@/empty.mtx"] => USAGE, ["--stiffness", "empty.mtx", "line 1"];
    mtx_unknown_format: ["limits", "-e", "system", "--stiffness", "@/m_banner.mtx"] => USAGE, ["--stiffness", "m_banner.mtx", "line 1", "'foo'"];
    mtx_no_banner: ["limits", "-e", "system", "--stiffness", "@/m_nobanner.mtx"] => USAGE, ["--stiffness", "m_nobanner.mtx", "line 1"];
    mtx_vector_object: ["limits", "-e", "system", "--stiffness", "@/m_vector.mtx"] => USAGE, ["m_vector.mtx", "line 1", "'vector'"];
    mtx_complex: ["limits", "-e", "system", "--stiffness", "@/m_complex.mtx"] => USAGE, ["m_complex.mtx", "line 1"];
    mtx_pattern: ["limits", "-e", "system", "--stiffness", "@/m_pattern.mtx"] => USAGE, ["m_pattern.mtx", "line 1"];
    mtx_hermitian: ["limits", "-e", "system", "--stiffness", "@/m_hermitian.mtx"] => USAGE, ["m_hermitian.mtx", "line 1"];
    mtx_no_size_line: ["limits", "-e", "system", "--stiffness", "@/m_nosize.mtx"] => USAGE, ["m_nosize.mtx", "line 2"];
    mtx_bad_size_line: ["limits", "-e", "system", "--stiffness", "@/m_badsize.mtx"] => USAGE, ["m_badsize.mtx", "line 2", "'two'"];
    mtx_zero_size: ["limits", "-e", "system", "--stiffness", "@/m_zerosize.mtx"] => USAGE, ["m_zerosize.mtx", "line 2"];
    mtx_entry_out_of_range: ["limits", "-e", "system", "--stiffness", "@/m_range.mtx"] => USAGE, ["--stiffness", "m_range.mtx", "line 3"];
    mtx_index_zero: ["limits", "-e", "system", "--stiffness", "@/m_index0.mtx"] => USAGE, ["m_index0.mtx", "line 3"];
    mtx_negative_index: ["limits", "-e", "system", "--stiffness", "@/m_negidx.mtx"] => USAGE, ["m_negidx.mtx", "line 3", "'-1'"];
    mtx_too_few_entries: ["limits", "-e", "system", "--stiffness", "@/m_few.mtx"] => USAGE, ["m_few.mtx"];
    mtx_too_many_entries: ["limits", "-e", "system", "--stiffness", "@/m_many.mtx"] => USAGE, ["m_many.mtx", "line 4"];
    mtx_word_value: ["limits", "-e", "system", "--stiffness", "@/m_word.mtx"] => USAGE, ["m_word.mtx", "line 3", "'x'"];
    mtx_nan_value: ["limits", "-e", "system", "--stiffness", "@/m_nan.mtx"] => USAGE, ["m_nan.mtx", "line 3", "'nan'"];
    mtx_huge_dimensions: ["limits", "-e", "system", "--stiffness", "@/m_huge.mtx"] => USAGE, ["m_huge.mtx", "line 2"];
    mtx_huge_entry_count: ["limits", "-e", "system", "--stiffness", "@/m_hugenz.mtx"] => USAGE, ["m_hugenz.mtx", "line 2"];
    mtx_huge_array: ["limits", "-e", "system", "--stiffness", "@/m_hugearray.mtx"] => USAGE, ["m_hugearray.mtx", "line 2"];
    mtx_symmetric_not_square: ["limits", "-e", "system", "--stiffness", "@/m_symrect.mtx"] => USAGE, ["m_symrect.mtx", "line 2"];
    mtx_skew_diagonal: ["limits", "-e", "system", "--stiffness", "@/m_skewdiag.mtx"] => USAGE, ["m_skewdiag.mtx", "line 3"];
    mtx_symmetric_upper_entry: ["limits", "-e", "system", "--stiffness", "@/m_upper.mtx"] => USAGE, ["m_upper.mtx", "line 3"];
    mtx_array_too_few: ["limits", "-e", "system", "--stiffness", "@/m_array_few.mtx"] => USAGE, ["m_array_few.mtx"];
    mtx_integer_field_fraction: ["limits", "-e", "system", "--stiffness", "@/m_int_float.mtx"] => USAGE, ["m_int_float.mtx", "line 3", "'1.5'"];
    mtx_overflow_value: ["limits", "-e", "system", "--stiffness", "@/m_overflow.mtx"] => USAGE, ["m_overflow.mtx", "line 3", "'1e400'"];
    mtx_not_symmetric: ["limits", "-e", "system", "--stiffness", "@/m_nonsym.mtx"] => USAGE, ["--stiffness", "m_nonsym.mtx"];
    mtx_indefinite_mass: ["limits", "-e", "system", "--stiffness", "@/m_ok.mtx", "--mass", "@/m_indef.mtx"] => USAGE, ["--mass", "m_indef.mtx"];
    mtx_extra_field: ["limits", "-e", "system", "--stiffness", "@/m_extra.mtx"] => USAGE, ["m_extra.mtx", "line 3"];
    mtx_size_extra_field: ["limits", "-e", "system", "--stiffness", "@/m_sizeextra.mtx"] => USAGE, ["m_sizeextra.mtx", "line 2"];
    mtx_fractional_index: ["limits", "-e", "system", "--stiffness", "@/m_frac_index.mtx"] => USAGE, ["m_frac_index.mtx", "line 3", "'1.5'"];
    mtx_binary: ["limits", "-e", "system", "--stiffness", "@/binary.mtx"] => USAGE, ["--stiffness", "binary.mtx"];
    mtx_missing: ["limits", "-e", "system", "--stiffness", "@/missing.mtx"] => USAGE, ["--stiffness", "missing.mtx"];
    vector_mtx_wrong_size: ["limits", "-e", "system", "--stiffness", "@/m_ok.mtx", "--x0", "@/x_3000.mtx"] => USAGE, ["--x0", "x_3000.mtx"];

    // -------------------------------------------------------------------------- order ---
    order_points_zero: ["order", "--points", "0"] => USAGE, ["--points", "'0'"];
    order_points_one: ["order", "--points", "1"] => USAGE, ["--points", "'1'"];
    order_points_1e9: ["order", "--points", "1e9"] => REFUSED, ["--points", "'1e9'"];
    order_points_u64_max: ["order", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    order_t_end_negative: ["order", "--t-end", "-1"] => USAGE, ["--t-end", "'-1'"] not [UNEXPECTED];
    order_t_end_zero: ["order", "--t-end", "0"] => USAGE, ["--t-end", "'0'"];
    order_t_end_nan: ["order", "--t-end", "nan"] => USAGE, ["--t-end", "'nan'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    order_t_end_astronomical: ["order", "--t-end", "1e300"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    order_dt_astronomical: ["order", "--dt", "1e-300:1e-299"] => BUDGET, [];
    order_dt_1e9_steps: ["order", "--dt", "1e-9:1e-8"] => BUDGET, [];
    order_dt_word: ["order", "--dt", "abc"] => USAGE, ["--dt", "'abc'"];
    order_dt_reversed: ["order", "--dt", "2:1"] => USAGE, ["--dt", "'2:1'"];
    order_takes_no_periods: ["order", "--periods", "5"] => USAGE, ["--periods"];
    order_beta_without_newmark: ["order", "--beta", "0.3"] => USAGE, ["--beta", "'0.3'"];
    order_constant_g_huge: ["order", "-e", "constant", "--g", "1e300"] => RUN_OR_BUDGET, [];

    // -------------------------------------------------------------------------- table ---
    table_unknown_method: ["table", "-m", "xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    table_bad_format: ["table", "-f", "xml"] => USAGE, ["--format", "'xml'"];
    table_takes_no_equation: ["table", "-e", "spring"] => USAGE, ["-e"];
    table_takes_no_k: ["table", "--k", "1"] => USAGE, ["--k"];
    table_newmark_beta_huge: ["table", "-m", "newmark", "--beta", "1e308"] => RUN_OR_BUDGET, [];

    // --------------------------------------------------------------------------- plot ---
    plot_no_kind: ["plot"] => USAGE, ["KIND"];
    plot_unknown_kind: ["plot", "foo", "-o", "@/x.png"] => USAGE, ["'foo'"];
    plot_no_output: ["plot", "trajectory"] => USAGE, ["--output"];
    plot_text_output: ["plot", "trajectory", "-o", "@/x.txt"] => USAGE, ["--output", "x.txt"];
    plot_output_no_extension: ["plot", "trajectory", "-o", "@/x"] => USAGE, ["--output"];
    plot_output_missing_dir: ["plot", "trajectory", "-o", "/nonexistent/x.png"] => USAGE, ["/nonexistent/x.png"];
    plot_output_is_dir: ["plot", "trajectory", "-o", "@/dir.png"] => USAGE, ["dir.png"];
    plot_output_dev_full: ["plot", "trajectory", "-o", "/dev/full"] => USAGE, ["/dev/full"];
    plot_width_zero: ["plot", "trajectory", "-o", "@/x.png", "--width", "0"] => USAGE, ["--width", "'0'"];
    plot_height_zero: ["plot", "trajectory", "-o", "@/x.png", "--height", "0"] => USAGE, ["--height", "'0'"];
    plot_width_negative: ["plot", "trajectory", "-o", "@/x.png", "--width", "-1"] => USAGE, ["--width", "'-1'"] not [UNEXPECTED];
    plot_huge_canvas: ["plot", "trajectory", "-o", "@/x.png", "--width", "100000", "--height", "100000"] => USAGE, ["--width", "'100000'"];
    plot_trajectory_dt_range: ["plot", "trajectory", "-o", "@/x.png", "--dt", "1:2"] => USAGE, ["--dt", "'1:2'"];
    plot_trajectory_dt_zero: ["plot", "trajectory", "-o", "@/x.png", "--dt", "0"] => USAGE, ["--dt", "'0'"];
    plot_trajectory_dt_negative: ["plot", "trajectory", "-o", "@/x.png", "--dt", "-1"] => USAGE, ["--dt", "'-1'"] not [UNEXPECTED];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    plot_trajectory_dt_astronomical: ["plot", "trajectory", "-o", "@/x.png", "--dt", "1e-300"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    plot_trajectory_t_end_astronomical: ["plot", "trajectory", "-o", "@/x.png", "--t-end", "1e300"] => BUDGET, [];
    plot_trajectory_t_end_negative: ["plot", "trajectory", "-o", "@/x.png", "--t-end", "-1"] => USAGE, ["--t-end", "'-1'"] not [UNEXPECTED];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    plot_trajectory_periods_astronomical: ["plot", "trajectory", "-o", "@/x.png", "--periods", "1e300"] => BUDGET, [];
    plot_trajectory_points_unused: ["plot", "trajectory", "-o", "@/x.png", "--points", "5"] => USAGE, ["--points", "'5'"];
    plot_convergence_velocity_unused: ["plot", "convergence", "-o", "@/x.png", "--velocity"] => USAGE, ["--velocity"];
    plot_region_dt_unused: ["plot", "region", "-o", "@/x.png", "--dt", "0.1"] => USAGE, ["--dt", "'0.1'"];
    plot_region_t_end_unused: ["plot", "region", "-o", "@/x.png", "--t-end", "5"] => USAGE, ["--t-end", "'5'"];
    plot_amplification_t_end_unused: ["plot", "amplification", "-o", "@/x.png", "--t-end", "5"] => USAGE, ["--t-end", "'5'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    plot_convergence_dt_astronomical: ["plot", "convergence", "-o", "@/x.png", "--dt", "1e-300:1e-299"] => BUDGET, [];
    plot_convergence_points_one: ["plot", "convergence", "-o", "@/x.png", "--points", "1"] => USAGE, ["--points", "'1'"];
    plot_convergence_points_u64_max: ["plot", "convergence", "-o", "@/x.png", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    plot_amplification_on_damping: ["plot", "amplification", "-o", "@/x.png", "-e", "damping"] => USAGE, ["-e", "'damping'"];
    plot_amplification_dt_zero: ["plot", "amplification", "-o", "@/x.png", "--dt", "0:1"] => USAGE, ["--dt", "'0:1'"];
    plot_amplification_points_u64_max: ["plot", "amplification", "-o", "@/x.png", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    plot_amplification_points_1e8: ["plot", "amplification", "-o", "@/x.png", "--points", "100000000"] => REFUSED, ["--points", "'100000000'"];
    plot_region_points_u64_max: ["plot", "region", "-o", "@/x.png", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    plot_region_points_1e5: ["plot", "region", "-o", "@/x.png", "--points", "100000"] => REFUSED, ["--points", "'100000'"];
    plot_region_partitioned_on_scalar: ["plot", "region", "-o", "@/x.png", "-e", "scalar", "-m", "symplectic-euler"] => USAGE, ["symplectic-euler"];
    plot_unknown_method: ["plot", "trajectory", "-o", "@/x.png", "-m", "xnotesx"] => USAGE, ["-m", "'xnotesx'"];

    // ------------------------------------------------------------------ advise, scenes ---
    advise_scene_missing: ["advise", "--scene", "@/missing.toml"] => USAGE, ["--scene", "missing.toml"];
    advise_scene_directory: ["advise", "--scene", "@/s_dir.toml"] => USAGE, ["--scene", "s_dir.toml"];
    advise_scene_empty: ["advise", "--scene", "@/empty.toml"] => USAGE, ["--scene", "empty.toml"];
    advise_scene_binary: ["advise", "--scene", "@/binary.toml"] => USAGE, ["--scene", "binary.toml"];
    advise_scene_syntax: ["advise", "--scene", "@/s_syntax.toml"] => USAGE, ["s_syntax.toml", "line 1"];
    advise_scene_unknown_field: ["advise", "--scene", "@/s_unknown.toml"] => USAGE, ["s_unknown.toml", "line 3", "colour"];
    advise_scene_fps_string: ["advise", "--scene", "@/s_fps_str.toml"] => USAGE, ["s_fps_str.toml", "line 1", "fps"];
    advise_scene_fps_negative: ["advise", "--scene", "@/s_fps_neg.toml"] => USAGE, ["s_fps_neg.toml", "fps", "-60"];
    advise_scene_fps_nan: ["advise", "--scene", "@/s_fps_nan.toml"] => USAGE, ["s_fps_nan.toml", "fps", "nan"];
    advise_scene_fps_zero: ["advise", "--scene", "@/s_fps_zero.toml"] => USAGE, ["s_fps_zero.toml", "fps"];
    advise_scene_fps_huge: ["advise", "--scene", "@/s_fps_huge.toml"] => RUN_OR_BUDGET, [];
    advise_scene_no_equation: ["advise", "--scene", "@/s_noeq.toml"] => USAGE, ["s_noeq.toml"];
    advise_scene_k_negative: ["advise", "--scene", "@/s_k_neg.toml"] => USAGE, ["s_k_neg.toml", "stiffest_k"];
    advise_scene_k_nan: ["advise", "--scene", "@/s_k_nan.toml"] => USAGE, ["s_k_nan.toml", "stiffest_k"];
    advise_scene_k_inf: ["advise", "--scene", "@/s_k_inf.toml"] => USAGE, ["s_k_inf.toml", "stiffest_k"];
    advise_scene_k_huge: ["advise", "--scene", "@/s_k_huge.toml"] => RUN_OR_BUDGET, [];
    advise_scene_k_tiny: ["advise", "--scene", "@/s_k_tiny.toml"] => RUN_OR_BUDGET, [];
    advise_scene_d_negative: ["advise", "--scene", "@/s_d_neg.toml"] => USAGE, ["s_d_neg.toml", "largest_d"];
    advise_scene_unknown_method: ["advise", "--scene", "@/s_methods_bad.toml"] => USAGE, ["s_methods_bad.toml", "'xnotesx'"];
    advise_scene_unknown_tolerance: ["advise", "--scene", "@/s_tol_unknown.toml"] => USAGE, ["s_tol_unknown.toml", "line 3", "loss"];
    advise_scene_tolerance_negative: ["advise", "--scene", "@/s_tol_neg.toml"] => USAGE, ["s_tol_neg.toml", "amplitude_loss_per_second"];
    advise_scene_overshoot_string: ["advise", "--scene", "@/s_tol_bool.toml"] => USAGE, ["s_tol_bool.toml", "line 3", "no_overshoot"];
    advise_scene_equation_typo: ["advise", "--scene", "@/s_eq_name.toml"] => USAGE, ["s_eq_name.toml", "'sprnig'"];
    advise_scene_equation_no_name: ["advise", "--scene", "@/s_eq_noname.toml"] => USAGE, ["s_eq_noname.toml", "name"];
    advise_scene_equation_integer_name: ["advise", "--scene", "@/s_eq_int_name.toml"] => USAGE, ["s_eq_int_name.toml", "line 2"];
    advise_scene_missing_matrix: ["advise", "--scene", "@/s_eq_missing_file.toml"] => USAGE, ["stiffness", "missing.mtx"];
    advise_scene_bad_matrix: ["advise", "--scene", "@/s_eq_bad_mtx.toml"] => USAGE, ["m_range.mtx", "line 3"];
    advise_scene_rayleigh_three: ["advise", "--scene", "@/s_eq_rayleigh3.toml"] => USAGE, ["s_eq_rayleigh3.toml", "rayleigh"];
    advise_scene_equation_unknown_field: ["advise", "--scene", "@/s_eq_unknown.toml"] => USAGE, ["s_eq_unknown.toml", "lambda"];
    advise_scene_k_on_system: ["advise", "--scene", "@/s_eq_k_on_system.toml"] => USAGE, ["s_eq_k_on_system.toml", "k"];
    advise_scene_equation_and_extremes: ["advise", "--scene", "@/s_eq_and_k.toml"] => USAGE, ["s_eq_and_k.toml", "stiffest_k"];
    advise_scene_gravity_nan: ["advise", "--scene", "@/s_gravity_nan.toml"] => USAGE, ["s_gravity_nan.toml", "gravity"];
    advise_scene_gravity_huge: ["advise", "--scene", "@/s_gravity_huge.toml"] => RUN_OR_BUDGET, [];
    advise_fps_zero: ["advise", "--fps", "0"] => USAGE, ["--fps", "'0'"];
    advise_fps_negative: ["advise", "--fps", "-1"] => USAGE, ["--fps", "'-1'"] not [UNEXPECTED];
    advise_fps_nan: ["advise", "--fps", "nan"] => USAGE, ["--fps", "'nan'"];
    advise_fps_tiny: ["advise", "--fps", "1e-300"] => RUN_OR_BUDGET, [];
    advise_amplitude_loss_negative: ["advise", "--amplitude-loss", "-1"] => USAGE, ["--amplitude-loss", "'-1'"] not [UNEXPECTED];
    advise_amplitude_loss_zero: ["advise", "--amplitude-loss", "0"] => USAGE, ["--amplitude-loss", "'0'"];
    advise_amplitude_loss_nan: ["advise", "--amplitude-loss", "nan"] => USAGE, ["--amplitude-loss", "'nan'"];
    advise_period_error_negative: ["advise", "--period-error", "-0.1"] => USAGE, ["--period-error", "'-0.1'"] not [UNEXPECTED];
    advise_gravity_nan: ["advise", "--gravity", "nan"] => USAGE, ["--gravity", "'nan'"];
    advise_dt_zero: ["advise", "--dt", "0"] => USAGE, ["--dt", "'0'"];
    advise_dt_negative: ["advise", "--dt", "-1"] => USAGE, ["--dt", "'-1'"] not [UNEXPECTED];
    advise_scene_with_equation_flag: ["advise", "--scene", "@/s_ok.toml", "-e", "spring"] => USAGE, ["-e", "'spring'"];
    advise_scene_with_k_flag: ["advise", "--scene", "@/s_ok.toml", "--k", "5"] => USAGE, ["--k", "'5'"];
    advise_spring_k_huge: ["advise", "--k", "1e300"] => RUN_OR_BUDGET, [];
    advise_system_negative_k: ["advise", "-e", "system", "--stiffness", "[[-1]]"] => USAGE, ["--stiffness", "'[[-1]]'"];
    advise_system_bad_mtx: ["advise", "-e", "system", "--stiffness", "@/m_range.mtx"] => USAGE, ["--stiffness", "m_range.mtx", "line 3"];
    advise_unknown_method: ["advise", "-m", "xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    advise_beta_without_newmark: ["advise", "--beta", "0.3"] => USAGE, ["--beta", "'0.3'"];
    advise_bad_cost: ["advise", "--cost", "fastest"] => USAGE, ["--cost", "'fastest'", "time, evals"];
    advise_cost_empty: ["advise", "--cost", ""] => USAGE, ["--cost"];
    advise_time_without_timings: ["advise", "--no-timings", "--cost", "time"] => USAGE, ["--cost", "'time'", "--no-timings"];
    advise_time_without_timings_eq: ["advise", "--no-timings", "--cost=time"] => USAGE, ["--cost", "'time'", "--no-timings"];

    // ------------------------------------------------------------------ check, cases ---
    check_no_files: ["check"] => USAGE, ["FILES"];
    check_missing_file: ["check", "@/missing.toml"] => USAGE, ["missing.toml"];
    check_empty_dir: ["check", "@/emptydir"] => USAGE, ["emptydir"];
    check_dir_without_toml: ["check", "@/notomldir"] => USAGE, ["notomldir"];
    check_empty_file: ["check", "@/empty.toml"] => USAGE, ["empty.toml"];
    check_binary_file: ["check", "@/binary.toml"] => USAGE, ["binary.toml"];
    check_missed_case: ["check", "@/c_miss.toml"] => FAILED, [];
    check_expect_inf_is_unconditional_miss: ["check", "@/c_expinf.toml"] => FAILED, [];
    check_expect_inf_is_unconditional_pass: ["check", "@/c_expinf_be.toml"] => OK, [];
    check_tol_negative: ["check", "@/c_tolneg.toml"] => USAGE, ["c_tolneg.toml", "line 7: tol"];
    check_tol_nan: ["check", "@/c_tolnan.toml"] => USAGE, ["c_tolnan.toml", "line 7: tol"];
    check_tol_inf: ["check", "@/c_tolinf.toml"] => USAGE, ["c_tolinf.toml", "line 7: tol"];
    check_tol_string: ["check", "@/c_tolstr.toml"] => USAGE, ["c_tolstr.toml", "line 7: tol"];
    check_expect_nan: ["check", "@/c_expnan.toml"] => USAGE, ["c_expnan.toml", "line 6: expect"];
    check_expect_negative_inf: ["check", "@/c_expneginf.toml"] => USAGE, ["c_expneginf.toml", "line 6: expect"];
    check_expect_sometimes: ["check", "@/c_sometimes.toml"] => USAGE, ["c_sometimes.toml", "line 6: expect", "'sometimes'"];
    check_expect_bool: ["check", "@/c_expbool.toml"] => USAGE, ["c_expbool.toml", "line 6: expect"];
    check_expect_missing: ["check", "@/c_expnone.toml"] => USAGE, ["c_expnone.toml", "expect"];
    check_unknown_field: ["check", "@/c_unknown.toml"] => USAGE, ["c_unknown.toml", "line 7: colour"];
    check_unused_k: ["check", "@/c_k_unused.toml"] => USAGE, ["c_k_unused.toml", "line 7: k"];
    check_d_nan: ["check", "@/c_d_nan.toml"] => USAGE, ["c_d_nan.toml", "line 7: d"];
    check_d_string: ["check", "@/c_d_str.toml"] => USAGE, ["c_d_str.toml", "line 7: d"];
    check_d_inf: ["check", "@/c_d_inf.toml"] => USAGE, ["c_d_inf.toml", "line 7: d"];
    check_beta_without_newmark: ["check", "@/c_beta.toml"] => USAGE, ["c_beta.toml", "line 7: beta"];
    check_x0_nan: ["check", "@/c_x0nan.toml"] => USAGE, ["c_x0nan.toml", "line 7: x0"];
    check_x0_array_with_string: ["check", "@/c_x0arr.toml"] => USAGE, ["c_x0arr.toml", "line 7: x0"];
    check_t_end_unused: ["check", "@/c_tend_on_stability.toml"] => USAGE, ["c_tend_on_stability.toml", "line 7: t_end"];
    check_fps_unused: ["check", "@/c_fps_unused.toml"] => USAGE, ["c_fps_unused.toml", "line 7: fps"];
    check_jacobian_unused: ["check", "@/c_jac_unused.toml"] => USAGE, ["c_jac_unused.toml", "line 7: jacobian"];
    check_duplicate_key: ["check", "@/c_dup.toml"] => USAGE, ["c_dup.toml", "line 7"];
    check_no_overshoot_string: ["check", "@/c_noovershoot_str.toml"] => USAGE, ["c_noovershoot_str.toml", "line 7: no_overshoot"];
    check_rayleigh_one_number: ["check", "@/c_rayleigh_one.toml"] => USAGE, ["c_rayleigh_one.toml", "line 7: rayleigh"];
    check_t_end_negative: ["check", "@/c_tendneg.toml"] => USAGE, ["c_tendneg.toml", "line 7: t_end"];
    check_t_end_nan: ["check", "@/c_tendnan.toml"] => USAGE, ["c_tendnan.toml", "line 7: t_end"];
    check_t_end_zero: ["check", "@/c_tendzero.toml"] => USAGE, ["c_tendzero.toml", "line 7: t_end"];
    check_t_end_string: ["check", "@/c_tendstr.toml"] => USAGE, ["c_tendstr.toml", "line 7: t_end"];
    check_t_end_astronomical: ["check", "@/c_tendhuge.toml"] => USAGE, ["c_tendhuge.toml", "line 7: t_end"];
    check_order_case_over_budget: ["check", "@/c_tend1e15.toml"] => BUDGET, ["c_tend1e15.toml", "line 1"];
    check_implicit_1000_stages_over_budget: ["check", "@/c_implicit1000.toml"] => BUDGET, ["c_implicit1000.toml"];
    check_case_budget_lifted_by_max_steps: ["check", "--max-steps", "1", "@/c_ok.toml"] => BUDGET, ["c_ok.toml"];
    check_order_expect_inf: ["check", "@/c_order_inf.toml"] => USAGE, ["c_order_inf.toml", "line 6: expect"];
    check_order_expect_unconditional: ["check", "@/c_order_word.toml"] => USAGE, ["c_order_word.toml", "line 6: expect", "'unconditional'"];
    check_stability_expect_exact: ["check", "@/c_stab_exact.toml"] => USAGE, ["c_stab_exact.toml", "line 6: expect", "'exact'"];
    check_no_equation: ["check", "@/c_noeq.toml"] => USAGE, ["c_noeq.toml", "equation"];
    check_no_name: ["check", "@/c_noname.toml"] => USAGE, ["c_noname.toml", "name"];
    check_no_method: ["check", "@/c_nomethod.toml"] => USAGE, ["c_nomethod.toml", "method"];
    check_no_check: ["check", "@/c_nocheck.toml"] => USAGE, ["c_nocheck.toml", "check"];
    check_unknown_check: ["check", "@/c_badcheck.toml"] => USAGE, ["c_badcheck.toml", "line 5: check", "'stabilty'"];
    check_integer_name: ["check", "@/c_nameint.toml"] => USAGE, ["c_nameint.toml", "line 2: name"];
    check_unknown_method: ["check", "@/c_badmethod.toml"] => USAGE, ["c_badmethod.toml", "line 3: method", "'xnotesx'"];
    check_unknown_equation: ["check", "@/c_badeq.toml"] => USAGE, ["c_badeq.toml", "line 4: equation", "'dampnig'"];
    check_tableau_missing: ["check", "@/c_tabmissing.toml"] => USAGE, ["c_tabmissing.toml", "line 3: method", "missing.toml"];
    check_tableau_nan: ["check", "@/c_tabnan.toml"] => USAGE, ["c_tabnan.toml", "t_nan.toml", "a[1][0]"];
    check_lambda_word: ["check", "@/c_lambdastr.toml"] => USAGE, ["c_lambdastr.toml", "line 5: lambda", "'abc'"];
    check_lambda_array: ["check", "@/c_lambdaarr.toml"] => USAGE, ["c_lambdaarr.toml", "line 5: lambda"];
    check_stiffness_missing_file: ["check", "@/c_kmissing.toml"] => USAGE, ["c_kmissing.toml", "line 5: stiffness", "missing.mtx"];
    check_stiffness_not_square: ["check", "@/c_knonsquare.toml"] => USAGE, ["c_knonsquare.toml", "line 5: stiffness", "[[1,2]]"];
    check_stiffness_out_of_range: ["check", "@/c_krange.toml"] => USAGE, ["c_krange.toml", "m_range.mtx", "line 3"];
    check_stiffness_integer: ["check", "@/c_kint.toml"] => USAGE, ["c_kint.toml", "line 5: stiffness"];
    check_beta_nan: ["check", "@/c_betanan.toml"] => USAGE, ["c_betanan.toml", "line 5: beta"];
    check_fps_nan: ["check", "@/c_fpsnan.toml"] => USAGE, ["c_fpsnan.toml", "line 7: fps"];
    check_fps_negative: ["check", "@/c_fpsneg.toml"] => USAGE, ["c_fpsneg.toml", "line 7: fps"];
    check_amplitude_loss_negative: ["check", "@/c_amplneg.toml"] => USAGE, ["c_amplneg.toml", "line 7: amplitude_loss_per_second"];
    check_top_level_key: ["check", "@/c_toplevel.toml"] => USAGE, ["c_toplevel.toml", "line 1: title"];
    check_single_case_table: ["check", "@/c_single_table.toml"] => USAGE, ["c_single_table.toml", "line 1: case"];
    check_case_integer: ["check", "@/c_case_int.toml"] => USAGE, ["c_case_int.toml", "line 1: case"];
    check_comments_only: ["check", "@/c_comment_only.toml"] => USAGE, ["c_comment_only.toml", "case"];
    check_syntax_error: ["check", "@/c_syntax.toml"] => USAGE, ["c_syntax.toml", "line 2"];
    check_second_case_bad: ["check", "@/c_second_bad.toml"] => USAGE, ["c_second_bad.toml", "line 12: expect"];
    check_subtable: ["check", "@/c_subtable.toml"] => USAGE, ["c_subtable.toml", "sub"];
    check_directory_with_bad_file: ["check", "@/casedir"] => USAGE, ["b.toml", "line 7: tol"];
    check_good_and_missing: ["check", "@/c_ok.toml", "@/missing.toml"] => USAGE, ["missing.toml"];
    check_tol_without_baseline: ["check", "@/c_ok.toml", "--tol", "scaled=1e-6"] => USAGE, ["--tol", "'scaled=1e-6'"];
    check_bad_format: ["check", "-f", "xml", "@/c_ok.toml"] => USAGE, ["--format", "'xml'"];
    check_stdin_bad: ["sh", r#"exec "$0" check - < @/c_tolneg.toml"#] => USAGE, ["line 7: tol"];
    check_stdin_empty: ["sh", r#"exec "$0" check - < /dev/null"#] => USAGE, ["case"];
    check_stdin_binary: ["sh", r#"printf '\377\376' | "$0" check -"#] => USAGE, ["standard input"];
    check_update_stdin: ["sh", r#"exec "$0" check --update - < @/c_ok.toml"#] => USAGE, ["--update"];
    check_update_malformed_keeps_file: ["sh", r#"cp @/c_tolneg.toml @/upd_bad.toml && "$0" check --update @/upd_bad.toml; s=$?; cmp -s @/c_tolneg.toml @/upd_bad.toml || { echo 'file rewritten' >&2; exit 99; }; exit $s"#] => USAGE, ["upd_bad.toml", "line 7: tol"];

    // ---------------------------------------------------------------------- baselines ---
    baseline_missing: ["check", "--baseline", "@/missing.json"] => USAGE, ["--baseline", "missing.json"];
    baseline_not_json: ["check", "--baseline", "@/bl_notjson.json"] => USAGE, ["--baseline", "bl_notjson.json", "line 1"];
    baseline_no_command: ["check", "--baseline", "@/bl_nocommand.json"] => USAGE, ["--baseline", "bl_nocommand.json"];
    baseline_bad_command: ["check", "--baseline", "@/bl_badcmd.json"] => USAGE, ["--baseline", "bl_badcmd.json", "--bogus"];
    baseline_sweep_command: ["check", "--baseline", "@/bl_sweep.json"] => USAGE, ["--baseline", "bl_sweep.json"];
    baseline_unknown_method: ["check", "--baseline", "@/bl_badmethod.json"] => USAGE, ["--baseline", "bl_badmethod.json", "'xnotesx'"];
    baseline_command_string: ["check", "--baseline", "@/bl_cmdstr.json"] => USAGE, ["--baseline", "bl_cmdstr.json"];
    baseline_command_numbers: ["check", "--baseline", "@/bl_cmdnum.json"] => USAGE, ["--baseline", "bl_cmdnum.json"];
    baseline_check_command: ["check", "--baseline", "@/bl_check.json"] => USAGE, ["--baseline", "bl_check.json"];
    baseline_and_files: ["check", "--baseline", "@/bl_ok.json", "@/c_ok.toml"] => USAGE, ["--baseline"];
    baseline_tol_no_equals: ["check", "--baseline", "@/bl_ok.json", "--tol", "x"] => USAGE, ["--tol", "'x'"];
    baseline_tol_word: ["check", "--baseline", "@/bl_ok.json", "--tol", "a=b"] => USAGE, ["--tol", "'a=b'"];
    baseline_tol_negative: ["check", "--baseline", "@/bl_ok.json", "--tol", "a=-1"] => USAGE, ["--tol", "'a=-1'"] not [UNEXPECTED];
    baseline_tol_nan: ["check", "--baseline", "@/bl_ok.json", "--tol", "a=nan"] => USAGE, ["--tol", "'a=nan'"];
    baseline_tol_unknown_field: ["check", "--baseline", "@/bl_ok.json", "--tol", "nosuchfield=1"] => USAGE, ["--tol", "nosuchfield"];
    baseline_directory: ["check", "--baseline", "@/emptydir"] => USAGE, ["--baseline", "emptydir"];

    // --------------------------------------------------------------------------- work ---
    work_unknown_method: ["work", "-m", "xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    work_unknown_equation: ["work", "-e", "nope"] => USAGE, ["-e", "'nope'"];
    work_beta_without_newmark: ["work", "--beta", "nan"] => USAGE, ["--beta", "'nan'"];
    work_spring_takes_no_lambda: ["work", "--lambda", "-1"] => USAGE, ["--lambda", "'-1'"] not [UNEXPECTED];
    work_damping_takes_no_k: ["work", "-e", "damping", "--k", "1"] => USAGE, ["--k", "'1'"];
    work_target_zero: ["work", "--target", "0"] => USAGE, ["--target", "'0'"];
    work_target_negative: ["work", "--target", "-1"] => USAGE, ["--target", "'-1'"] not [UNEXPECTED];
    work_target_nan: ["work", "--target", "nan"] => USAGE, ["--target", "'nan'"];
    work_target_inf: ["work", "--target", "inf"] => USAGE, ["--target", "'inf'"];
    work_target_word: ["work", "--target", "abc"] => USAGE, ["--target", "'abc'"];
    work_target_huge: ["work", "--target", "1e300"] => RUN_OR_BUDGET, [];
    work_target_subnormal: ["work", "--target", "1e-320"] => RUN_OR_BUDGET, [];
    work_bad_cost: ["work", "--cost", "bogus"] => USAGE, ["--cost", "'bogus'"];
    work_bad_error: ["work", "--error", "bogus"] => USAGE, ["--error", "'bogus'"];
    work_bad_spacing: ["work", "--spacing", "cubic"] => USAGE, ["--spacing", "'cubic'"];
    work_bad_format: ["work", "-f", "xml"] => USAGE, ["--format", "'xml'"];
    work_points_zero: ["work", "--points", "0"] => USAGE, ["--points", "'0'"];
    work_points_1e9: ["work", "--points", "1e9"] => REFUSED, ["--points", "'1e9'"];
    work_points_u64_max: ["work", "--points", "18446744073709551615"] => REFUSED, ["--points", "'18446744073709551615'"];
    work_dt_reversed: ["work", "--dt", "1:0"] => USAGE, ["--dt", "'1:0'"];
    work_dt_zero_min: ["work", "--dt", "0:1"] => USAGE, ["--dt", "'0:1'"];
    work_dt_nan: ["work", "--dt", "nan"] => USAGE, ["--dt", "'nan'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    work_dt_astronomical: ["work", "--dt", "1e-300:1e-299"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    work_t_end_astronomical: ["work", "--t-end", "1e300"] => BUDGET, [];
    work_t_end_negative: ["work", "--t-end", "-1"] => USAGE, ["--t-end", "'-1'"] not [UNEXPECTED];
    work_periods_1e12: ["work", "--periods", "1e12"] => BUDGET, [];
    work_periods_on_damping: ["work", "-e", "damping", "--periods", "5"] => USAGE, ["--periods", "'5'"];
    work_k_tiny: ["work", "--k", "1e-300"] => RUN_OR_BUDGET, [];
    work_k_huge: ["work", "--k", "1e300"] => RUN_OR_BUDGET, [];
    work_d_huge: ["work", "-e", "damping", "--d", "1e300"] => RUN_OR_BUDGET, [];
    work_lambda_subnormal: ["work", "-e", "scalar", "--lambda", "-1e-320"] => RUN_OR_BUDGET, [];
    work_newmark_beta_huge: ["work", "-m", "newmark", "--beta", "1e308"] => RUN_OR_BUDGET, [];
    work_output_missing_dir: ["work", "-o", "/nonexistent/dir/w.csv"] => USAGE, ["/nonexistent/dir/w.csv"];
    work_tableau_nan: ["work", "-m", "tableau:@/t_nan.toml"] => USAGE, ["t_nan.toml", "a[1][0]"];
    work_max_steps_zero: ["work", "--max-steps", "0"] => USAGE, ["--max-steps", "'0'"];
    work_max_steps_small: ["work", "--max-steps", "10"] => BUDGET, [];

    // ------------------------------------------------------------------ --max-steps ---
    sweep_max_steps_zero: ["sweep", "--max-steps", "0"] => USAGE, ["--max-steps", "'0'"];
    sweep_max_steps_negative: ["sweep", "--max-steps", "-1"] => USAGE, ["--max-steps", "'-1'"] not [UNEXPECTED];
    sweep_max_steps_nan: ["sweep", "--max-steps", "nan"] => USAGE, ["--max-steps", "'nan'"];
    sweep_max_steps_word: ["sweep", "--max-steps", "abc"] => USAGE, ["--max-steps", "'abc'"];
    sweep_max_steps_empty: ["sweep", "--max-steps", ""] => USAGE, ["--max-steps", "''"];
    sweep_max_steps_subnormal: ["sweep", "--max-steps", "1e-320"] => BUDGET, [];
    sweep_max_steps_small: ["sweep", "--max-steps", "10"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_max_steps_lifted_astronomical: ["sweep", "--max-steps", "inf", "--dt", "1e-300:1e-299"] => USAGE, ["--dt", "'1e-300:1e-299'"];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_max_steps_huge_astronomical: ["sweep", "--max-steps", "1e308", "--dt", "1e-300"] => USAGE, ["--dt", "'1e-300'"];
    sweep_periods_1e12: ["sweep", "--periods", "1e12"] => BUDGET, [];
    #[ignore = "STEPS: refused without a budget estimate or --max-steps, blaming --t-end/--dt"]
    sweep_dt_tiny_range: ["sweep", "--dt", "1e-300:1e-299", "--points", "2"] => BUDGET, [];
    sweep_dt_reversed_unit: ["sweep", "--dt", "1:0"] => USAGE, ["--dt", "'1:0'"];
    sweep_dt_max_huge: ["sweep", "--dt", "1:1e308"] => RUN_OR_BUDGET, [];
    sweep_points_huge_float: ["sweep", "--points", "1e300"] => USAGE, ["--points", "'1e300'"];
    limits_takes_no_max_steps_word: ["limits", "--max-steps", "abc"] => USAGE, ["--max-steps"];
    methods_takes_no_max_steps: ["methods", "--max-steps", "10"] => USAGE, ["--max-steps"];

    // ------------------------------------------------------ completions, man, global ---
    completions_no_shell: ["completions"] => USAGE, ["SHELL"];
    completions_unknown_shell: ["completions", "tcsh"] => USAGE, ["'tcsh'"];
    completions_empty_shell: ["completions", ""] => USAGE, ["SHELL"];
    completions_stray_argument: ["completions", "bash", "extra"] => USAGE, ["'extra'"];
    completions_stdout_full: ["sh", r#"exec "$0" completions bash > /dev/full"#] => USAGE, ["output"];
    man_unknown_command: ["man", "bogus"] => USAGE, ["COMMAND", "'bogus'"];
    man_empty_command: ["man", ""] => USAGE, ["COMMAND", "''"];
    man_stray_argument: ["man", "sweep", "extra"] => USAGE, ["'extra'"];
    man_unknown_flag: ["man", "--bogus"] => USAGE, ["--bogus"];
    man_stdout_closed: ["sh", r#"exec "$0" man >&-"#] => USAGE, ["output"];
    color_unknown: ["--color", "sometimes", "methods"] => USAGE, ["--color", "'sometimes'"];
    color_empty: ["methods", "--color", ""] => USAGE, ["--color"];
    threads_zero: ["--threads", "0", "methods"] => USAGE, ["--threads", "'0'"];
    threads_negative: ["--threads", "-1", "methods"] => USAGE, ["--threads", "'-1'"] not [UNEXPECTED];
    threads_too_many: ["sweep", "--threads", "5000"] => USAGE, ["--threads", "'5000'"];
    threads_word: ["--threads", "abc", "methods"] => USAGE, ["--threads", "'abc'"];
    threads_past_u64: ["--threads", "18446744073709551616", "methods"] => USAGE, ["--threads", "'18446744073709551616'"];
    threads_one_extreme_k: ["--threads", "1", "limits", "--k", "1e300"] => RUN_OR_BUDGET, [];

    // ------------------------------------------------ -m all / notes on an equation ---
    notes_tableau_path_with_notes: ["sweep", "-m", "tableau:@/notes/t_ok.toml", "-e", "damping", "--points", "2"] => OK, [];
    all_on_linear_bad_jacobian: ["sweep", "-m", "all", "-e", "linear", "--jacobian", "[[1,2]]"] => USAGE, ["--jacobian", "'[[1,2]]'"];
    sweep_unknown_method_in_list: ["sweep", "-m", "notes,xnotesx"] => USAGE, ["-m", "'xnotesx'"];
    order_unknown_method_case: ["order", "-m", "RK4,Xnotesx"] => USAGE, ["'Xnotesx'"];
    limits_scalar_lambda_zero: ["limits", "-e", "scalar", "--lambda", "0"] => RUN_OR_BUDGET, [];
    limits_lambda_positive_huge: ["limits", "-e", "scalar", "--lambda", "1e300"] => RUN_OR_BUDGET, [];
    order_lambda_subnormal: ["order", "-e", "scalar", "--lambda", "-1e-320"] => RUN_OR_BUDGET, [];
    order_d_huge: ["order", "-e", "damping", "--d", "1e300"] => RUN_OR_BUDGET, [];
    order_periods_1e12: ["order", "--periods", "1e12"] => USAGE, ["--periods"];
    plot_trajectory_k_tiny: ["plot", "trajectory", "-o", "@/k.svg", "--k", "1e-300"] => RUN_OR_BUDGET, [];
    #[ignore = "HANG: runs past 20 s, no work budget"]
    plot_amplification_dt_extreme: ["plot", "amplification", "-m", "fe", "-o", "@/a.svg", "--dt", "1e-300:1e300"] => RUN_OR_BUDGET, [];
    plot_amplification_log_grid_overflow: ["plot", "amplification", "-m", "fe", "-o", "@/g.svg", "--dt", "1e-308:3", "--points", "3"] => USAGE, ["--dt", "'1e-308:3'", "spans 308"];
    plot_region_k_unused: ["plot", "region", "-o", "@/r.svg", "--k", "4"] => USAGE, ["--k", "'4'"];

    // ------------------------- negative numbers clap's own test misses: -inf, -1e-5, -.5 ---
    sweep_t_end_negative_inf: ["sweep", "--t-end", "-inf"] => USAGE, ["--t-end", "'-inf'"] not [UNEXPECTED];
    sweep_t_end_negative_subnormal: ["sweep", "--t-end", "-1e-320"] => USAGE, ["--t-end", "'-1e-320'"] not [UNEXPECTED];
    sweep_periods_negative_nan: ["sweep", "--periods", "-nan"] => USAGE, ["--periods", "'-nan'"] not [UNEXPECTED];
    sweep_points_negative_exponent: ["sweep", "--points", "-1e5"] => USAGE, ["--points", "'-1e5'"] not [UNEXPECTED];
    sweep_max_steps_negative_infinity: ["sweep", "--max-steps", "-Infinity"] => USAGE, ["--max-steps", "'-Infinity'"] not [UNEXPECTED];
    limits_dt_negative_point: ["limits", "--dt", "-.5"] => USAGE, ["--dt", "'-.5'"] not [UNEXPECTED];
    limits_damping_tol_signed_exponent: ["limits", "--damping-tol", "-1e-3"] => USAGE, ["--damping-tol", "'-1e-3'"] not [UNEXPECTED];
    advise_fps_negative_inf: ["advise", "--no-timings", "--fps", "-inf"] => USAGE, ["--fps", "'-inf'"] not [UNEXPECTED];
    advise_loss_negative_exponent: ["advise", "--no-timings", "--amplitude-loss=-1e-3"] => USAGE, ["--amplitude-loss", "'-1e-3'"] not [UNEXPECTED];
    work_target_negative_exponent: ["work", "--no-timings", "--target", "-1e-5"] => USAGE, ["--target", "'-1e-5'"] not [UNEXPECTED];
    switch_given_a_negative_value: ["sweep", "--no-timings", "-inf"] => USAGE, ["--no-timings", "'-inf'"];
    negative_after_double_dash_is_positional: ["sweep", "--", "-inf"] => USAGE, ["'-inf'"];

    // ----------------------------------- every message a few lines, whatever was quoted ---
    clap_value_100k_characters: ["sh", r#"exec "$0" sweep --points "$(head -c 100000 /dev/zero | tr '\0' x)""#] => USAGE, ["--points", "xxx..."];
    clap_flag_100k_characters: ["sh", r#"exec "$0" sweep "--$(head -c 100000 /dev/zero | tr '\0' x)""#] => USAGE, ["unexpected argument", "xxx..."];
    unknown_method_100k_characters: ["sh", r#"exec "$0" sweep -m "$(head -c 100000 /dev/zero | tr '\0' x)""#] => USAGE, ["-m", "unknown method", "xxx..."];
    unknown_equation_100k_characters: ["sh", r#"exec "$0" sweep -e "$(head -c 100000 /dev/zero | tr '\0' x)""#] => USAGE, ["-e", "unknown equation", "xxx..."];
    matrix_file_name_5000_characters: ["sh", r#"exec "$0" sweep -e system --stiffness "$(head -c 5000 /dev/zero | tr '\0' x)""#] => USAGE, ["--stiffness", "xxx...", "no extension"];
    vector_without_brackets_long: ["sh", r#"exec "$0" sweep -e system --stiffness '[[1]]' --x0 "$(yes 1, | head -n 20000 | tr -d '\n')1""#] => USAGE, ["--x0", "1,1,1..."];
    baseline_method_1e6_characters: ["check", "--baseline", "@/bl_longmethod.json"] => USAGE, ["--baseline", "bl_longmethod.json", "unknown method", "xxx..."];
    limits_same_method_2000_times_runs_once: ["sh", r#"exec "$0" limits -e spring -m "$(yes rk4 | head -n 2000 | paste -sd, -)""#] => OK, [];
    tableau_warning_listing_600_rows: ["sweep", "-e", "damping", "--points", "2", "-m", "tableau:@/t_wrongc600.toml,tableau:@/t_wrongc600.toml"] => OK, ["c differs from the row sums"];
}

/// The issue asks for at least 150 bad inputs, every command among them.
#[test]
fn the_table_covers_every_command_and_parser() {
    assert!(CASES.len() >= 150, "{} cases", CASES.len());
    for cmd in [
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
    ] {
        assert!(
            CASES.iter().any(|(_, a)| a.first() == Some(&cmd)
                || a.get(1)
                    .is_some_and(|s| s.contains(&format!("\"$0\" {cmd}")))),
            "no case for teq {cmd}"
        );
    }
    for parser in [
        "tableau:",
        ".csv",
        ".mtx",
        "[[",
        "--scene",
        "c_",
        "--baseline",
    ] {
        assert!(
            CASES
                .iter()
                .any(|(_, a)| a.iter().any(|s| s.contains(parser))),
            "no case for {parser}"
        );
    }
}

/// Overflow is judged against the solution's scale: a linear equation scaled by 1e151 (or its
/// velocity by 1e200, its acceleration by 1e300) has the same status at every step.
fn statuses(args: &[&str]) -> Vec<(String, f64, String)> {
    let out = super::teq()
        .arg("sweep")
        .args(args)
        .args(["-f", "json"])
        .timeout(TIMEOUT)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "teq sweep {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["method"].as_str().unwrap().to_string(),
                r["dt"].as_f64().unwrap(),
                r["status"]["kind"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

fn same_statuses(unit: &[&str], scaled: &[&str]) {
    let (a, b) = (statuses(unit), statuses(scaled));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x, y, "{unit:?} vs {scaled:?}");
    }
}

#[test]
fn overflow_is_judged_against_the_scale_x0() {
    same_statuses(&["-e", "spring"], &["-e", "spring", "--x0", "1e151"]);
}

#[test]
fn overflow_is_judged_against_the_scale_v0() {
    same_statuses(
        &["-e", "spring", "--x0", "0", "--v0", "1"],
        &["-e", "spring", "--x0", "0", "--v0", "1e200"],
    );
}

#[test]
fn overflow_is_judged_against_the_scale_g() {
    same_statuses(
        &["-e", "constant", "--x0", "0", "--g", "1"],
        &["-e", "constant", "--x0", "0", "--g", "1e300"],
    );
}

#[test]
fn overflow_is_judged_against_the_scale_damping() {
    same_statuses(
        &["-e", "damping", "--x0", "1", "--v0", "1"],
        &["-e", "damping", "--x0", "1e151", "--v0", "1e151"],
    );
}

// ------------------------------------------------------------------------------ fixtures ---

fn case(extra: &str) -> String {
    format!(
        "[[case]]\nname = \"x\"\nmethod = \"forward-euler\"\nequation = \"damping\"\ncheck = \"stability\"\n{extra}\n"
    )
}

fn case_with(method: &str, equation: &str, check: &str, extra: &str) -> String {
    format!(
        "[[case]]\nname = \"x\"\nmethod = \"{method}\"\nequation = \"{equation}\"\ncheck = \"{check}\"\n{extra}\n"
    )
}

/// A tableau of n stages: lower triangular, with the diagonal when `implicit`.
fn big_tableau(n: usize, implicit: bool) -> String {
    let v = 1.0 / n as f64;
    let mut s = String::from("a = [\n");
    for i in 0..n {
        let row: Vec<String> = (0..n)
            .map(|j| {
                if j < i || (implicit && j == i) {
                    format!("{v}")
                } else {
                    "0".into()
                }
            })
            .collect();
        s += &format!("[{}],\n", row.join(","));
    }
    let b: Vec<String> = (0..n).map(|_| format!("{v}")).collect();
    let c: Vec<String> = (0..n)
        .map(|i| format!("{}", (i + usize::from(implicit)) as f64 * v))
        .collect();
    s += &format!("]\nb = [{}]\nc = [{}]\n", b.join(","), c.join(","));
    s
}

fn write_fixtures(d: &Path) {
    let text: Vec<(&str, String)> = vec![
        // Tableaux.
        ("t_ok.toml", "a = [[0,0],[1,0]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("notes/t_ok.toml", "a = [[0,0],[1,0]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_nonsquare.toml", "a = [[0,0],[1]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_rows.toml", "a = [[0,0]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_blen.toml", "a = [[0,0],[1,0]]\nb = [1]\nc = [0,1]\n".into()),
        ("t_clen.toml", "a = [[0,0],[1,0]]\nb = [0.5,0.5]\nc = [0]\n".into()),
        ("t_string.toml", "a = [[0,\"x\"],[1,0]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_nan.toml", "a = [[0,0],[nan,0]]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_inf.toml", "a = [[0,0],[1,0]]\nb = [inf,0.5]\nc = [0,1]\n".into()),
        ("t_cinf.toml", "a = [[0,0],[1,0]]\nb = [0.5,0.5]\nc = [0,-inf]\n".into()),
        ("t_zero.toml", "a = []\nb = []\nc = []\n".into()),
        ("t_noa.toml", "b = [1]\nc = [0]\n".into()),
        ("t_nob.toml", "a = [[0]]\nc = [0]\n".into()),
        ("t_unknown.toml", "a = [[0]]\nb = [1]\nc = [0]\nd = [1]\n".into()),
        ("t_order_neg.toml", "order = -1\na = [[0]]\nb = [1]\nc = [0]\n".into()),
        ("t_order_str.toml", "order = \"two\"\na = [[0]]\nb = [1]\nc = [0]\n".into()),
        ("t_name_int.toml", "name = 5\na = [[0]]\nb = [1]\nc = [0]\n".into()),
        ("t_syntax.toml", "a = [[0,0],[1,0]\nb = [0.5,0.5]\n".into()),
        ("t_rowsum.toml", "a = [[0,0],[1,0]]\nb = [0.5,0.5]\nc = [0,0.7]\n".into()),
        ("t_huge_entry.toml", "a = [[0,0],[1e308,0]]\nb = [0.5,0.5]\nc = [0,1e308]\n".into()),
        ("t_flat.toml", "a = [0,1]\nb = [0.5,0.5]\nc = [0,1]\n".into()),
        ("t_scalar_b.toml", "a = [[1]]\nb = 1\nc = [1]\n".into()),
        ("t_syntax.json", "{\"a\": [[0,0],[1,0]], \"b\": [0.5,0.5], \"c\": [0,1]\n".into()),
        ("t_str.json", "{\"a\": [[0,0],[1,0]], \"b\": [0.5,0.5], \"c\": [0,\"one\"]}\n".into()),
        ("t_frac.json", "{\"a\": [[0,0],[1,0]], \"b\": [\"1/2\",0.5], \"c\": [0,\"1\"]}\n".into()),
        ("t_big.json", "{\"a\": [[0,0],[1,0]], \"b\": [0.5,0.5], \"c\": [0,1e999]}\n".into()),
        ("t_array.json", "[1,2,3]\n".into()),
        ("t_json_as.toml", "{\"a\": [[0,0],[1,0]], \"b\": [0.5,0.5], \"c\": [0,1]}\n".into()),
        ("t_implicit1000.toml", big_tableau(1000, true)),
        // 600 stages of zeros and c = 1: c differs from the row sums in all 600 rows.
        (
            "t_wrongc600.toml",
            format!(
                "a = [{}]\nb = [{}]\nc = [{}]\n",
                vec![format!("[{}]", vec!["0"; 600].join(",")); 600].join(","),
                vec!["\"1/600\""; 600].join(","),
                vec!["1"; 600].join(",")
            ),
        ),
        ("t_explicit1000.toml", big_tableau(1000, false)),
        (
            "t_longb.toml",
            format!("a = [[0]]\nb = [{}]\nc = [0]\n", vec!["0"; 100_000].join(",")),
        ),
        (
            "t_deep.toml",
            format!("a = {}{}\nb = [1]\nc = [0]\n", "[".repeat(5000), "]".repeat(5000)),
        ),
        ("empty.toml", String::new()),
        ("empty.csv", String::new()),
        ("empty.mtx", String::new()),
        // CSV.
        ("k_ok.csv", "2,-1\n-1,2\n".into()),
        ("k_ok.txt", "2,-1\n-1,2\n".into()),
        ("k_ragged.csv", "2,-1\n-1\n".into()),
        ("k_word.csv", "2,x\n-1,2\n".into()),
        ("k_nan.csv", "2,nan\n-1,2\n".into()),
        ("k_inf.csv", "2,inf\n-1,2\n".into()),
        ("k_semicolon.csv", "2;-1\n-1;2\n".into()),
        ("k_header.csv", "a,b\n2,-1\n-1,2\n".into()),
        ("k_trailing.csv", "2,-1,\n-1,2,\n".into()),
        ("k_nonsquare.csv", "2,-1,0\n-1,2,-1\n".into()),
        ("k_comments.csv", "# only a comment\n\n".into()),
        ("k_nonsym.csv", "2,1\n-1,2\n".into()),
        ("k_negdef.csv", "-1,0\n0,-1\n".into()),
        ("k_overflow.csv", "1e400,0\n0,1\n".into()),
        ("x_three.csv", "1\n2\n3\n".into()),
        ("x_matrix.csv", "1,2\n3,4\n".into()),
        // Matrix Market.
        ("m_ok.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 2\n2 1 -1\n2 2 2\n".into()),
        ("m_banner.mtx", "%%MatrixMarket matrix foo real general\n2 2 1\n1 1 1\n".into()),
        ("m_nobanner.mtx", "2 2 1\n1 1 1\n".into()),
        ("m_vector.mtx", "%%MatrixMarket vector coordinate real general\n2 2 1\n1 1 1\n".into()),
        ("m_complex.mtx", "%%MatrixMarket matrix coordinate complex general\n2 2 1\n1 1 1 0\n".into()),
        ("m_pattern.mtx", "%%MatrixMarket matrix coordinate pattern general\n2 2 1\n1 1\n".into()),
        ("m_hermitian.mtx", "%%MatrixMarket matrix coordinate real hermitian\n2 2 1\n1 1 1\n".into()),
        ("m_nosize.mtx", "%%MatrixMarket matrix coordinate real general\n% nothing else\n".into()),
        ("m_badsize.mtx", "%%MatrixMarket matrix coordinate real general\ntwo 2 1\n1 1 1\n".into()),
        ("m_zerosize.mtx", "%%MatrixMarket matrix coordinate real general\n0 0 0\n".into()),
        ("m_range.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n3 3 1\n".into()),
        ("m_index0.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n0 1 1\n".into()),
        ("m_negidx.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n-1 1 1\n".into()),
        ("m_few.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1\n".into()),
        ("m_many.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 1\n2 2 1\n".into()),
        ("m_word.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 x\n".into()),
        ("m_nan.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 nan\n".into()),
        ("m_huge.mtx", "%%MatrixMarket matrix coordinate real general\n1000000000 1000000000 1\n1 1 1\n".into()),
        ("m_hugenz.mtx", "%%MatrixMarket matrix coordinate real general\n3 3 99999999999\n1 1 1\n".into()),
        ("m_hugearray.mtx", "%%MatrixMarket matrix array real general\n100000 100000\n1\n".into()),
        ("m_symrect.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 3 1\n1 1 1\n".into()),
        ("m_skewdiag.mtx", "%%MatrixMarket matrix coordinate real skew-symmetric\n2 2 1\n1 1 1\n".into()),
        ("m_upper.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 2 1\n".into()),
        ("m_array_few.mtx", "%%MatrixMarket matrix array real general\n2 2\n1\n2\n3\n".into()),
        ("m_int_float.mtx", "%%MatrixMarket matrix coordinate integer general\n1 1 1\n1 1 1.5\n".into()),
        ("m_overflow.mtx", "%%MatrixMarket matrix coordinate real general\n1 1 1\n1 1 1e400\n".into()),
        ("m_nonsym.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 2\n1 2 1\n2 2 2\n".into()),
        ("m_indef.mtx", "%%MatrixMarket matrix array real symmetric\n2 2\n1\n2\n1\n".into()),
        ("m_extra.mtx", "%%MatrixMarket matrix coordinate real general\n1 1 1\n1 1 1 7\n".into()),
        ("m_sizeextra.mtx", "%%MatrixMarket matrix coordinate real general\n1 1 1 9\n1 1 1\n".into()),
        ("m_frac_index.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 1\n1.5 1 1\n".into()),
        (
            "x_3000.mtx",
            format!("%%MatrixMarket matrix array real general\n3000 1\n{}", "0.5\n".repeat(3000)),
        ),
        // Case files: lines 1-5 are [[case]], name, method, equation, check; then the extra.
        ("c_ok.toml", case("expect = 2.0")),
        ("c_miss.toml", case("expect = 3.0")),
        ("c_tolneg.toml", case("expect = 2.0\ntol = -1")),
        ("c_tolnan.toml", case("expect = 2.0\ntol = nan")),
        ("c_tolinf.toml", case("expect = 2.0\ntol = inf")),
        ("c_tolstr.toml", case("expect = 2.0\ntol = \"big\"")),
        ("c_expnan.toml", case("expect = nan")),
        ("c_expneginf.toml", case("expect = -inf")),
        ("c_expinf.toml", case("expect = inf")),
        ("c_expinf_be.toml", case_with("backward-euler", "damping", "stability", "expect = inf")),
        ("c_sometimes.toml", case("expect = \"sometimes\"")),
        ("c_expbool.toml", case("expect = true")),
        ("c_expnone.toml", case("")),
        ("c_unknown.toml", case("expect = 2.0\ncolour = \"red\"")),
        ("c_k_unused.toml", case("expect = 2.0\nk = 4")),
        ("c_d_nan.toml", case("expect = 2.0\nd = nan")),
        ("c_d_str.toml", case("expect = 2.0\nd = \"one\"")),
        ("c_d_inf.toml", case("expect = 2.0\nd = inf")),
        ("c_beta.toml", case("expect = 2.0\nbeta = 0.3")),
        ("c_x0nan.toml", case("expect = 2.0\nx0 = nan")),
        ("c_x0arr.toml", case("expect = 2.0\nx0 = [1, \"a\"]")),
        ("c_tend_on_stability.toml", case("expect = 2.0\nt_end = 5")),
        ("c_dup.toml", case("expect = 2.0\nexpect = 3.0")),
        ("c_fps_unused.toml", case("expect = 2.0\nfps = 60")),
        ("c_noovershoot_str.toml", case("expect = 2.0\nno_overshoot = \"yes\"")),
        ("c_rayleigh_one.toml", case("expect = 2.0\nrayleigh = [1]")),
        ("c_jac_unused.toml", case("expect = 2.0\njacobian = \"[[1]]\"")),
        ("c_tendneg.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = -1")),
        ("c_tendnan.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = nan")),
        ("c_tendzero.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = 0")),
        ("c_tendstr.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = \"long\"")),
        ("c_tendhuge.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = 1e300")),
        ("c_tend1e15.toml", case_with("rk4", "spring", "order-x", "expect = 4\nt_end = 1e15")),
        ("c_implicit1000.toml", case_with("tableau:t_implicit1000.toml", "damping", "simulated-stability", "expect = 2")),
        ("c_order_inf.toml", case_with("rk4", "spring", "order-x", "expect = inf")),
        ("c_order_word.toml", case_with("rk4", "spring", "order-x", "expect = \"unconditional\"")),
        ("c_stab_exact.toml", case_with("rk4", "spring", "stability", "expect = \"exact\"")),
        ("c_noeq.toml", "[[case]]\nname = \"x\"\nmethod = \"forward-euler\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_noname.toml", "[[case]]\nmethod = \"forward-euler\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_nomethod.toml", "[[case]]\nname = \"x\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_nocheck.toml", "[[case]]\nname = \"x\"\nmethod = \"forward-euler\"\nequation = \"damping\"\nexpect = 2\n".into()),
        ("c_badcheck.toml", case_with("forward-euler", "damping", "stabilty", "expect = 2")),
        ("c_nameint.toml", "[[case]]\nname = 1\nmethod = \"forward-euler\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_badmethod.toml", case_with("xnotesx", "damping", "stability", "expect = 2")),
        ("c_badeq.toml", case_with("forward-euler", "dampnig", "stability", "expect = 2")),
        ("c_tabmissing.toml", case_with("tableau:missing.toml", "damping", "stability", "expect = 2")),
        ("c_tabnan.toml", case_with("tableau:t_nan.toml", "damping", "stability", "expect = 2")),
        ("c_lambdastr.toml", "[[case]]\nname = \"x\"\nmethod = \"forward-euler\"\nequation = \"scalar\"\nlambda = \"abc\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_lambdaarr.toml", "[[case]]\nname = \"x\"\nmethod = \"forward-euler\"\nequation = \"scalar\"\nlambda = [1]\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_kmissing.toml", "[[case]]\nname = \"x\"\nmethod = \"symplectic-euler\"\nequation = \"system\"\nstiffness = \"missing.mtx\"\ncheck = \"stability-dt\"\nexpect = 2\n".into()),
        ("c_knonsquare.toml", "[[case]]\nname = \"x\"\nmethod = \"symplectic-euler\"\nequation = \"system\"\nstiffness = \"[[1,2]]\"\ncheck = \"stability-dt\"\nexpect = 2\n".into()),
        ("c_krange.toml", "[[case]]\nname = \"x\"\nmethod = \"symplectic-euler\"\nequation = \"system\"\nstiffness = \"m_range.mtx\"\ncheck = \"stability-dt\"\nexpect = 2\n".into()),
        ("c_kint.toml", "[[case]]\nname = \"x\"\nmethod = \"symplectic-euler\"\nequation = \"system\"\nstiffness = 5\ncheck = \"stability-dt\"\nexpect = 2\n".into()),
        ("c_betanan.toml", "[[case]]\nname = \"x\"\nmethod = \"newmark\"\nequation = \"spring\"\nbeta = nan\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_fpsnan.toml", case_with("rk4", "spring", "substeps-per-frame", "expect = 1\nfps = nan")),
        ("c_fpsneg.toml", case_with("rk4", "spring", "substeps-per-frame", "expect = 1\nfps = -60")),
        ("c_amplneg.toml", case_with("rk4", "spring", "substeps-per-frame", "expect = 1\namplitude_loss_per_second = -1")),
        ("c_toplevel.toml", format!("title = \"cases\"\n{}", case("expect = 2"))),
        ("c_single_table.toml", "[case]\nname = \"x\"\nmethod = \"forward-euler\"\nequation = \"damping\"\ncheck = \"stability\"\nexpect = 2\n".into()),
        ("c_case_int.toml", "case = 1\n".into()),
        ("c_comment_only.toml", "# nothing\n".into()),
        ("c_syntax.toml", "[[case]]\nname = \"x\n".into()),
        (
            "c_second_bad.toml",
            format!("{}{}", case("expect = 2"), case_with("rk4", "damping", "stability", "expect = \"sometimes\"")),
        ),
        ("c_subtable.toml", format!("{}[case.sub]\nx = 1\n", case("expect = 2"))),
        ("casedir/a.toml", case("expect = 2.0")),
        ("casedir/b.toml", case("expect = 2.0\ntol = -1")),
        ("notomldir/readme.txt", "not a case file\n".into()),
        // Baselines.
        ("bl_notjson.json", "not json\n".into()),
        ("bl_nocommand.json", "{\"teq\": \"0.1.0\"}\n".into()),
        ("bl_badcmd.json", "{\"command\": [\"limits\", \"--bogus\"]}\n".into()),
        ("bl_sweep.json", "{\"command\": [\"sweep\"]}\n".into()),
        ("bl_badmethod.json", "{\"command\": [\"limits\", \"-m\", \"xnotesx\"]}\n".into()),
        ("bl_cmdstr.json", "{\"command\": \"limits\"}\n".into()),
        ("bl_cmdnum.json", "{\"command\": [1, 2]}\n".into()),
        ("bl_check.json", "{\"command\": [\"check\", \"bl_ok.json\"]}\n".into()),
        (
            "bl_longmethod.json",
            format!("{{\"command\": [\"limits\", \"-m\", \"{}\"]}}\n", "x".repeat(1_000_000)),
        ),
        // Scenes.
        ("s_ok.toml", "fps = 60\nstiffest_k = 1e4\nlargest_d = 1\nvisible_k = 1\n[tolerances]\namplitude_loss_per_second = 0.05\n".into()),
        ("s_syntax.toml", "fps = \n".into()),
        ("s_unknown.toml", "fps = 60\nstiffest_k = 1e4\ncolour = \"red\"\n".into()),
        ("s_fps_str.toml", "fps = \"sixty\"\nstiffest_k = 1e4\n".into()),
        ("s_fps_neg.toml", "fps = -60\nstiffest_k = 1e4\n".into()),
        ("s_fps_nan.toml", "fps = nan\nstiffest_k = 1e4\n".into()),
        ("s_fps_zero.toml", "fps = 0\nstiffest_k = 1e4\n".into()),
        ("s_fps_huge.toml", "fps = 1e300\nstiffest_k = 1e4\n".into()),
        ("s_noeq.toml", "fps = 60\n".into()),
        ("s_k_neg.toml", "stiffest_k = -1\n".into()),
        ("s_k_nan.toml", "stiffest_k = nan\n".into()),
        ("s_k_inf.toml", "stiffest_k = inf\n".into()),
        ("s_k_huge.toml", "stiffest_k = 1e300\n".into()),
        ("s_k_tiny.toml", "stiffest_k = 1e-300\n".into()),
        ("s_d_neg.toml", "stiffest_k = 1\nlargest_d = -1\n".into()),
        ("s_methods_bad.toml", "stiffest_k = 1\nmethods = \"xnotesx\"\n".into()),
        ("s_tol_unknown.toml", "stiffest_k = 1\n[tolerances]\nloss = 0.1\n".into()),
        ("s_tol_neg.toml", "stiffest_k = 1\n[tolerances]\namplitude_loss_per_second = -0.1\n".into()),
        ("s_tol_bool.toml", "stiffest_k = 1\n[tolerances]\nno_overshoot = \"yes\"\n".into()),
        ("s_eq_name.toml", "[equation]\nname = \"sprnig\"\n".into()),
        ("s_eq_noname.toml", "[equation]\nk = 1\n".into()),
        ("s_eq_int_name.toml", "[equation]\nname = 3\n".into()),
        ("s_eq_missing_file.toml", "[equation]\nname = \"system\"\nstiffness = \"missing.mtx\"\n".into()),
        ("s_eq_bad_mtx.toml", "[equation]\nname = \"system\"\nstiffness = \"m_range.mtx\"\n".into()),
        ("s_eq_rayleigh3.toml", "[equation]\nname = \"system\"\nstiffness = \"[[1]]\"\nrayleigh = [1, 2, 3]\n".into()),
        ("s_eq_unknown.toml", "[equation]\nname = \"spring\"\nlambda = 1\n".into()),
        ("s_eq_k_on_system.toml", "[equation]\nname = \"system\"\nstiffness = \"[[1]]\"\nk = 4\n".into()),
        ("s_eq_and_k.toml", "stiffest_k = 1\n[equation]\nname = \"spring\"\n".into()),
        ("s_gravity_nan.toml", "stiffest_k = 1\ngravity = nan\n".into()),
        ("s_gravity_huge.toml", "stiffest_k = 1\ngravity = 1e300\n".into()),
    ];
    for dir in [
        "notes",
        "emptydir",
        "t_dir.toml",
        "s_dir.toml",
        "dir.png",
        "casedir",
        "notomldir",
    ] {
        std::fs::create_dir_all(d.join(dir)).unwrap();
    }
    for (name, body) in &text {
        std::fs::write(d.join(name), body).unwrap();
    }
    let binary = b"\xff\xfe\x00garbage\n";
    for name in ["binary.toml", "binary.csv", "binary.mtx"] {
        std::fs::write(d.join(name), binary).unwrap();
    }
    // A real baseline: the report of a quick `teq limits`.
    let out = super::teq()
        .args(["limits", "-m", "fe", "-e", "damping", "-f", "json"])
        .timeout(TIMEOUT)
        .output()
        .unwrap();
    std::fs::write(d.join("bl_ok.json"), &out.stdout).unwrap();
}
