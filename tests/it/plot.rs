//! Figures through the command line: valid PNGs (decoded: size, data drawn, text drawn) and
//! SVGs (parsed, legend entries present), marked blow-ups, and no half-written files.

use std::path::{Path, PathBuf};

use super::teq;

/// (width, height, rgba) of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgba: Vec<u8> = buf[..info.buffer_size()]
        .chunks(channels)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    (info.width, info.height, rgba)
}

/// Fraction of pixels in a rectangle (fractions of the image) that are not white.
fn ink(img: &(u32, u32, Vec<u8>), x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    let (w, h, px) = img;
    let (mut n, mut dark) = (0, 0);
    for y in (y0 * *h as f64) as u32..(y1 * *h as f64) as u32 {
        for x in (x0 * *w as f64) as u32..(x1 * *w as f64) as u32 {
            let i = 4 * (y * w + x) as usize;
            n += 1;
            if px[i] < 200 || px[i + 1] < 200 || px[i + 2] < 200 {
                dark += 1;
            }
        }
    }
    dark as f64 / n as f64
}

fn svg_texts(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("valid SVG");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n")
}

const KINDS: [(&str, &[&str]); 5] = [
    (
        "trajectory",
        &[
            "-m",
            "forward-euler,rk4",
            "-e",
            "spring",
            "--dt",
            "0.3",
            "--velocity",
        ],
    ),
    ("convergence", &["-m", "forward-euler,rk4", "-e", "spring"]),
    (
        "amplification",
        &["-m", "forward-euler,rk4", "-e", "spring", "--points", "60"],
    ),
    (
        "region",
        &["-m", "forward-euler,rk4", "-e", "spring", "--points", "40"],
    ),
    (
        "region",
        &["-m", "forward-euler,rk4", "-e", "scalar", "--points", "40"],
    ),
];

fn render(dir: &Path, kind: &str, args: &[&str], ext: &str) -> PathBuf {
    let p = dir.join(format!("{kind}-{}.{ext}", args.join("").len()));
    teq()
        .arg("plot")
        .arg(kind)
        .args(args)
        .args(["--width", "900", "--height", "600", "-o"])
        .arg(&p)
        .assert()
        .success();
    p
}

#[test]
fn every_kind_renders_a_valid_png() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, args) in KINDS {
        let img = decode(&render(dir.path(), kind, args, "png"));
        assert_eq!((img.0, img.1), (900, 600), "{kind}");
        // Data inside the plot area, and the title drawn as text at the top.
        assert!(
            ink(&img, 0.1, 0.7, 0.15, 0.85) > 0.01,
            "{kind}: plot area is empty"
        );
        assert!(
            ink(&img, 0.2, 0.8, 0.0, 0.04) > 0.005,
            "{kind}: no title text"
        );
        // The legend column carries the method names.
        assert!(ink(&img, 0.76, 1.0, 0.0, 0.3) > 0.005, "{kind}: no legend");
    }
}

#[test]
fn every_kind_renders_a_valid_svg_with_its_legend() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, args) in KINDS {
        // Legend entries (panel captions for region maps) name both methods.
        let texts = svg_texts(&render(dir.path(), kind, args, "svg"));
        assert!(
            texts.contains("forward-euler") && texts.contains("rk4"),
            "{kind}: {texts}"
        );
    }
}

#[test]
fn blow_ups_are_marked_not_clamped() {
    let dir = tempfile::tempdir().unwrap();
    // Forward Euler on the spring grows at every step: the curve leaves the plot, and says so.
    let p = dir.path().join("t.svg");
    teq()
        .args([
            "plot",
            "trajectory",
            "-m",
            "forward-euler",
            "--dt",
            "0.9",
            "--t-end",
            "40",
            "-o",
        ])
        .arg(&p)
        .assert()
        .success();
    assert!(svg_texts(&p).contains("leaves the plot at t ="));
    // Every run blows up: the legend says so rather than drawing nothing silently.
    let p = dir.path().join("c.svg");
    teq()
        .args([
            "plot",
            "convergence",
            "-m",
            "forward-euler",
            "--dt",
            "3:10",
            "--t-end",
            "30000",
            "-o",
        ])
        .arg(&p)
        .assert()
        .success();
    assert!(
        svg_texts(&p).contains("blew up at every dt"),
        "{}",
        svg_texts(&p)
    );
}

