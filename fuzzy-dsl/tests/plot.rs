//! `fuzzy_dsl::plot` and `fz plot`: every expected picture is written and well formed.

#![cfg(feature = "cli")]

use fuzzy_dsl::plot::{figures, write_figures, FigureKind, Format};
use fuzzy_dsl::System;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A fresh, empty directory under the system's temp dir, unique to this process and call.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "fz-plot-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn system(source: &str) -> System {
    let (mut model, _) = fuzzy_dsl::load("fixture.fz", source).expect("fixture is valid");
    model.systems.remove(0)
}

const TIPPER: &str = "system tipper {
    input service in [0, 10] = triangles(poor, good, excellent)
    input food    in [0, 10] {
        rancid    = trapezoid(0, 0, 1, 3)
        ok        = triangle(1, 5, 9)
        delicious = gaussian(10, 1.5)
    }
    output tip in [0, 30] default 15 = triangles(low, medium, high)
    table tip {
        food \\ service | poor   good   excellent
        rancid         | low    low    medium
        ok             | low    medium high
        delicious      | medium high   -
    }
}";

const ONE_INPUT: &str = "system heater {
    input temp in [0, 40] {
        cold = sigmoid(-0.5, 12)
        mild = bell(6, 2, 20)
        hot  = sigmoid(0.5, 28)
    }
    output power in [0, 100] = triangles(low, mid, high)
    if temp is cold then power is high
    if temp is mild then power is mid
    if temp is hot then power is low
}";

const SUGENO: &str = "system sugeno {
    input x in [-5, 5] = triangles(neg, zero, pos)
    input y in [0, 1]  = triangles(low, high)
    input z in [0, 2]  = triangles(small, big)
    output w in [-10, 10] {
        minus = constant(-8)
        nil   = singleton(0)
        slope = linear(1, 2, -0.5, 1)
    }
    defuzzifier = weighted_average
    if x is neg then w is minus
    if x is zero and z is small then w is nil
    if x is pos or y is high then w is slope
}";

/// The width and height recorded in a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 24, "too short for a PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG magic");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// Every figure of `sys` is in `dir` as PNG (of the figure's size) and SVG.
fn assert_all_written(sys: &System, dir: &Path, written: &[PathBuf]) {
    let figs = figures(sys);
    assert_eq!(written.len(), 2 * figs.len(), "{written:?}");
    for fig in &figs {
        let png = dir.join(format!("{}.png", fig.stem));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!(png_size(&bytes), fig.size, "{}", png.display());
        let svg_path = dir.join(format!("{}.svg", fig.stem));
        let svg = std::fs::read_to_string(&svg_path).unwrap_or_else(|e| panic!("{}: {e}", svg_path.display()));
        let head = svg.trim_start();
        assert!(
            head.starts_with("<svg") || head.starts_with("<?xml"),
            "{}",
            svg_path.display()
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{}", svg_path.display());
        let (w, h) = fig.size;
        assert!(svg.contains(&format!("width=\"{w}\"")) && svg.contains(&format!("height=\"{h}\"")));
        assert!(written.contains(&png) && written.contains(&svg_path));
    }
}

/// The contents of every `<text>` element of an SVG, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>'))
        .map(|(_, rest)| rest.split('<').next().unwrap_or("").trim().to_string())
        .collect()
}

fn stems(sys: &System) -> Vec<String> {
    figures(sys).into_iter().map(|f| f.stem).collect()
}

