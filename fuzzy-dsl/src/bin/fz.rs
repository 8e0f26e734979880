//! `fz`: check, evaluate, print, plot and convert fuzzy systems (`.fz`, MATLAB `.fis`,
//! IEC 61131-7 `.fcl`; the format is chosen by the file's extension).

use clap::{Parser, Subcommand};
use fuzzy_dsl::diagnostic::{Diagnostic, Diagnostics, Severity};
use fuzzy_dsl::interop::{self, Format, ImportOptions};
use fuzzy_dsl::{interpret, show, Model, System};
use miette::{LabeledSpan, NamedSource};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fz",
    version,
    about = "Check, evaluate, print, plot and convert fuzzy-logic systems (.fz, .fis, .fcl)"
)]
struct Cli {
    /// Read .fis files with the source tool's own sampled defuzzification (MATLAB: 101
    /// points including both bounds) instead of the exact centroid.
    #[arg(long, global = true)]
    native_sampling: bool,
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
    /// Evaluate a system: CSV on stdin (header = input names) → CSV on stdout, or one point.
    Eval {
        /// The file holding the system.
        file: PathBuf,
        /// The system to evaluate (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// Evaluate at one point instead of reading stdin, e.g. `--at e=0.3,de=-0.5`.
        #[arg(long)]
        at: Option<String>,
    },
    /// Convert between .fz, .fis and .fcl (by extension); refuses what the target cannot express.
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
    #[error("line {line} of the input: {message}")]
    Csv { line: u64, message: String },
    #[error("writing the output failed: {0}")]
    Write(#[from] io::Error),
    #[error(transparent)]
    Plot(#[from] fuzzy_dsl::plot::PlotError),
    #[error(transparent)]
    EmitC(#[from] fuzzy_dsl::emit_c::EmitCError),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let opts = ImportOptions {
        native_sampling: cli.native_sampling,
    };
    let result = match cli.command {
        Command::Check { files } => return check(&files, opts),
        Command::Eval { file, system, at } => eval(&file, system.as_deref(), at.as_deref(), opts),
        Command::Convert { input, output } => convert(&input, &output, opts),
        Command::Show { file } => show_file(&file, opts),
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
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{:?}", miette::Report::new(e));
            ExitCode::from(1)
        }
    }
}

/// A diagnostic of ours, in miette's terms, so the CLI renders it with colour and arrows.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
struct Report {
    message: String,
    severity: Severity,
    src: NamedSource<String>,
    label: LabeledSpan,
    hint: Option<String>,
}

impl miette::Diagnostic for Report {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(self.label.clone())))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.hint.as_ref().map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
}

fn report(ds: &Diagnostics, d: &Diagnostic) -> Report {
    let (line, col) = ds.file.line_col(d.span.start);
    let len = d.span.end.saturating_sub(d.span.start);
    Report {
        // The location is in the message too, so it survives any rendering (and grep).
        message: format!("{} ({}:{line}:{col})", d.message, ds.file.path()),
        severity: d.severity,
        src: NamedSource::new(ds.file.path(), ds.file.text().to_string()),
        label: LabeledSpan::new(d.label.clone(), d.span.start, len),
        hint: d.hint.clone(),
    }
}

fn print_diagnostics(ds: &Diagnostics) {
    for d in &ds.items {
        eprintln!("{:?}", miette::Report::new(report(ds, d)));
    }
}