#[test]
fn a_failed_plot_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let bad_ext = dir.path().join("figure.jpg");
    teq()
        .args(["plot", "trajectory", "-o"])
        .arg(&bad_ext)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("FILE.png or FILE.svg"));
    teq()
        .args(["plot", "trajectory", "-o", "/no/such/dir/f.png"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("/no/such/dir/f.png"));
    teq()
        .args(["plot", "amplification", "-e", "damping", "-o"])
        .arg(dir.path().join("a.png"))
        .assert()
        .code(2);
    teq()
        .args([
            "plot",
            "region",
            "-m",
            "symplectic-euler",
            "-e",
            "scalar",
            "-o",
        ])
        .arg(dir.path().join("r.png"))
        .assert()
        .code(2);
    teq()
        .args(["plot", "trajectory", "--width", "5", "-o"])
        .arg(dir.path().join("w.png"))
        .assert()
        .code(2);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "a failed plot left a file behind"
    );
}

fn tableau(name: &str) -> String {
    format!(
        "tableau:{}/cases/tableaux/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The files left in a folder.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn an_svg_title_with_control_characters_and_markup_is_valid_xml() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.svg");
    let title = "a <b> & \"c\" 'd'\u{1}\u{7}\u{1b}[31m\ttab\nline \u{FFFF}";
    teq()
        .args(["plot", "trajectory", "-m", "rk4", "--title", title, "-o"])
        .arg(&p)
        .assert()
        .success();
    let text = std::fs::read_to_string(&p).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("valid XML");
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect();
    assert!(
        texts.iter().any(|t| t.contains("a <b> & \"c\" 'd'")),
        "{texts:?}"
    );
    // The shipped font is named: every text asks for DejaVu Sans first.
    assert!(
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .all(|n| n
                .attribute("font-family")
                .is_some_and(|f| f.starts_with("DejaVu Sans")))
    );
    assert!(text.contains("@font-face"));
}

#[test]
fn coincident_methods_differ_in_colour_dash_and_marker_and_are_named_together() {
    let styles = teq::report::plot::style::series_styles(
        &[
            "trapezoidal",
            "newmark",
            "implicit-compromise",
            "rk3",
            "tvd-rk3",
        ],
        &[],
    );
    for i in 0..styles.len() {
        for j in 0..i {
            assert_ne!(styles[i].color, styles[j].color, "{i} {j}");
            assert!(
                styles[i].dash != styles[j].dash && styles[i].marker != styles[j].marker,
                "{i} {j}"
            );
        }
    }
    // On the spring the trapezoidal rule, Newmark and the compromise have one amplification
    // curve; the legend says so.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.svg");
    teq()
        .args([
            "plot",
            "amplification",
            "-m",
            "trapezoidal,newmark,implicit-compromise,rk4",
            "--points",
            "80",
            "-o",
        ])
        .arg(&p)
        .assert()
        .success();
    // (The legend wraps its labels to its column: lines join with a space.)
    let texts = svg_texts(&p)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        texts.contains("trapezoidal (= newmark, implicit-compromise)"),
        "{texts}"
    );
}

#[test]
fn a_user_tableau_never_takes_a_built_in_colour() {
    let builtin = teq::report::plot::style::builtin_colors();
    let c = teq::report::plot::style::series_colors(&["forward-euler", "ssprk54"], &[false, true]);
    assert!(!builtin.contains(&c[1]));
}

#[test]
fn inputs_a_kind_ignores_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (&["region", "-e", "drag"][..], "drag"),
        (&["region", "--dt", "0.1"][..], "--dt"),
        (&["region", "--k", "4"][..], "--k"),
        (&["trajectory", "--window", "0:1,0:1"][..], "--window"),
        (&["convergence", "--velocity"][..], "--velocity"),
        (&["amplification", "--no-timings"][..], "--no-timings"),
        (&["work", "--velocity"][..], "--velocity"),
        (&["work", "--no-timings", "--cost", "time"][..], "--cost"),
    ] {
        teq()
            .arg("plot")
            .args(args)
            .arg("-o")
            .arg(dir.path().join("x.png"))
            .assert()
            .code(2)
            .stderr(predicates::str::contains(says));
    }
    assert!(files(dir.path()).is_empty());
}

