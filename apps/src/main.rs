//! `amr`: run input decks and inspect their output.

use apps::compare::{compare, Grid, Norm};
use apps::failure::{capture_panics, exit_code};
use apps::postprocess::{info, lineout};
use apps::run::{run_file, RunOptions};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "amr", version, about = "Block-structured AMR for meso-scale shock physics")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an input deck.
    Run {
        /// The RON input deck.
        input: PathBuf,
        /// Output directory (default: the deck's output.dir).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Continue from a checkpoint (DIR/chkNNNNN.h5) of a run of this deck.
        #[arg(long)]
        restart: Option<PathBuf>,
        /// Overrides of deck fields by dotted path, e.g. time.cfl=0.4 (last one wins).
        overrides: Vec<String>,
    },
    /// Describe a plotfile: levels, boxes, fields with their minima and maxima.
    Info { plotfile: PathBuf },
    /// CSV of a field along a line through the finest data.
    ///
    /// One plotfile: columns `x,FIELD` (the axis' name), one row per cell of the finest
    /// data on the line. Several plotfiles (same domain): columns
    /// `position,t=TIME1,t=TIME2,...`, one row per cell centre of the finest grid among
    /// them, each column the finest data of its plotfile covering that position, in the
    /// order given.
    Lineout {
        #[arg(required = true)]
        plotfiles: Vec<PathBuf>,
        #[arg(long)]
        field: String,
        /// Also draw the curves (one per plotfile, with their times) into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// The line's direction.
        #[arg(long, default_value = "x")]
        axis: String,
        /// Coordinates of the line on the other axes, comma-separated (default: centre).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        through: Vec<f64>,
    },
    /// Curves from CSV files on one PNG: column --x against each --y column of every
    /// file (lineouts of several runs, pyrometry of several cases), one colour each,
    /// labelled by --label in the order of the files (default: the file names).
    Chart {
        #[arg(required = true)]
        csv: Vec<PathBuf>,
        /// The column on the horizontal axis.
        #[arg(long)]
        x: String,
        /// The columns drawn, comma-separated or repeated.
        #[arg(long, value_delimiter = ',', required = true)]
        y: Vec<String>,
        /// A legend label per file, repeated, in the order of the files.
        #[arg(long = "label")]
        labels: Vec<String>,
        /// Written over the chart (default: the --y columns).
        #[arg(long)]
        title: Option<String>,
        /// The image file to write.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// A PNG image of a field of a 2-D (or the mid-plane of a 3-D) plotfile.
    ///
    /// Several plotfiles give one image each, numbered 0000, 0001, ... in the order
    /// given: --output must then contain `{}`, which the frame number replaces
    /// (`-o frames/schlieren_{}.png`), or be an existing directory, which gets
    /// `frame0000.png`, `frame0001.png`, ...
    Plot {
        #[arg(required = true)]
        plotfiles: Vec<PathBuf>,
        #[arg(long)]
        field: String,
        /// Colour by log10 of the field.
        #[arg(long)]
        log: bool,
        /// Draw the boxes of the refined levels.
        #[arg(long)]
        grids: bool,
        /// Numerical schlieren: exp(-k |grad f| / max |grad f|) in grey.
        #[arg(long)]
        schlieren: bool,
        /// The schlieren constant k.
        #[arg(long, default_value_t = 15.0)]
        k: f64,
        /// The image file to write.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// The difference of plotfile A from the reference B (same domain, any hierarchies),
    /// on the finer of their finest grids: per field L1, L2 and max norms, absolute and
    /// relative to B's, and where the largest difference is.
    ///
    /// L1 = sum |A - B| / N and L2 = sqrt(sum (A - B)^2 / N) over the N cells of the grid
    /// (cell volume over domain volume is 1 / N), max = max |A - B|; coarser data are
    /// copied into the finer cells they hold (conservative for cell averages). Exit
    /// status 6 when a field's --norm exceeds --tolerance or --relative-tolerance, 1 for
    /// plotfiles that cannot be compared.
    Compare {
        /// The plotfile compared (differences are A - B).
        a: PathBuf,
        /// The reference.
        b: PathBuf,
        /// Fields to compare, repeated or comma-separated (default: all both have).
        #[arg(long = "field", value_delimiter = ',')]
        fields: Vec<String>,
        /// The norm the tolerances apply to.
        #[arg(long, value_enum, default_value_t = Norm::L1)]
        norm: Norm,
        /// The grid compared on: the finer of the two finest grids (coarser data copied
        /// into its cells), or the coarser (finer data averaged onto it: for orders of
        /// accuracy, where copying would add a first-order error).
        #[arg(long, value_enum, default_value_t = Grid::Finer)]
        grid: Grid,
        /// Fail (exit 6) when a field's absolute --norm of A - B exceeds this.
        #[arg(long, allow_hyphen_values = true)]
        tolerance: Option<f64>,
        /// Fail (exit 6) when a field's --norm of A - B over the same norm of B exceeds this.
        #[arg(long, allow_hyphen_values = true)]
        relative_tolerance: Option<f64>,
        /// Write A - B as a plotfile (one level on the grid compared on) to this folder.
        #[arg(long)]
        diff: Option<PathBuf>,
        /// Print the comparison as JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run a study: variants of a base deck (overrides, optionally branched from one
    /// checkpoint), each into its own folder, then a table (printed and study.csv) of
    /// their errors against a reference and their costs, and a plot (study.png).
    ///
    /// Finished variants are reused; a failed one is a row with its status (exit 7).
    Study {
        /// The RON study file.
        study: PathBuf,
        /// The study's folder (default: the study's `output`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Variants run at a time (each shares the cores with the others).
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
        /// Overrides of the study file's fields by dotted path, e.g. branch=At(0.1).
        overrides: Vec<String>,
    },
    /// Pyrometry of plotfiles (sec. 2.3 of the flyer-impact paper): the temperature
    /// field cast into an area-weighted histogram, Planck's radiance of each bin summed
    /// at 100 wavelengths over the band, and a grey body fitted to that spectrum by least
    /// squares on the radiance. CSV on stdout: time,temperature,emissivity, then
    /// peak_temperature, mean_temperature and above_<T> per --above; one row per plotfile.
    Pyrometry {
        /// Plotfiles, one row each in this order.
        #[arg(required = true)]
        plotfiles: Vec<PathBuf>,
        /// The band LO:HI, metres.
        #[arg(long, default_value = "400e-9:800e-9")]
        band: String,
        /// Only cells of these materials (needs a plotfile with a `material` field and
        /// material names; default: every cell).
        #[arg(long = "material")]
        materials: Vec<String>,
        /// Bins of the temperature histogram.
        #[arg(long, default_value_t = 200)]
        bins: usize,
        /// Temperatures (K, comma-separated) whose area fractions above are reported.
        #[arg(long, value_delimiter = ',')]
        above: Vec<f64>,
        /// Write a PNG of the fitted and the peak temperature against time.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The Hugoniot state of a material shocked from ambient to particle velocity U.
    Shock {
        /// A material file, or a name in inputs/materials (or $AMR_MATERIALS).
        material: String,
        /// Particle velocity, m/s.
        #[arg(long)]
        up: f64,
    },
    /// Impedance matching of a flyer hitting a target at rest.
    Impact {
        flyer: String,
        target: String,
        /// Impact velocity, m/s.
        #[arg(long)]
        velocity: f64,
    },
}

/// Exit code of a run stopped by SIGINT or SIGTERM after writing its checkpoint.
const INTERRUPTED: i32 = exit_code::INTERRUPTED as i32;

/// The first SIGINT or SIGTERM sets the returned flag (the run checkpoints at the end of
/// its current level-0 step and exits); a second one exits at once.
fn stop_on_signals() -> std::io::Result<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag as the first signal left it.
        signal_hook::flag::register_conditional_shutdown(signal, INTERRUPTED, stop.clone())?;
        signal_hook::flag::register(signal, stop.clone())?;
    }
    Ok(stop)
}

/// The ranks of this run: MPI's world when built with the `mpi` feature (one rank when
/// started without `mpirun`), else this process alone.
fn communicator() -> Result<amr::comm::Comm, String> {
    #[cfg(feature = "mpi")]
    {
        let mpi = amr::comm::mpi_backend::MpiCommunicator::init()
            .ok_or("MPI could not be initialised with serialised threading")?;
        Ok(amr::comm::Comm(std::sync::Arc::new(mpi)))
    }
    #[cfg(not(feature = "mpi"))]
    Ok(amr::comm::Comm::single())
}

fn main() -> ExitCode {
    capture_panics();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { code, message }) => {
            if !message.is_empty() {
                eprintln!("error: {message}");
            }
            ExitCode::from(code)
        }
    }
}