/// Read and check one file (any format, by extension), printing its diagnostics.
fn load(path: &Path, opts: ImportOptions) -> Result<Model, CliError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CliError::Read {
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
        let bytes = match std::fs::read(f) {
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

fn pick_system<'m>(model: &'m Model, name: Option<&str>) -> Result<&'m System, CliError> {
    let names = || {
        model
            .systems
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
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

fn eval(path: &Path, system: Option<&str>, at: Option<&str>, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(path, opts)?;
    let sys = pick_system(&model, system)?;
    let stdout = io::stdout();
    let mut out = csv::Writer::from_writer(stdout.lock());
    let header: Vec<&str> = sys
        .inputs
        .iter()
        .map(|v| v.name.as_str())
        .chain(sys.outputs.iter().map(|o| o.var.name.as_str()))
        .collect();
    let csv_err = |e: csv::Error| CliError::Write(io::Error::other(e));
    out.write_record(&header).map_err(csv_err)?;
    let mut write_point = |inputs: &[f64]| -> Result<(), CliError> {
        let outputs = interpret::evaluate(sys, inputs).map_err(|e| CliError::Usage(e.to_string()))?;
        let row: Vec<String> = inputs.iter().chain(&outputs).map(|x| show::number(*x)).collect();
        out.write_record(&row).map_err(csv_err)
    };
    match at {
        Some(spec) => write_point(&parse_point(sys, spec)?)?,
        None => {
            let mut text = String::new();
            io::stdin().read_to_string(&mut text).map_err(CliError::Write)?;
            let mut reader = csv::ReaderBuilder::new()
                .trim(csv::Trim::All)
                .from_reader(text.as_bytes());
            let headers = reader
                .headers()
                .map_err(|e| CliError::Csv {
                    line: 1,
                    message: e.to_string(),
                })?
                .clone();
            let columns = input_columns(sys, &headers)?;
            for rec in reader.records() {
                let rec = rec.map_err(|e| CliError::Csv {
                    line: e.position().map_or(0, |p| p.line()),
                    message: e.to_string(),
                })?;
                let line = rec.position().map_or(0, |p| p.line());
                let inputs = columns
                    .iter()
                    .map(|&c| {
                        let field = rec.get(c).unwrap_or("");
                        field.parse::<f64>().map_err(|_| CliError::Csv {
                            line,
                            message: format!("`{field}` in column `{}` is not a number", &headers[c]),
                        })
                    })
                    .collect::<Result<Vec<f64>, _>>()?;
                write_point(&inputs)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

/// For each input of `sys`, the CSV column that holds it.
fn input_columns(sys: &System, headers: &csv::StringRecord) -> Result<Vec<usize>, CliError> {
    let input_names = || {
        sys.inputs
            .iter()
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(extra) = headers.iter().find(|h| sys.input_index(h).is_none()) {
        return Err(CliError::Csv {
            line: 1,
            message: format!(
                "column `{extra}` is not an input of `{}` (its inputs are {})",
                sys.name,
                input_names()
            ),
        });
    }
    sys.inputs
        .iter()
        .map(|v| {
            headers.iter().position(|h| h == v.name).ok_or_else(|| CliError::Csv {
                line: 1,
                message: format!(
                    "the header has no column `{}` (the inputs are {})",
                    v.name,
                    input_names()
                ),
            })
        })
        .collect()
}

/// Parse `e=0.3,de=-0.5` into the system's input order.
fn parse_point(sys: &System, spec: &str) -> Result<Vec<f64>, CliError> {
    let mut values: Vec<Option<f64>> = vec![None; sys.inputs.len()];
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| CliError::Usage(format!("`{part}` should look like NAME=VALUE")))?;
        let i = sys
            .input_index(name.trim())
            .ok_or_else(|| CliError::Usage(format!("`{}` is not an input of `{}`", name.trim(), sys.name)))?;
        let x = value
            .trim()
            .parse::<f64>()
            .map_err(|_| CliError::Usage(format!("`{value}` is not a number")))?;
        values[i] = Some(x);
    }
    values
        .into_iter()
        .zip(&sys.inputs)
        .map(|(v, var)| v.ok_or_else(|| CliError::Usage(format!("--at gives no value for input `{}`", var.name))))
        .collect()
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
    let sys = pick_system(&model, system)?;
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
    if output.as_os_str() == "-" {
        io::stdout().write_all(show::model_text(&model).as_bytes())?;
        return Ok(());
    }
    let format = Format::from_path(output)
        .ok_or_else(|| CliError::Usage(format!("`{}` is not a .fz, .fis or .fcl file name", output.display())))?;
    let text = interop::export(&model, format)?;
    std::fs::write(output, text)?;
    eprintln!("wrote {}", output.display());
    Ok(())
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
    let systems: Vec<&System> = match system {
        Some(_) => vec![pick_system(&model, system)?],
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