#[test]
fn the_region_window_fits_ssprk54_and_its_limit() {
    // SSPRK(5,4) is stable on the real axis to -5.33: the fitted window holds it, with equal
    // scales on both axes.
    let eq = teq::analysis::figures::Plane::Complex;
    let m = teq::methods::Method::from_name(
        &tableau("ssprk54.toml"),
        &teq::methods::MethodOptions::default(),
    )
    .unwrap();
    let features =
        teq::analysis::figures::region_extent(std::slice::from_ref(&m), eq, 1e3).unwrap();
    let aspect = teq::report::plot::panel_aspect(1600, 1000, 1);
    let w = teq::report::plot::fit_window(eq, &features, aspect);
    assert!(w.x.0 < -5.33 - 0.2 && w.x.1 > 0.0, "{w:?}");
    assert!(w.y.0 < -3.2 && w.y.1 > 3.2, "{w:?}");
    let ratio = (w.x.1 - w.x.0) / (w.y.1 - w.y.0);
    assert!((ratio - aspect).abs() < 1e-9 * aspect, "{ratio} {aspect}");
    // And through the command line, with the limit named in its panel.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("r.svg");
    teq()
        .args(["plot", "region", "-e", "scalar", "--points", "60", "-m"])
        .arg(tableau("ssprk54.toml"))
        .arg("-o")
        .arg(&p)
        .assert()
        .success();
    assert!(
        svg_texts(&p).contains("stable to −5.331"),
        "{}",
        svg_texts(&p)
    );
    // A window given by hand is taken as given, and a bad one refused by name.
    teq()
        .args([
            "plot",
            "region",
            "-e",
            "scalar",
            "--window",
            "-8:1,-4:4",
            "--points",
            "20",
            "-o",
        ])
        .arg(dir.path().join("w.png"))
        .assert()
        .success();
    teq()
        .args([
            "plot",
            "region",
            "-e",
            "scalar",
            "--window",
            "1:-8,-4:4",
            "-o",
        ])
        .arg(dir.path().join("bad.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--window"));
    assert!(!dir.path().join("bad.png").exists());
}

#[test]
fn a_work_plot_renders_for_the_spring_without_timings_and_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let draw = |name: &str| {
        let p = dir.path().join(name);
        teq()
            .args([
                "plot",
                "work",
                "-m",
                "forward-euler,symplectic-euler,rk4",
                "-e",
                "spring",
                "--no-timings",
                "--points",
                "6",
                "--width",
                "900",
                "--height",
                "600",
                "-o",
            ])
            .arg(&p)
            .assert()
            .success();
        p
    };
    let (a, b) = (draw("a.png"), draw("b.png"));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let img = decode(&a);
    assert_eq!((img.0, img.1), (900, 600));
    assert!(ink(&img, 0.1, 0.7, 0.15, 0.85) > 0.01, "plot area is empty");
    assert!(ink(&img, 0.76, 1.0, 0.0, 0.3) > 0.005, "no legend");
    let s = draw("c.svg");
    let texts = svg_texts(&s);
    for want in [
        "forward-euler",
        "symplectic-euler",
        "rk4",
        "against force evaluations",
        "Pareto front",
        "on the front: 6 of 6 runs",
    ] {
        assert!(texts.contains(want), "{want}: {texts}");
    }
    // No time panel without timings.
    assert!(!texts.contains("against wall time"), "{texts}");
}