/// A failed command: the exit code (a run's error carries its own) and the message.
struct Failure {
    code: u8,
    message: String,
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure {
            code: exit_code::INPUT,
            message,
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run {
            input,
            out,
            quiet,
            restart,
            overrides,
        } => {
            let stop = stop_on_signals().map_err(|e| format!("installing signal handlers: {e}"))?;
            let comm = communicator()?;
            let root = comm.rank() == 0;
            let options = RunOptions {
                out,
                overrides,
                quiet,
                record_integrals: false,
                restart,
                stop: Some(stop),
                comm,
            };
            let outcome = match run_file(&input, &options) {
                Ok(outcome) => outcome,
                Err(e @ apps::run::RunError::Interrupted { .. }) => {
                    if root {
                        eprintln!("{e}");
                    }
                    std::process::exit(INTERRUPTED);
                }
                // Rank 0 reports; another rank only when it holds the details of a failure.
                // Every rank returns, so that MPI is finalised everywhere before exiting.
                Err(e) => {
                    let message = if root || e.has_local_detail() {
                        e.to_string()
                    } else {
                        String::new()
                    };
                    return Err(Failure {
                        code: e.exit_code(),
                        message,
                    });
                }
            };
            if !quiet && root {
                let s = &outcome.summary;
                eprintln!(
                    "done: {} steps to t = {:e}, {} cell-updates, {:.3e} cell-updates/s ({:.3e} per thread, {} threads); {}",
                    s.steps,
                    s.final_time,
                    s.cell_updates.total,
                    s.cell_updates_per_second,
                    s.cell_updates_per_second_per_thread,
                    s.threads,
                    outcome.out_dir.join("run_summary.json").display()
                );
            }
            Ok(())
        }
        Command::Info { plotfile } => {
            let pf = amr::plotfile::read_plotfile(&plotfile).map_err(|e| e.to_string())?;
            print!("{}", info(&pf));
            Ok(())
        }
        Command::Lineout {
            plotfiles,
            field,
            plot,
            axis,
            through,
        } => {
            let axis = match axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => return Err(format!("--axis must be x, y or z, not `{other}`").into()),
            };
            let name = ["x", "y", "z"][axis];
            let mut pfs = Vec::new();
            for p in &plotfiles {
                let pf = amr::plotfile::read_plotfile(p).map_err(|e| format!("{}: {e}", p.display()))?;
                pfs.push((p.display().to_string(), pf));
            }
            if pfs.len() == 1 && plot.is_none() {
                let points = lineout(&pfs[0].1, &field, axis, &through)?;
                println!("{name},{field}");
                for (x, v) in points {
                    println!("{x:.17e},{v:.17e}");
                }
                return Ok(());
            }
            let series = apps::series::lineout_series(&pfs, &field, axis, &through)?;
            if pfs.len() == 1 {
                println!("{name},{field}");
                for (x, v) in lineout(&pfs[0].1, &field, axis, &through)? {
                    println!("{x:.17e},{v:.17e}");
                }
            } else {
                print!("{}", apps::series::csv(&series));
            }
            if let Some(png) = plot {
                apps::image::write_png(&png, &apps::series::chart(&series, &field, name))?;
            }
            Ok(())
        }
        Command::Chart {
            csv,
            x,
            y,
            labels,
            title,
            output,
        } => {
            if !labels.is_empty() && labels.len() != csv.len() {
                return Err(format!(
                    "{} --label for {} CSV files: give one per file, or none",
                    labels.len(),
                    csv.len()
                )
                .into());
            }
            let mut curves = Vec::new();
            for (n, path) in csv.iter().enumerate() {
                let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
                let label = labels.get(n).cloned().unwrap_or_else(|| {
                    path.file_name()
                        .map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned())
                });
                curves.extend(apps::curves::csv_curves(path, &text, &x, &y, &label)?);
            }
            let title = title.unwrap_or_else(|| y.join(", "));
            apps::image::write_png(&output, &apps::curves::draw(&curves, &title, &x))?;
            Ok(())
        }
        Command::Plot {
            plotfiles,
            field,
            log,
            grids,
            schlieren,
            k,
            output,
        } => {
            let outputs = apps::series::frame_paths(&output, plotfiles.len())?;
            let options = apps::image::PlotOptions {
                field,
                log,
                grids,
                schlieren: schlieren.then_some(k),
            };
            for (plotfile, output) in plotfiles.iter().zip(&outputs) {
                let pf = amr::plotfile::read_plotfile(plotfile).map_err(|e| e.to_string())?;
                let img = apps::image::render(&pf, &options)?;
                apps::image::write_png(output, &img)?;
            }
            Ok(())
        }
        Command::Compare {
            a,
            b,
            fields,
            norm,
            grid,
            tolerance,
            relative_tolerance,
            diff,
            json,
        } => {
            for (flag, tol) in [("--tolerance", tolerance), ("--relative-tolerance", relative_tolerance)] {
                if tol.is_some_and(|t| t.is_nan() || t < 0.0) {
                    return Err(format!("{flag} must be a number >= 0").into());
                }
            }
            let pa = amr::plotfile::read_plotfile(&a).map_err(|e| e.to_string())?;
            let pb = amr::plotfile::read_plotfile(&b).map_err(|e| e.to_string())?;
            let comparison = compare(&pa, &a, &pb, &b, &fields, grid)?;
            for w in &comparison.warnings {
                eprintln!("warning: {w}");
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&comparison).expect("a comparison serialises")
                );
            } else {
                print!("{}", comparison.table());
            }
            if let Some(dir) = diff {
                comparison.write_difference(&dir).map_err(|e| Failure {
                    code: exit_code::OUTPUT,
                    message: format!("{}: {e}", dir.display()),
                })?;
            }
            let exceeded = comparison.exceeded(norm, tolerance, relative_tolerance);
            if exceeded.is_empty() {
                Ok(())
            } else {
                Err(Failure {
                    code: exit_code::ABOVE_TOLERANCE,
                    message: exceeded.join("\n       "),
                })
            }
        }
        Command::Study {
            study,
            out,
            jobs,
            quiet,
            overrides,
        } => {
            if jobs == 0 {
                return Err("--jobs must be at least 1".to_string().into());
            }
            let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
            let options = apps::study::StudyOptions {
                exe,
                out,
                jobs,
                overrides,
                quiet,
            };
            let report = apps::study::run_study(&study, &options).map_err(|e| Failure {
                code: match e {
                    apps::study::StudyError::Input(_) => exit_code::INPUT,
                    apps::study::StudyError::Output(_) => exit_code::OUTPUT,
                },
                message: e.to_string(),
            })?;
            print!("{}", report.table);
            if !quiet {
                eprintln!("wrote {} and {}", report.csv.display(), report.png.display());
            }
            match report.failed {
                0 => Ok(()),
                n => Err(Failure {
                    code: exit_code::STUDY_INCOMPLETE,
                    message: format!("{n} of the variants did not finish or could not be measured"),
                }),
            }
        }
        Command::Pyrometry {
            plotfiles,
            band,
            materials,
            bins,
            above,
            plot,
        } => {
            let band = apps::pyrometry::parse_band(&band)?;
            if bins == 0 {
                return Err("--bins must be at least 1".to_string().into());
            }
            if let Some(a) = above.iter().find(|a| !a.is_finite()) {
                return Err(format!("--above: {a} is not a temperature").into());
            }
            let options = apps::pyrometry::Options {
                band,
                materials,
                bins,
                above,
            };
            let mut rows = Vec::with_capacity(plotfiles.len());
            for path in &plotfiles {
                let pf = amr::plotfile::read_plotfile(path).map_err(|e| e.to_string())?;
                rows.push(apps::pyrometry::analyse(&pf, path, &options)?);
            }
            print!("{}", apps::pyrometry::csv(&rows, &options.above));
            if let Some(png) = plot {
                apps::image::write_png(&png, &apps::pyrometry::chart(&rows)).map_err(|message| Failure {
                    code: exit_code::OUTPUT,
                    message,
                })?;
            }
            Ok(())
        }
        Command::Shock { material, up } => {
            print!("{}", apps::materials_cli::shock(&material, up)?);
            Ok(())
        }
        Command::Impact {
            flyer,
            target,
            velocity,
        } => {
            print!("{}", apps::materials_cli::impact(&flyer, &target, velocity)?);
            Ok(())
        }
    }
}
