//! `fz`: check, evaluate, print, plot and convert fuzzy systems (`.fz`, MATLAB `.fis`,
//! IEC 61131-7 `.fcl`, fuzzylite `.fll`; the format is chosen by the file's extension).

use clap::{Parser, Subcommand};
use fuzzy_dsl::diagnostic::Diagnostics;
use fuzzy_dsl::interop::{self, Format, ImportOptions};
use fuzzy_dsl::{interpret, show, Model, System};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fz",
    version,
    about = "Check, evaluate, print, plot and convert fuzzy-logic systems (.fz, .fis, .fcl, .fll)"
)]
struct Cli {
    /// Read .fis files with the source tool's own sampled defuzzification (MATLAB: 101
    /// points including both bounds) instead of the exact centroid.
    #[arg(long, global = true)]
    native_sampling: bool,
    /// Print every diagnostic; by default at most 10 of each kind are printed, then a count.
    #[arg(long, global = true)]
    all_diagnostics: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Report every error and warning; exit 1 if any file has an error.
    Check {
        /// The files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Evaluate a system: a CSV table (a file or stdin; header = input names) → CSV on
    /// stdout, or one point.
    Eval {
        /// The file holding the system.
        file: PathBuf,
        /// The system to evaluate (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// Evaluate at one point instead of reading a table, e.g. `--at e=0.3,de=-0.5`.
        #[arg(long)]
        at: Option<String>,
        /// The CSV table of inputs (header = input names); standard input when absent or `-`.
        input: Option<PathBuf>,
    },
    /// Convert between .fz, .fis, .fcl and .fll (by extension); refuses what the target cannot express.
    Convert {
        /// The file to read.
        input: PathBuf,
        /// The file to write (`-` for standard output, as .fz).
        output: PathBuf,
    },
    /// Print the checked model back as .fz text, rule tables as grids.
    Show {
        /// The file to print.
        file: PathBuf,
    },
    /// What changed between two versions of a rule file: structure in words, and per output
    /// the largest |Δ| over the input space and where. Exit 1 when the behaviour differs.
    /// Usable as a git difftool (`fz diff $LOCAL $REMOTE`) and as a git diff driver (the 7
    /// arguments git passes); `REV:PATH` reads a revision with `git show`.
    Diff {
        /// OLD NEW, or git's 7 diff-driver arguments (path old-file old-hex old-mode new-file new-hex new-mode).
        #[arg(required = true, num_args = 2..=7)]
        files: Vec<String>,
    },
    /// What happens at one point, as MATLAB's rule viewer shows it: memberships, the rules
    /// that fire and their strengths, implied and aggregated sets, the crisp outputs.
    Trace {
        /// The file holding the system.
        file: PathBuf,
        /// The system to trace (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// The point, e.g. `--at e=0.3,de=-0.1`.
        #[arg(long)]
        at: String,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Check the properties and examples written in the files' `properties { ... }` blocks;
    /// exit 1 if any fails (each failure located at its property).
    Test {
        /// The files to test.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Draw membership functions, control surfaces and rule tables as PNG and SVG.
    Plot {
        /// The file holding the system.
        file: PathBuf,
        /// The system to draw (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// Where to write the pictures (created if missing).
        #[arg(long, default_value = "plots")]
        out: PathBuf,
        /// Only this format (repeatable); both PNG and SVG by default.
        #[arg(long, value_enum)]
        format: Vec<PlotFormat>,
    },
    /// Lay out .fz files canonically (aligned tables, comments kept); in place, or stdin to
    /// stdout when no file (or `-`) is given.
    Fmt {
        /// Change nothing: print a diff for each file that is not formatted, exit 1 if any.
        #[arg(long)]
        check: bool,
        /// The files to format.
        files: Vec<PathBuf>,
    },
    /// Run the language server on stdin/stdout (for editors).
    #[cfg(feature = "lsp")]
    Lsp,
    /// Generate code for another language (`fz emit c FILE --out DIR`).
    #[command(subcommand)]
    Emit(EmitTarget),
}

#[derive(Subcommand)]
enum EmitTarget {
    /// Dependency-free C99: `S.h` and `S.c` per system (suffixed for f32 and fixed point).
    C {
        /// The file holding the systems.
        file: PathBuf,
        /// Where to write the files (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Only this system (all of the file's by default).
        #[arg(long)]
        system: Option<String>,
        /// Number type (repeatable): f64 (default), f32, q15, q31.
        #[arg(long, value_enum)]
        number: Vec<NumberArg>,
    },
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum NumberArg {
    F64,
    F32,
    Q15,
    Q31,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PlotFormat {
    Png,
    Svg,
}

/// A failure of the command itself (not a diagnostic in a file).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
enum CliError {
    #[error("cannot read {path}: {source}")]
    Read { path: String, source: io::Error },
    #[error(transparent)]
    Export(#[from] interop::ExportError),
    #[error("{path} has errors")]
    #[diagnostic(help("run `fz check {path}` to see them"))]
    Invalid { path: String },
    #[error("{0}")]
    Usage(String),
    #[error("the input table, {0}")]
    Csv(fuzzy_dsl::batch::CsvError),
    #[error("writing the output failed: {0}")]
    Write(#[from] io::Error),
    #[error(transparent)]
    Plot(#[from] fuzzy_dsl::plot::PlotError),
    #[error(transparent)]
    EmitC(#[from] fuzzy_dsl::emit_c::EmitCError),
}

/// At most this many diagnostics of one kind are printed unless `--all-diagnostics`.
const SHOWN_PER_KIND: usize = fuzzy_dsl::report::SHOWN_PER_KIND;

/// Set once from `--all-diagnostics`.
static ALL_DIAGNOSTICS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn main() -> ExitCode {
    let cli = Cli::parse();
    ALL_DIAGNOSTICS.store(cli.all_diagnostics, std::sync::atomic::Ordering::Relaxed);
    let opts = ImportOptions {
        native_sampling: cli.native_sampling,
    };
    let result = match cli.command {
        Command::Check { files } => return check(&files, opts),
        Command::Test { files } => return test(&files, opts),
        Command::Diff { files } => return diff(&files, opts),
        Command::Eval {
            file,
            system,
            at,
            input,
        } => eval(&file, system.as_deref(), at.as_deref(), input.as_deref(), opts),
        Command::Convert { input, output } => convert(&input, &output, opts),
        Command::Show { file } => show_file(&file, opts),
        Command::Trace { file, system, at, json } => trace(&file, system.as_deref(), &at, json, opts),
        Command::Plot {
            file,
            system,
            out,
            format,
        } => plot(&file, system.as_deref(), &out, &format, opts),
        Command::Emit(EmitTarget::C {
            file,
            out,
            system,
            number,
        }) => emit_c(&file, &out, system.as_deref(), &number, opts),
        Command::Fmt { check, files } => return fmt_files(&files, check),
        #[cfg(feature = "lsp")]
        Command::Lsp => fuzzy_dsl::lsp::run_stdio().map_err(|e| CliError::Usage(e.to_string())),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{:?}", miette::Report::new(e));
            ExitCode::from(1)
        }
    }
}

/// Print `ds` to stderr: buffered, at most a few diagnostics of each kind unless
/// `--all-diagnostics` (see `fuzzy_dsl::report`).
fn print_diagnostics(ds: &Diagnostics) {
    let all = ALL_DIAGNOSTICS.load(std::sync::atomic::Ordering::Relaxed);
    let cap = if all { usize::MAX } else { SHOWN_PER_KIND };
    let stderr = io::stderr();
    let mut w = io::BufWriter::new(stderr.lock());
    // A failed write to stderr leaves nothing better to report it to.
    let _ = fuzzy_dsl::report::write_diagnostics(&mut w, ds, cap).and_then(|()| w.flush());
}

/// Read and check one file (any format, by extension), printing its diagnostics.
fn load(path: &Path, opts: ImportOptions) -> Result<Model, CliError> {
    let name = path.display().to_string();
    let bytes = fuzzy_dsl::limits::read_source(path).map_err(|source| CliError::Read {
        path: name.clone(),
        source,
    })?;
    match interop::load_path(&name, &bytes, opts) {
        Ok((model, warnings)) => {
            print_diagnostics(&warnings);
            Ok(model)
        }
        Err(errors) => {
            print_diagnostics(&errors);
            Err(CliError::Invalid { path: name })
        }
    }
}

fn check(files: &[PathBuf], opts: ImportOptions) -> ExitCode {
    let mut failed = 0;
    for f in files {
        let name = f.display().to_string();
        let bytes = match fuzzy_dsl::limits::read_source(f) {
            Ok(b) => b,
            Err(source) => {
                eprintln!("{:?}", miette::Report::new(CliError::Read { path: name, source }));
                failed += 1;
                continue;
            }
        };
        let (errors, warnings) = match interop::load_path(&name, &bytes, opts) {
            Ok((_, w)) => {
                print_diagnostics(&w);
                (0, w.items.len())
            }
            Err(ds) => {
                print_diagnostics(&ds);
                (ds.error_count(), ds.items.len() - ds.error_count())
            }
        };
        failed += usize::from(errors > 0);
        eprintln!("{name}: {errors} error(s), {warnings} warning(s)");
    }
    if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Read a file, or `REV:PATH` through `git show` when no such file exists.
fn read_version(spec: &str) -> Result<(String, Vec<u8>), CliError> {
    if let Ok(bytes) = std::fs::read(spec) {
        return Ok((spec.to_string(), bytes));
    }
    if let Some((_, path)) = spec.split_once(':') {
        let out = std::process::Command::new("git").args(["show", spec]).output();
        if let Ok(out) = out {
            if out.status.success() {
                return Ok((path.to_string(), out.stdout));
            }
        }
    }
    Err(CliError::Read {
        path: spec.to_string(),
        source: io::Error::new(io::ErrorKind::NotFound, "no such file (nor a git revision REV:PATH)"),
    })
}

/// `fz diff`: exit 0 without a behaviour change, 1 with one, 2 when a file cannot be read.
fn diff(files: &[String], opts: ImportOptions) -> ExitCode {
    let (old, new, shown) = match files.len() {
        2 => (files[0].as_str(), files[1].as_str(), None),
        7 => (files[1].as_str(), files[4].as_str(), Some(files[0].as_str())),
        _ => {
            eprintln!("fz diff takes OLD NEW (or the 7 arguments of a git diff driver)");
            return ExitCode::from(2);
        }
    };
    let load_one = |spec: &str, display: &str| -> Result<Model, CliError> {
        let (path, bytes) = read_version(spec)?;
        // A git driver's temporary file has no extension: name it after the real path.
        let name = if Format::from_path(Path::new(&path)).is_none() && !path.ends_with(".fz") {
            display.to_string()
        } else {
            path
        };
        match interop::load_path(&name, &bytes, opts) {
            Ok((m, _)) => Ok(m),
            Err(errors) => {
                print_diagnostics(&errors);
                Err(CliError::Invalid { path: name })
            }
        }
    };
    let shown_old = shown.unwrap_or(old);
    let shown_new = shown.unwrap_or(new);
    let (mo, mn) = match (load_one(old, shown_old), load_one(new, shown_new)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("{:?}", miette::Report::new(e));
            return ExitCode::from(2);
        }
    };
    let report = fuzzy_dsl::diff::diff(&mo, &mn);
    let inputs_of = |name: &str| -> Vec<String> {
        mn.system(name)
            .map(|s| s.inputs.iter().map(|v| v.name.clone()).collect())
            .unwrap_or_default()
    };
    print!("{}", report.text(shown_old, shown_new, inputs_of));
    if report.behaviour_differs() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// `fz test`: every property of every file, with how it was checked.
fn test(files: &[PathBuf], opts: ImportOptions) -> ExitCode {
    use fuzzy_dsl::properties::{check_all, collect, TEST_BUDGET};
    let mut failed = 0usize;
    for f in files {
        let name = f.display().to_string();
        let model = match load(f, opts) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{:?}", miette::Report::new(e));
                failed += 1;
                continue;
            }
        };
        let text = std::fs::read_to_string(f).unwrap_or_default();
        let file = fuzzy_dsl::diagnostic::SourceFile::new(&name, &text);
        let props = collect(&file, &model);
        let (outcomes, errors) = check_all(&file, &model, &props, TEST_BUDGET);
        let mut out = io::stdout().lock();
        for (p, o) in props.iter().zip(&outcomes) {
            let (line, _) = file.line_col(p.span.start);
            let verdict = if o.passed { "ok  " } else { "FAIL" };
            let _ = writeln!(out, "{verdict} {name}:{line}  {}  ({})", p.text, o.method.text());
        }
        print_diagnostics(&errors);
        let bad = outcomes.iter().filter(|o| !o.passed).count();
        failed += usize::from(bad > 0);
        let _ = writeln!(
            out,
            "{name}: {} properties, {} passed, {bad} failed",
            props.len(),
            props.len() - bad
        );
    }
    if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// The system `name` (the only one when `None`) for the command `fz cmd`; a tree's name is
/// refused, naming its members (only `fz eval` evaluates trees).
fn pick_system<'m>(model: &'m Model, name: Option<&str>, cmd: &str) -> Result<&'m System, CliError> {
    let names = || {
        let mut s = model
            .systems
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        if !model.trees.is_empty() {
            let trees: Vec<&str> = model.trees.iter().map(|t| t.name.as_str()).collect();
            s.push_str(&format!("; trees: {}", trees.join(", ")));
        }
        s
    };
    if let Some(t) = name.and_then(|n| model.tree(n)) {
        return Err(CliError::Usage(format!(
            "`{}` is a tree of systems ({}): `fz {cmd}` takes one system, so give one of them with --system{}",
            t.name,
            t.member_names(model).join(", "),
            if cmd == "eval" {
                ""
            } else {
                " (`fz eval --system TREE` evaluates the tree)"
            }
        )));
    }
    match name {
        Some(n) => model
            .system(n)
            .ok_or_else(|| CliError::Usage(format!("no system `{n}` in the file (it has: {})", names()))),
        None if model.systems.len() == 1 => Ok(&model.systems[0]),
        None => Err(CliError::Usage(format!(
            "the file has several systems ({}); choose one with --system",
            names()
        ))),
    }
}

fn eval(
    path: &Path,
    system: Option<&str>,
    at: Option<&str>,
    input: Option<&Path>,
    opts: ImportOptions,
) -> Result<(), CliError> {
    let model = load(path, opts)?;
    if let Some(tree) = system.and_then(|n| model.tree(n)) {
        let ins: Vec<&str> = tree.inputs.iter().map(|v| v.name.as_str()).collect();
        let outs: Vec<&str> = tree.outputs.iter().map(|o| o.name.as_str()).collect();
        return eval_run(
            EvalTarget {
                owner: &tree.name,
                ins: &ins,
                outs: &outs,
            },
            at,
            input,
            |point| interpret::evaluate_tree(&model, tree, point).map_err(|e| e.to_string()),
            |rows, buf| fuzzy_dsl::batch::eval_csv_tree(&model, tree, rows, buf),
        );
    }
    let sys = pick_system(&model, system, "eval")?;
    let ins: Vec<&str> = sys.inputs.iter().map(|v| v.name.as_str()).collect();
    let outs: Vec<&str> = sys.outputs.iter().map(|o| o.var.name.as_str()).collect();
    eval_run(
        EvalTarget {
            owner: &sys.name,
            ins: &ins,
            outs: &outs,
        },
        at,
        input,
        |point| interpret::evaluate(sys, point).map_err(|e| e.to_string()),
        |rows, buf| fuzzy_dsl::batch::eval_csv(sys, rows, buf),
    )
}

/// What `fz eval` evaluates (a system or a tree): its name and the names of its inputs
/// and outputs, in order.
struct EvalTarget<'a> {
    owner: &'a str,
    ins: &'a [&'a str],
    outs: &'a [&'a str],
}

/// `fz eval` of one point (`--at`: a header and one row) or of a CSV table (a file, or
/// stdin for `-` or none), with `point` and `table` the evaluation of each. The output is
/// kept until the whole input has been evaluated, so a command that fails writes nothing
/// on stdout.
fn eval_run(
    target: EvalTarget<'_>,
    at: Option<&str>,
    input: Option<&Path>,
    point: impl FnOnce(&[f64]) -> Result<Vec<f64>, String>,
    table: impl FnOnce(&mut dyn io::Read, &mut Vec<u8>) -> Result<u64, fuzzy_dsl::batch::CsvError>,
) -> Result<(), CliError> {
    let mut buf = Vec::new();
    match (at, input) {
        (Some(_), Some(_)) => {
            return Err(CliError::Usage(
                "give either --at or an input table, not both".to_string(),
            ))
        }
        (Some(spec), None) => {
            let x = parse_named_point(target.owner, target.ins, spec)?;
            let outputs = point(&x).map_err(CliError::Usage)?;
            let header = target.ins.iter().chain(target.outs);
            let row: Vec<String> = x.iter().chain(&outputs).map(|v| show::number(*v)).collect();
            let mut out = csv::Writer::from_writer(&mut buf);
            let csv_err = |e: csv::Error| CliError::Write(io::Error::other(e));
            out.write_record(header).map_err(csv_err)?;
            out.write_record(&row).map_err(csv_err)?;
            out.flush()?;
        }
        (None, Some(file)) if file.as_os_str() != "-" => {
            let f = std::fs::File::open(file).map_err(|source| CliError::Read {
                path: file.display().to_string(),
                source,
            })?;
            table(&mut io::BufReader::new(f), &mut buf).map_err(CliError::Csv)?;
        }
        (None, _) => {
            table(&mut io::stdin().lock(), &mut buf).map_err(CliError::Csv)?;
        }
    }
    io::stdout().write_all(&buf)?;
    io::stdout().flush()?;
    Ok(())
}

/// Parse `e=0.3,de=-0.5` into the system's input order.
fn parse_point(sys: &System, spec: &str) -> Result<Vec<f64>, CliError> {
    let names: Vec<&str> = sys.inputs.iter().map(|v| v.name.as_str()).collect();
    parse_named_point(&sys.name, &names, spec)
}

/// Parse `e=0.3,de=-0.5` into the order of `names`, the inputs of `owner`.
fn parse_named_point(owner: &str, names: &[&str], spec: &str) -> Result<Vec<f64>, CliError> {
    let mut values: Vec<Option<f64>> = vec![None; names.len()];
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| CliError::Usage(format!("`{part}` should look like NAME=VALUE")))?;
        let i = names
            .iter()
            .position(|n| *n == name.trim())
            .ok_or_else(|| CliError::Usage(format!("`{}` is not an input of `{owner}`", name.trim())))?;
        let x = value
            .trim()
            .parse::<f64>()
            .map_err(|_| CliError::Usage(format!("`{value}` is not a number")))?;
        if values[i].replace(x).is_some() {
            return Err(CliError::Usage(format!("--at gives input `{}` twice", name.trim())));
        }
    }
    values
        .into_iter()
        .zip(names)
        .map(|(v, var)| v.ok_or_else(|| CliError::Usage(format!("--at gives no value for input `{var}`"))))
        .collect()
}

fn trace(path: &Path, system: Option<&str>, at: &str, json: bool, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(path, opts)?;
    let sys = pick_system(&model, system, "trace")?;
    let point = parse_point(sys, at)?;
    let name = path.display().to_string();
    let text = std::fs::read(path)
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default();
    let file = fuzzy_dsl::diagnostic::SourceFile::new(&name, &text);
    let t = fuzzy_dsl::trace::trace(sys, &file, &point).map_err(|e| CliError::Usage(e.to_string()))?;
    let mut out = io::stdout().lock();
    if json {
        writeln!(out, "{}", t.json())?;
    } else {
        out.write_all(t.text().as_bytes())?;
    }
    Ok(())
}

fn show_file(path: &Path, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(path, opts)?;
    io::stdout().write_all(show::model_text(&model).as_bytes())?;
    Ok(())
}

fn plot(
    path: &Path,
    system: Option<&str>,
    out: &Path,
    formats: &[PlotFormat],
    opts: ImportOptions,
) -> Result<(), CliError> {
    use fuzzy_dsl::plot::{write_figures, Format};
    let model = load(path, opts)?;
    let sys = pick_system(&model, system, "plot")?;
    let mut chosen: Vec<Format> = formats
        .iter()
        .map(|f| match f {
            PlotFormat::Png => Format::Png,
            PlotFormat::Svg => Format::Svg,
        })
        .collect();
    if chosen.is_empty() {
        chosen = vec![Format::Png, Format::Svg];
    }
    chosen.dedup();
    for written in write_figures(sys, out, &chosen)? {
        eprintln!("wrote {}", written.display());
    }
    Ok(())
}

/// Read `input` in its format and write it as `output`'s format (by extension).
fn convert(input: &Path, output: &Path, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(input, opts)?;
    let format = if output.as_os_str() == "-" {
        Format::Fz
    } else {
        Format::from_path(output).ok_or_else(|| {
            CliError::Usage(format!(
                "`{}` is not a .fz, .fis, .fcl or .fll file name",
                output.display()
            ))
        })?
    };
    let exported = match format {
        Format::Fz => show::model_text(&model),
        _ => {
            for t in &model.trees {
                eprintln!(
                    "note: the tree `{}` is not exported: {} has no trees of systems (MATLAB keeps a `fistree` in MATLAB code, not in a .fis file); only the systems are",
                    t.name,
                    format.extension().trim_start_matches('.').to_uppercase()
                );
            }
            interop::export(&model, format)?
        }
    };
    let text = with_comments(input, &model, exported, format);
    let text = match format {
        Format::Fz => fuzzy_dsl::fmt::format_source("converted.fz", &text).unwrap_or(text),
        _ => text,
    };
    if output.as_os_str() == "-" {
        io::stdout().write_all(text.as_bytes())?;
        return Ok(());
    }
    std::fs::write(output, text)?;
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// `exported` with the comments of the file `input` carried over (see
/// `fuzzy_dsl::interop::comments`); without them, saying so, when they cannot be placed.
fn with_comments(input: &Path, model: &Model, exported: String, target: Format) -> String {
    let (Some(from), Ok(source)) = (Format::from_path(input), std::fs::read_to_string(input)) else {
        return exported;
    };
    match interop::comments::carry(model, &source, from, &exported, target) {
        Ok(text) => text,
        Err(why) => {
            eprintln!(
                "warning: the comments of {} are not carried over: {why}",
                input.display()
            );
            exported
        }
    }
}

/// Write the C files of every system (or one) in every number type asked for.
fn emit_c(
    path: &Path,
    out: &Path,
    system: Option<&str>,
    numbers: &[NumberArg],
    opts: ImportOptions,
) -> Result<(), CliError> {
    use fuzzy_dsl::emit_c::{emit_system, Number};
    let model = load(path, opts)?;
    if let Some(t) = system.and_then(|n| model.tree(n)) {
        return Err(CliError::Usage(format!(
            "`{}` is a tree of systems ({}): the C emitter does not emit trees; emit its systems and call them in order",
            t.name,
            t.member_names(&model).join(", ")
        )));
    }
    if system.is_none() {
        for t in &model.trees {
            eprintln!(
                "note: the tree `{}` is not emitted (the C emitter does not emit trees); its systems are",
                t.name
            );
        }
    }
    let systems: Vec<&System> = match system {
        Some(_) => vec![pick_system(&model, system, "emit c")?],
        None => model.systems.iter().collect(),
    };
    let mut chosen: Vec<Number> = numbers
        .iter()
        .map(|n| match n {
            NumberArg::F64 => Number::F64,
            NumberArg::F32 => Number::F32,
            NumberArg::Q15 => Number::Q15,
            NumberArg::Q31 => Number::Q31,
        })
        .collect();
    if chosen.is_empty() {
        chosen.push(Number::F64);
    }
    chosen.dedup();
    // Everything is generated before anything is written: an error leaves no partial output.
    let mut files = Vec::new();
    for sys in systems {
        for &n in &chosen {
            files.push(emit_system(sys, n)?);
        }
    }
    std::fs::create_dir_all(out)?;
    for f in files {
        for (name, text) in [(&f.header_name, &f.header), (&f.source_name, &f.source)] {
            let p = out.join(name);
            std::fs::write(&p, text)?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// `fz fmt`: format `files` in place (or stdin to stdout), or with `check` report the ones
/// that are not formatted. Exit 1 on a syntax error or, with `check`, an unformatted file.
fn fmt_files(files: &[PathBuf], check: bool) -> ExitCode {
    let stdin = [PathBuf::from("-")];
    let files = if files.is_empty() { &stdin[..] } else { files };
    let mut failed = false;
    for f in files {
        let name = if f.as_os_str() == "-" {
            "<stdin>".to_string()
        } else {
            f.display().to_string()
        };
        let text = if f.as_os_str() == "-" {
            let mut s = String::new();
            io::stdin().read_to_string(&mut s).map(|_| s)
        } else {
            fuzzy_dsl::limits::read_source(f)
                .and_then(|b| String::from_utf8(b).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e)))
        };
        let text = match text {
            Ok(t) => t,
            Err(source) => {
                eprintln!("{:?}", miette::Report::new(CliError::Read { path: name, source }));
                failed = true;
                continue;
            }
        };
        let formatted = match fuzzy_dsl::fmt::format_source(&name, &text) {
            Ok(t) => t,
            Err(d) => {
                let file = fuzzy_dsl::diagnostic::SourceFile::new(&name, &text);
                print_diagnostics(&Diagnostics::new(file, vec![d]));
                failed = true;
                continue;
            }
        };
        let written = if check {
            if formatted != text {
                print!("{}", fuzzy_dsl::fmt::diff(&name, &text, &formatted));
                failed = true;
            }
            Ok(())
        } else if f.as_os_str() == "-" {
            io::stdout().write_all(formatted.as_bytes())
        } else if formatted != text {
            std::fs::write(f, &formatted)
        } else {
            Ok(())
        };
        if let Err(e) = written {
            eprintln!("{:?}", miette::Report::new(CliError::Write(e)));
            failed = true;
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