#[test]
fn a_failed_or_refused_plot_leaves_no_file_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let old = dir.path().join("old.png");
    std::fs::write(&old, b"old").unwrap();
    // Refused after the file was opened (the equation has no period): the old file stays.
    teq()
        .args(["plot", "amplification", "-e", "damping", "--d", "3", "-o"])
        .arg(&old)
        .assert()
        .code(2);
    assert_eq!(std::fs::read(&old).unwrap(), b"old");
    // Over the budget: refused with the estimate in the message.
    teq()
        .args(["plot", "region", "--points", "5000", "-o"])
        .arg(dir.path().join("big.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("over the budget"))
        .stderr(predicates::str::contains("5000^2"));
    teq()
        .args(["plot", "convergence", "--dt", "1e-9:1", "-o"])
        .arg(dir.path().join("steps.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("over the budget"));
    teq()
        .args(["plot", "amplification", "--dt", "1e-300:1e300", "-o"])
        .arg(dir.path().join("decades.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("24 decades"));
    assert_eq!(files(dir.path()), vec!["old.png".to_string()]);
}

#[test]
fn fonts_scale_with_the_figure() {
    // The title is drawn larger in a larger figure (its ink in the top band grows).
    let dir = tempfile::tempdir().unwrap();
    let mut heights = vec![];
    for (w, h) in [(800, 500), (1600, 1000)] {
        let p = dir.path().join(format!("f{w}.png"));
        teq()
            .args(["plot", "trajectory", "-m", "rk4", "--title", "TITLE"])
            .args(["--width", &w.to_string(), "--height", &h.to_string(), "-o"])
            .arg(&p)
            .assert()
            .success();
        let img = decode(&p);
        // Rows of the top tenth with dark pixels: the title's height.
        let (iw, ih, px) = &img;
        let rows = (0..ih / 10)
            .filter(|y| {
                (0..*iw).any(|x| {
                    let i = 4 * (y * iw + x) as usize;
                    px[i] < 100 && px[i + 1] < 100 && px[i + 2] < 100
                })
            })
            .count();
        heights.push(rows);
    }
    assert!(heights[1] as f64 > 1.6 * heights[0] as f64, "{heights:?}");
}

/// A region map of a system draws its modes at the step as points, and counts those outside
/// each method's stable set: on an undamped fixed chain of n masses (omega_j = 2 sin(j pi /
/// (2 (n + 1)))), symplectic Euler is stable for dt omega < 2 and RK4 for dt omega < 2 sqrt 2,
/// so at dt = 1.5 the closed form counts the modes with omega_j >= 2 / 1.5 and >= 2 sqrt 2 / 1.5.
#[test]
fn a_system_region_map_marks_the_modes_outside_the_stable_set() {
    use teq::analysis::figures::{Cell, Plane, Scene, scene_cells};
    use teq::equations::{AnyEquation, Params, Value};
    use teq::methods::{Method, MethodOptions};
    let n = 10;
    let dt = 1.5;
    let mut p = Params::default();
    p.set(
        "stiffness",
        Value::Matrix(teq::input::parse_matrix("--stiffness", &super::fixed_chain(n)).unwrap()),
    );
    let eq = AnyEquation::from_name("system", &p).unwrap();
    let scene = Scene::of(&eq, Plane::SecondOrder, dt).unwrap();
    assert_eq!(scene.points.len(), n);
    let omega = |j: usize| 2.0 * (j as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
    for (j, &(x, y, count)) in scene.points.iter().enumerate() {
        assert!((x - dt * omega(j + 1)).abs() < 1e-12, "mode {j}: {x}");
        assert_eq!((y, count), (0.0, 1));
    }
    let methods: Vec<Method> = ["symplectic-euler", "rk4"]
        .iter()
        .map(|m| Method::from_name(m, &MethodOptions::default()).unwrap())
        .collect();
    let cells = scene_cells(&methods, Plane::SecondOrder, &scene).unwrap();
    for (k, limit) in [2.0, 2.0 * 2f64.sqrt()].iter().enumerate() {
        let measured = cells[k].iter().filter(|c| **c == Cell::Unstable).count();
        let theory = (1..=n).filter(|&j| dt * omega(j) >= *limit).count();
        assert_eq!(measured, theory, "{}", methods[k].name);
        assert!(theory > 0 && theory < n);
    }
    // The figure says so above each panel.
    let dir = tempfile::tempdir().unwrap();
    let chain = super::fixed_chain(n);
    let out = teq()
        .args([
            "plot",
            "region",
            "-m",
            "symplectic-euler,rk4",
            "-e",
            "system",
            "--stiffness",
            &chain,
            "--dt",
            "1.5",
            "--points",
            "40",
            "-o",
            "r.svg",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let texts = svg_texts(&dir.path().join("r.svg"));
    let se = (1..=n).filter(|&j| dt * omega(j) >= 2.0).count();
    assert!(
        texts.contains(&format!("{se} of {n} modes outside the stable set")),
        "{texts}"
    );
    // A system's region takes its matrices and a step; not a trajectory's end.
    let out = teq()
        .args([
            "plot",
            "region",
            "-e",
            "system",
            "--stiffness",
            &chain,
            "--t-end",
            "3",
            "-o",
            "x.svg",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--t-end"));
    let out = teq()
        .args([
            "plot",
            "region",
            "-e",
            "system",
            "--stiffness",
            &chain,
            "--dt",
            "0.1",
            "--fps",
            "30",
            "-o",
            "x.svg",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("x.svg").exists());
}

/// `teq plot work` takes `teq work`'s `--max-steps` (a scene at scale is over the default
/// budget); the other figures, whose budgets are fixed, refuse it by name.
#[test]
fn a_work_figure_takes_the_budget_of_teq_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.png");
    let work = |budget: &str| {
        let mut cmd = teq();
        cmd.args(["plot", "work", "-e", "spring", "--no-timings"])
            .args(["--points", "3", "--max-steps", budget, "-o"])
            .arg(&out);
        cmd
    };
    work("1")
        .assert()
        .code(2)
        .stderr(predicates::str::contains("over the budget of 1.0e0"));
    assert!(!out.exists());
    work("1e9").assert().success();
    assert!(out.exists());
    teq()
        .args(["plot", "trajectory", "--max-steps", "1e9", "-o"])
        .arg(dir.path().join("t.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--max-steps"));
    teq()
        .args(["plot", "work", "--max-steps", "0", "-o"])
        .arg(dir.path().join("z.png"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--max-steps"));
}