#[test]
fn self_tuning_gives_membership_both_surfaces_and_both_tables() {
    let source = std::fs::read_to_string(root().join("rules/self_tuning.fz")).expect("rules file");
    let sys = system(&source);
    assert_eq!(
        stems(&sys),
        [
            "self_tuning_membership",
            "self_tuning_u_surface",
            "self_tuning_alpha_surface",
            "self_tuning_u_table",
            "self_tuning_alpha_table",
        ]
    );
    let dir = scratch("self-tuning");
    let written = write_figures(&sys, &dir, &[Format::Png, Format::Svg]).expect("plots");
    assert_all_written(&sys, &dir, &written);
    // Term names end up in the SVG as text.
    let texts = svg_texts(&std::fs::read_to_string(dir.join("self_tuning_alpha_table.svg")).unwrap());
    // 7 column headers, 7 row headers and 49 full cells, plus title, subtitle and corner.
    assert_eq!(texts.len(), 3 + 7 + 7 + 49, "{texts:?}");
    assert_eq!(texts.iter().filter(|t| *t == "VB").count(), 14);
    let texts = svg_texts(&std::fs::read_to_string(dir.join("self_tuning_membership.svg")).unwrap());
    for term in ["NB", "NM", "NS", "Z", "PS", "PM", "PB", "VS", "SB", "MB", "VB"] {
        assert!(texts.iter().any(|t| t == term), "{term} is not labelled");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tipper_with_smooth_terms_and_an_empty_cell() {
    let sys = system(TIPPER);
    assert_eq!(
        stems(&sys),
        ["tipper_membership", "tipper_tip_surface", "tipper_tip_table"]
    );
    let dir = scratch("tipper");
    let written = write_figures(&sys, &dir, &[Format::Png, Format::Svg]).expect("plots");
    assert_all_written(&sys, &dir, &written);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_input_system_draws_a_curve() {
    let sys = system(ONE_INPUT);
    assert_eq!(stems(&sys), ["heater_membership", "heater_power_surface"]);
    let dir = scratch("one-input");
    let written = write_figures(&sys, &dir, &[Format::Png, Format::Svg]).expect("plots");
    assert_all_written(&sys, &dir, &written);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sugeno_system_with_three_inputs_plots() {
    let sys = system(SUGENO);
    let figs = figures(&sys);
    assert!(matches!(figs[1].kind, FigureKind::Surface { output: 0 }));
    let dir = scratch("sugeno");
    let written = write_figures(&sys, &dir, &[Format::Png, Format::Svg]).expect("plots");
    assert_all_written(&sys, &dir, &written);
    // The linear term is listed as a formula, the fixed third input is named.
    let mf = svg_texts(&std::fs::read_to_string(dir.join("sugeno_membership.svg")).unwrap());
    assert!(
        mf.iter().any(|t| t == "slope = x + 2·y − 0.5·z + 1   (linear)"),
        "{mf:?}"
    );
    let surface = svg_texts(&std::fs::read_to_string(dir.join("sugeno_w_surface.svg")).unwrap());
    assert!(surface.iter().any(|t| t == "at z = 1"), "{surface:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn only_the_formats_asked_for_are_written() {
    let sys = system(TIPPER);
    let dir = scratch("svg-only");
    let written = write_figures(&sys, &dir, &[Format::Svg]).expect("plots");
    assert_eq!(written.len(), 3);
    assert!(written.iter().all(|p| p.extension().is_some_and(|e| e == "svg")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fz_plot_writes_into_the_out_dir_and_lists_the_files() {
    let dir = scratch("cli");
    let out = dir.join("pictures");
    let result = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["plot", "rules/self_tuning.fz", "--out"])
        .arg(&out)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("fz runs");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .expect("out dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = ["membership", "u_surface", "alpha_surface", "u_table", "alpha_table"]
        .iter()
        .flat_map(|s| ["png", "svg"].map(|e| format!("self_tuning_{s}.{e}")))
        .collect();
    expected.sort();
    assert_eq!(names, expected);
    for name in &names {
        assert!(stderr.contains(name.as_str()), "{name} not reported: {stderr}");
        assert!(std::fs::metadata(out.join(name)).unwrap().len() > 0);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fz_plot_rejects_an_unknown_system() {
    let dir = scratch("cli-bad");
    let result = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["plot", "rules/self_tuning.fz", "--system", "nope", "--out"])
        .arg(&dir)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("fz runs");
    assert_eq!(result.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&result.stderr).contains("no system `nope`"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fz_plot_format_png_writes_only_pngs() {
    let dir = scratch("cli-png");
    let result = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["plot", "rules/self_tuning.fz", "--format", "png", "--out"])
        .arg(&dir)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("fz runs");
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("out dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 5, "{names:?}");
    assert!(names.iter().all(|n| n.ends_with(".png")), "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
