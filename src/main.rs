//! The `loopsim` command line: run, validate, inspect and compare scenarios headless, design
//! controllers, and reproduce the papers' studies (`loopsim reproduce`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};
use loopsim::scenario::Scenario;

/// Simulation sandbox for control engineering: URDF robots in rapier3d beside analytic models.
#[derive(Parser)]
#[command(name = "loopsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario headless, print a summary and save a rerun recording.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Where to save the recording (.rrd); overrides the scenario's [recording] path.
        /// `none`: save nothing.
        #[arg(long, value_name = "FILE.rrd")]
        out: Option<PathBuf>,
        /// Stream to a running rerun viewer while the run goes (default URL: the stock
        /// viewer's local address).
        #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = loopsim::record::DEFAULT_VIEWER_URL)]
        connect: Option<String>,
        /// Do not save the scenario's [recording] file (with --connect: only stream; alone: no
        /// recording at all, for pure throughput).
        #[arg(long, conflicts_with = "out")]
        no_save: bool,
        /// Pace the run at FACTOR × wall-clock time (1 = real time; 0.5 = half speed), for
        /// watching it live with --connect. Pacing changes no number.
        #[arg(long, value_name = "FACTOR", num_args = 0..=1, default_missing_value = "1",
              value_parser = parse_realtime)]
        realtime: Option<f64>,
        #[command(flatten)]
        format: FormatArg,
    },
    /// Solve a controller/estimator design problem (LQR, H∞, H2, pole regions, PDC, Kalman).
    Synth {
        /// The design spec (TOML).
        spec: PathBuf,
        /// Where to write the gains (overrides the spec's [output] gains).
        #[arg(long, value_name = "FILE.toml")]
        out: Option<PathBuf>,
    },
    /// Show what a saved recording holds and recompute the run's metrics from its series.
    Inspect {
        /// The recording (.rrd).
        recording: PathBuf,
        /// Print the scenario stored in the recording.
        #[arg(long)]
        scenario: bool,
        /// Export scalar series to this CSV file.
        #[arg(long, value_name = "OUT.csv")]
        csv: Option<PathBuf>,
        /// With --csv: only series whose entity path contains this (repeatable).
        #[arg(long, value_name = "PART")]
        series: Vec<String>,
        #[command(flatten)]
        format: FormatArg,
    },
    /// Compare the series of two recordings within tolerances (exit 0 if all match, 1 if not).
    Compare {
        a: PathBuf,
        b: PathBuf,
        /// Absolute tolerance on each sample.
        #[arg(long, default_value_t = 0.0)]
        abs_tol: f64,
        /// Relative tolerance on each sample (of |b|).
        #[arg(long, default_value_t = 0.0)]
        rel_tol: f64,
        #[command(flatten)]
        format: FormatArg,
    },
    /// Run scenarios and check their [expect] bounds (exit 1 if any fails).
    Test {
        /// Scenario files or directories of them (default: scenarios/).
        paths: Vec<PathBuf>,
        /// Also write the results as JUnit XML.
        #[arg(long, value_name = "FILE.xml")]
        junit: Option<PathBuf>,
        /// Threads to run scenarios on [default: one per core].
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        #[command(flatten)]
        format: FormatArg,
    },
    /// Find the largest initial value of a state from which the loop returns to rest, per plant.
    Region {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// The state whose initial value is varied.
        #[arg(long, default_value = "theta")]
        state: String,
        /// Converged: |state| within this band over the run's last second.
        #[arg(long, default_value_t = 0.05)]
        band: f64,
        /// Scan step and limit, then bisection tolerance (state units).
        #[arg(long, default_value_t = 0.1)]
        step: f64,
        #[arg(long, default_value_t = 3.1)]
        max: f64,
        #[arg(long, default_value_t = 1e-3)]
        tol: f64,
    },
    /// Reproduce a paper's study on its bundled scenarios (or on SCENARIOS): its table beside the
    /// paper's numbers, then one verdict per headline number; writes PREFIX.md, PREFIX.csv and
    /// PREFIX.json with --out.
    Reproduce {
        /// The paper whose study to reproduce.
        paper: Paper,
        #[command(flatten)]
        options: PaperOptions,
    },
    /// Deprecated: `loopsim reproduce two-wheel`.
    #[command(hide = true)]
    Study(PaperOptions),
    /// Deprecated: `loopsim reproduce motor`.
    #[command(hide = true)]
    Drive(PaperOptions),
    /// Deprecated: `loopsim reproduce three-rrr`.
    #[command(hide = true)]
    Tracking(PaperOptions),
    /// Run a sweep: a scenario's values varied along axes (grids, random draws), the runs on all
    /// cores, one row each in PREFIX.parquet and PREFIX.csv; `loopsim sweep merge` joins shards.
    Sweep(SweepArgs),
    /// Write a self-contained HTML report (inline SVG plots, no script, nothing fetched) of a
    /// recording (.rrd), a sweep table (.parquet, .csv) or a reproduction (PREFIX.json).
    Report(ReportArgs),
    /// Check a scenario (and its URDF and controller design) without running it.
    Validate {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        format: FormatArg,
    },
}

/// How a command prints its result (docs/output-formats.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    // Aligned text for people. (Plain comments: doc comments on the values would turn every
    // command's help into the long form.)
    Text,
    // One JSON document (pretty-printed) on stdout and nothing else; warnings and errors stay
    // on stderr as text.
    Json,
}

/// The `--format` option of the commands that print a report.
#[derive(Args, Clone, Copy, Debug)]
struct FormatArg {
    /// Print the result as text, or as one JSON document on stdout (docs/output-formats.md).
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
}

impl FormatArg {
    fn json(self) -> bool {
        self.format == Format::Json
    }
}

/// Writes `value` as one pretty-printed JSON document and a line feed on stdout. Non-finite
/// numbers become `null` (serde_json's rule for NaN and ±∞).
fn print_json<T: serde::Serialize>(value: &T) -> loopsim::Result<()> {
    use std::io::Write as _;
    let stdout = Path::new("<stdout>");
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, value)
        .map_err(|e| loopsim::Error::io("cannot write the JSON document", stdout, e.into()))?;
    writeln!(out).map_err(|e| loopsim::Error::io("cannot write the JSON document", stdout, e))
}

/// `loopsim sweep`'s arguments.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// The sweep file (TOML; scenarios/sweeps/ has examples).
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// Threads to run on [default: one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
    /// Run only the K-th of N slices (the runs i with i mod N = K), for a cluster job array.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<loopsim::sweep::Shard>,
    /// Write PREFIX.parquet and PREFIX.csv [default: the sweep file's name, in the working
    /// directory; with --shard, NAME.shard-K-of-N].
    #[arg(long, value_name = "PREFIX")]
    out: Option<PathBuf>,
    /// Which runs keep a recording, in PREFIX.runs/run-NNNNNN.rrd.
    #[arg(long, value_enum, default_value = "none")]
    record: RecordArg,
    #[command(flatten)]
    format: FormatArg,
}

/// `loopsim report`'s arguments.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct ReportArgs {
    #[command(subcommand)]
    action: Option<ReportAction>,
    /// The recording (.rrd), sweep table (.parquet, .csv) or reproduction (.json).
    #[arg(required = true)]
    input: Option<PathBuf>,
    /// The page to write [default: INPUT with .html].
    #[arg(long, value_name = "PAGE.html")]
    out: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum ReportAction {
    /// Run `loopsim reproduce PAPER --out PREFIX` (PREFIX defaults to the paper's name), then
    /// write the page of its PREFIX.json as PREFIX.html.
    Reproduce {
        /// The paper whose study to reproduce.
        paper: Paper,
        #[command(flatten)]
        options: PaperOptions,
    },
}

#[derive(Subcommand, Debug)]
enum SweepAction {
    /// Join shard tables (their .parquet or .csv files, or their prefixes) into the table of the
    /// whole sweep, written as OUT.parquet and OUT.csv.
    Merge {
        /// The merged table's prefix.
        out: PathBuf,
        /// The shards' tables.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum RecordArg {
    Every,
    Failed,
    None,
}

/// A `--shard K/N`: 0 ≤ K < N.
fn parse_shard(text: &str) -> std::result::Result<loopsim::sweep::Shard, String> {
    let bad = || format!("`{text}` is not a shard; give K/N with 0 ≤ K < N, e.g. --shard 0/4");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (index, count) = (
        k.trim().parse::<usize>().map_err(|_| bad())?,
        n.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if index >= count {
        return Err(bad());
    }
    Ok(loopsim::sweep::Shard { index, count })
}

/// The papers `loopsim reproduce` knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Paper {
    /// Farooqui and Tiwari (2022): PID, LQR with a Kalman filter and fuzzy PD on a two-wheel
    /// inverted pendulum, with loop delay.
    TwoWheel,
    /// Azimi, Nekoui and Fakharian (2012): T-S fuzzy PDC H2/H∞ position servo of an IPMSM against
    /// feedback linearisation.
    Motor,
    /// Salas et al. (2019): PID, fuzzy-tuned PD and SOF-P-PI tracking on a 3-RRR parallel robot.
    ThreeRrr,
    /// "Fuzzy control of inverter pendulum robot via perturbed time-delay affine T-S fuzzy
    /// models": the printed PDC gains on the cart-pendulum, their region and γ.
    CartPendulum,
    /// "Anti-disturbance control for T-S fuzzy models using fuzzy disturbance modeling": the
    /// composite disturbance observer and PI law on the airplane example.
    Dob,
}

impl Paper {
    /// The command line that names it, for messages.
    fn command(self) -> &'static str {
        match self {
            Paper::TwoWheel => "reproduce two-wheel",
            Paper::Motor => "reproduce motor",
            Paper::ThreeRrr => "reproduce three-rrr",
            Paper::CartPendulum => "reproduce cart-pendulum",
            Paper::Dob => "reproduce dob",
        }
    }
}

/// The options of `loopsim reproduce` (each applies to the papers its help names).
#[derive(Args, Debug)]
struct PaperOptions {
    /// Scenario files (TOML); default: the paper's bundled scenarios, from the repository root.
    scenarios: Vec<PathBuf>,
    /// two-wheel: the state of the indices and the region [default: tilt].
    #[arg(long)]
    state: Option<String>,
    /// two-wheel: actuator delays to try, s, whole physics steps [default: 0,0.002,0.005].
    #[arg(long, value_delimiter = ',')]
    delays_s: Option<Vec<f64>>,
    /// two-wheel, cart-pendulum: converged means |state| within this band over the run's last
    /// second [default: 0.05].
    #[arg(long)]
    band: Option<f64>,
    /// two-wheel, cart-pendulum: the region scan's step [default: 0.05; cart-pendulum 0.1].
    #[arg(long)]
    step: Option<f64>,
    /// two-wheel, cart-pendulum: the region scan's end [default: 1.5; cart-pendulum 1.6].
    #[arg(long)]
    max: Option<f64>,
    /// two-wheel, cart-pendulum: the region's bisection tolerance [default: 0.002].
    #[arg(long)]
    tol: Option<f64>,
    /// motor: scales of R_s and B_m in the plant, every pair is run [default: 0.5,1,1.5].
    #[arg(long, value_delimiter = ',')]
    scales: Option<Vec<f64>>,
    /// motor: start of the load window of E_max and E_p-p, s [default: 0.6]; three-rrr: start of
    /// the steady window of the L2 norm and the late peak, s [default: 2.5].
    #[arg(long)]
    window_start_s: Option<f64>,
    /// motor: end of the load window, s [default: 1.2].
    #[arg(long)]
    window_end_s: Option<f64>,
    /// Also write the report as PREFIX.md, the table as PREFIX.csv and the reproduction (its
    /// citation, body, table and verdicts) as PREFIX.json.
    #[arg(long, value_name = "PREFIX")]
    out: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
}

/// Exits with a usage error (exit 2) for a command-line option that does not fit.
fn usage_error(message: String) -> ! {
    Cli::command()
        .error(clap::error::ErrorKind::ArgumentConflict, message)
        .exit()
}

impl PaperOptions {
    /// Rejects the options given that `paper` does not use.
    fn only(&self, paper: Paper, allowed: &[&str]) {
        let given = [
            ("--state", self.state.is_some()),
            ("--delays-s", self.delays_s.is_some()),
            ("--band", self.band.is_some()),
            ("--step", self.step.is_some()),
            ("--max", self.max.is_some()),
            ("--tol", self.tol.is_some()),
            ("--scales", self.scales.is_some()),
            ("--window-start-s", self.window_start_s.is_some()),
            ("--window-end-s", self.window_end_s.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(f, g)| *g && !allowed.contains(f)) {
            usage_error(format!(
                "{flag} does not apply to `loopsim {}` (it takes {})",
                paper.command(),
                if allowed.is_empty() {
                    "no options but --out and --format".to_string()
                } else {
                    allowed.join(", ")
                }
            ));
        }
    }

    /// A reproduction that runs its bundled scenarios and designs takes no scenario arguments.
    fn bundled_only(&self, paper: Paper) {
        if !self.scenarios.is_empty() {
            usage_error(format!(
                "`loopsim {}` runs the paper's bundled scenarios and designs and takes no scenario files (run it from the repository root)",
                paper.command()
            ));
        }
    }

    /// The scenarios named, or the paper's bundled ones.
    fn load(&self, defaults: &[&str]) -> loopsim::Result<Vec<Scenario>> {
        if self.scenarios.is_empty() {
            defaults
                .iter()
                .map(|p| {
                    Scenario::load(Path::new(p)).map_err(|mut e| {
                        if let loopsim::Error::Io { help, .. } = &mut e {
                            *help = Some(
                                "the paper's bundled scenarios are found from the repository root: run there, or name the scenarios".into(),
                            );
                        }
                        e
                    })
                })
                .collect()
        } else {
            self.scenarios.iter().map(|p| Scenario::load(p)).collect()
        }
    }
}

/// Writes a report as PREFIX.md, its table as PREFIX.csv and the whole reproduction as
/// PREFIX.json, and says where: on stdout, or on stderr when stdout holds the JSON document.
fn write_tables(
    prefix: &std::path::Path,
    report: &loopsim::papers::Reproduction,
    json_on_stdout: bool,
) -> loopsim::Result<()> {
    let files = [
        (".md", report.to_markdown()),
        (".csv", report.table.to_csv()),
        (".json", report.to_json()),
    ];
    for (ext, text) in files {
        let mut p = prefix.to_path_buf().into_os_string();
        p.push(ext);
        let path = PathBuf::from(p);
        std::fs::write(&path, text).map_err(|e| loopsim::Error::io("cannot write", &path, e))?;
        if json_on_stdout {
            eprintln!("written    {}", path.display());
        } else {
            println!("written    {}", path.display());
        }
    }
    Ok(())
}

/// The two-wheel study's options: the ones given, the library's defaults for the rest.
fn two_wheel_options(o: &PaperOptions) -> loopsim::papers::two_wheel::StudyOptions {
    o.only(
        Paper::TwoWheel,
        &[
            "--state",
            "--delays-s",
            "--band",
            "--step",
            "--max",
            "--tol",
        ],
    );
    let d = loopsim::papers::two_wheel::StudyOptions::default();
    let opts = loopsim::papers::two_wheel::StudyOptions {
        state: o.state.clone().unwrap_or(d.state),
        delays_s: o.delays_s.clone().unwrap_or(d.delays_s),
        band: o.band.unwrap_or(d.band),
        step: o.step.unwrap_or(d.step),
        max: o.max.unwrap_or(d.max),
        tol: o.tol.unwrap_or(d.tol),
    };
    let positive = [opts.band, opts.step, opts.max, opts.tol];
    if !positive.iter().all(|v| v.is_finite() && *v > 0.0)
        || !opts.delays_s.iter().all(|v| v.is_finite() && *v >= 0.0)
    {
        usage_error(
            "--band, --step, --max and --tol must be positive and --delays-s non-negative (for example --step 0.05 --max 1.5 --tol 0.002 --delays-s 0,0.002)".into(),
        );
    }
    opts
}

/// The motor study's R_s, B_m scales and load window: the ones given, the paper's for the rest.
fn motor_options(o: &PaperOptions) -> (Vec<f64>, loopsim::papers::motor_drive::Window) {
    use loopsim::papers::motor_drive::{Window, DEFAULT_SCALES};
    o.only(
        Paper::Motor,
        &["--scales", "--window-start-s", "--window-end-s"],
    );
    let scales = o.scales.clone().unwrap_or(DEFAULT_SCALES.to_vec());
    let window = Window {
        start_s: o.window_start_s.unwrap_or(Window::PAPER.start_s),
        end_s: o.window_end_s.unwrap_or(Window::PAPER.end_s),
    };
    if scales.iter().any(|v| !(v.is_finite() && *v > 0.0))
        || window.start_s.partial_cmp(&window.end_s) != Some(std::cmp::Ordering::Less)
    {
        usage_error(
            "--scales must be positive and the window must have start < end (for example --scales 0.5,1,1.5 --window-start-s 0.6 --window-end-s 1.2)".into(),
        );
    }
    (scales, window)
}

/// The cart-pendulum reproduction's region scan: the options given, the library's defaults for
/// the rest.
fn cart_pendulum_options(o: &PaperOptions) -> loopsim::papers::cart_pendulum::Options {
    o.only(Paper::CartPendulum, &["--band", "--step", "--max", "--tol"]);
    o.bundled_only(Paper::CartPendulum);
    let d = loopsim::papers::cart_pendulum::Options::default();
    let opts = loopsim::papers::cart_pendulum::Options {
        band: o.band.unwrap_or(d.band),
        step: o.step.unwrap_or(d.step),
        max: o.max.unwrap_or(d.max),
        tol: o.tol.unwrap_or(d.tol),
        ..d
    };
    if ![opts.band, opts.step, opts.max, opts.tol]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0)
    {
        usage_error(
            "--band, --step, --max and --tol must be positive (for example --step 0.1 --max 1.6 --tol 0.002)".into(),
        );
    }
    opts
}

/// `loopsim reproduce PAPER`: runs the paper's comparison, prints the report and writes it.
fn cmd_reproduce(paper: Paper, o: &PaperOptions) -> loopsim::Result<ExitCode> {
    use loopsim::papers::{cart_pendulum, dob, motor_drive, three_rrr, two_wheel};
    let report = match paper {
        Paper::TwoWheel => {
            let opts = two_wheel_options(o);
            two_wheel::reproduce(&o.load(&two_wheel::DEFAULT_SCENARIOS)?, &opts)?
        }
        Paper::Motor => {
            let (scales, window) = motor_options(o);
            motor_drive::reproduce(&o.load(&motor_drive::DEFAULT_SCENARIOS)?, &scales, window)?
        }
        Paper::ThreeRrr => {
            o.only(paper, &["--window-start-s"]);
            let start = o.window_start_s.unwrap_or(three_rrr::STEADY_WINDOW_START_S);
            if !start.is_finite() {
                usage_error("--window-start-s must be a finite time, s".into());
            }
            three_rrr::reproduce(&o.load(&three_rrr::DEFAULT_SCENARIOS)?, start)?
        }
        Paper::CartPendulum => cart_pendulum::reproduce(&cart_pendulum_options(o))?,
        Paper::Dob => {
            o.only(paper, &[]);
            o.bundled_only(paper);
            dob::reproduce(&dob::Options::default())?
        }
    };
    let json = o.format.json();
    if json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_markdown());
    }
    if let Some(prefix) = &o.out {
        write_tables(prefix, &report, json)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A deprecated verb: says what replaces it, then does the same.
fn cmd_deprecated(verb: &str, paper: Paper, o: &PaperOptions) -> loopsim::Result<ExitCode> {
    eprintln!(
        "warning: `loopsim {verb}` is deprecated and will be removed; use `loopsim {}` (same options)",
        paper.command()
    );
    cmd_reproduce(paper, o)
}

fn main() -> ExitCode {
    // OpenBLAS on one thread, its load-time worker pool stopped: a run that solves no LMI keeps
    // no thread spinning, and a design's numbers do not depend on the machine's core count.
    loopsim::synth::lmi::single_threaded_blas();
    let cli = Cli::parse();
    loopsim::synth::cache::set_dir(design_cache_dir());
    match execute(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Where solved LMI problems are kept: `LOOPSIM_CACHE_DIR` (empty or `off`: no cache), else
/// `$XDG_CACHE_HOME/loopsim/lmi`, else `~/.cache/loopsim/lmi`.
fn design_cache_dir() -> Option<PathBuf> {
    match std::env::var_os("LOOPSIM_CACHE_DIR") {
        Some(v) if v.is_empty() || v == "off" => None,
        Some(v) => Some(PathBuf::from(v)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|base| base.join("loopsim").join("lmi")),
    }
}

fn execute(command: Command) -> loopsim::Result<ExitCode> {
    match command {
        Command::Run {
            scenario,
            out,
            connect,
            no_save,
            realtime,
            format,
        } => cmd_run(
            &scenario,
            RunArgs {
                out,
                connect: connect.as_deref(),
                no_save,
                realtime,
            },
            format,
        ),
        Command::Reproduce { paper, options } => cmd_reproduce(paper, &options),
        Command::Study(o) => cmd_deprecated("study", Paper::TwoWheel, &o),
        Command::Drive(o) => cmd_deprecated("drive", Paper::Motor, &o),
        Command::Tracking(o) => cmd_deprecated("tracking", Paper::ThreeRrr, &o),
        Command::Synth { spec, out } => cmd_synth(&spec, out),
        Command::Inspect {
            recording,
            scenario,
            csv,
            series,
            format,
        } => cmd_inspect(&recording, scenario, csv.as_deref(), &series, format),
        Command::Compare {
            a,
            b,
            abs_tol,
            rel_tol,
            format,
        } => cmd_compare(&a, &b, abs_tol, rel_tol, format),
        Command::Test {
            paths,
            junit,
            jobs,
            format,
        } => cmd_test(paths, junit.as_deref(), jobs_or_cores(jobs), format),
        Command::Region {
            scenario,
            state,
            band,
            step,
            max,
            tol,
        } => cmd_region(&scenario, &state, [band, step, max, tol]),
        Command::Validate { scenario, format } => cmd_validate(&scenario, format),
        Command::Report(args) => cmd_report(args),
        Command::Sweep(args) => match args.action {
            Some(SweepAction::Merge { out, inputs }) => cmd_sweep_merge(&out, &inputs),
            None => cmd_sweep(&args),
        },
    }
}

/// Where `loopsim run` sends its recording, and its pace.
struct RunArgs<'a> {
    out: Option<PathBuf>,
    connect: Option<&'a str>,
    no_save: bool,
    realtime: Option<f64>,
}

/// `loopsim run`: runs headless, prints the summary, saves and/or streams the recording.
fn cmd_run(scenario: &Path, args: RunArgs, format: FormatArg) -> loopsim::Result<ExitCode> {
    let RunArgs {
        out,
        connect,
        no_save,
        realtime,
    } = args;
    let s = Scenario::load(scenario)?;
    let file = if no_save || out.as_deref() == Some(Path::new("none")) {
        None
    } else {
        out.or_else(|| s.file.recording.path.clone())
    };
    let outputs = loopsim::runner::RunOutputs {
        recording: file.as_deref(),
        viewer: connect,
        keep_traces: false,
        realtime,
    };
    let report = loopsim::runner::run(&s, &outputs)?;
    if format.json() {
        print_json(&report)?;
    } else {
        print!("{}", report.summary());
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let diverged = report.divergences();
    for e in &diverged {
        eprintln!("error: {e}");
    }
    if !diverged.is_empty() {
        eprintln!("  note: the recording keeps everything up to that point");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// A `--realtime` factor: a finite number > 0.
fn parse_realtime(text: &str) -> std::result::Result<f64, String> {
    match text.parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!(
            "`{text}` is not a pace factor; give a number > 0 (1 = real time, 2 = twice as fast)"
        )),
    }
}

/// `loopsim synth`: solves a design spec and writes its gains file.
fn cmd_synth(spec: &Path, out: Option<PathBuf>) -> loopsim::Result<ExitCode> {
    let s = loopsim::design::Spec::load(spec)?;
    let report = s.solve()?;
    print!("{}", report.text());
    if let Some(path) = out.or_else(|| s.gains_path()) {
        let text = toml::to_string(&report.gains_file()).expect("gains serialise");
        let header = format!("# written by `loopsim synth {}`\n", spec.display());
        std::fs::write(&path, header + &text)
            .map_err(|e| loopsim::Error::io("cannot write gains", &path, e))?;
        println!("gains written to {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `loopsim inspect --format json`: the summary, the stored scenario (with --scenario) and the
/// CSV written (with --csv).
#[derive(serde::Serialize)]
struct InspectJson<'a> {
    #[serde(flatten)]
    summary: &'a loopsim::inspect::InspectSummary,
    #[serde(skip_serializing_if = "Option::is_none")]
    scenario_toml: Option<Option<&'a str>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    csv: Option<CsvWritten<'a>>,
}

/// A CSV file `inspect --csv` wrote.
#[derive(serde::Serialize)]
struct CsvWritten<'a> {
    path: &'a Path,
    series: usize,
}

/// `loopsim inspect`: what a recording holds, optionally its scenario and a CSV export.
fn cmd_inspect(
    recording: &Path,
    scenario: bool,
    csv: Option<&Path>,
    series: &[String],
    format: FormatArg,
) -> loopsim::Result<ExitCode> {
    let (rec, summary) = loopsim::inspect::summarize(recording)?;
    let stored = rec.texts.get("meta/scenario").map(String::as_str);
    if format.json() {
        let written = match csv {
            Some(out) => Some(CsvWritten {
                path: out,
                series: loopsim::inspect::write_csv(&rec, series, out)?,
            }),
            None => None,
        };
        print_json(&InspectJson {
            summary: &summary,
            scenario_toml: scenario.then_some(stored),
            csv: written,
        })?;
        return Ok(ExitCode::SUCCESS);
    }
    print!("{}", summary.text());
    if scenario {
        println!("--- meta/scenario ---\n{}", stored.unwrap_or("(none)"));
    }
    if let Some(out) = csv {
        let n = loopsim::inspect::write_csv(&rec, series, out)?;
        println!("{n} series written to {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `loopsim compare`: exit 0 if every matching series agrees within the tolerances, 1 if not.
fn cmd_compare(
    a: &Path,
    b: &Path,
    abs_tol: f64,
    rel_tol: f64,
    format: FormatArg,
) -> loopsim::Result<ExitCode> {
    if !(abs_tol >= 0.0 && rel_tol >= 0.0) {
        return Err(loopsim::Error::Input {
            location: loopsim::error::Location::file(a),
            message: "tolerances must be non-negative".into(),
            help: Some("pass --abs-tol and --rel-tol ≥ 0".into()),
        });
    }
    let ra = loopsim::record::read::read_recording(a)?;
    let rb = loopsim::record::read::read_recording(b)?;
    let c = loopsim::inspect::compare(&ra, &rb, abs_tol, rel_tol);
    if format.json() {
        print_json(&c)?;
    } else {
        print!("{}", c.text());
    }
    Ok(if c.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `loopsim test`: runs scenarios and checks their [expect] bounds.
fn cmd_test(
    paths: Vec<PathBuf>,
    junit: Option<&Path>,
    jobs: usize,
    format: FormatArg,
) -> loopsim::Result<ExitCode> {
    let paths = if paths.is_empty() {
        vec![PathBuf::from("scenarios")]
    } else {
        paths
    };
    let files = loopsim::expect::collect(&paths)?;
    let results = loopsim::sweep::pool(jobs)?.install(|| loopsim::expect::run_tests(&files));
    let code = loopsim::expect::exit_code(&paths, &results)?;
    if format.json() {
        print_json(&loopsim::expect::TestReport::new(&results))?;
    } else {
        print!("{}", loopsim::expect::report_text(&results));
    }
    if let Some(path) = junit {
        std::fs::write(path, loopsim::expect::junit_xml(&results))
            .map_err(|e| loopsim::Error::io("cannot write JUnit XML", path, e))?;
    }
    Ok(ExitCode::from(code as u8))
}

/// `loopsim region`: the largest converging initial value of a state, per plant.
fn cmd_region(
    scenario: &Path,
    state: &str,
    [band, step, max, tol]: [f64; 4],
) -> loopsim::Result<ExitCode> {
    if !(band > 0.0 && step > 0.0 && max > 0.0 && tol > 0.0) {
        return Err(loopsim::Error::Input {
            location: loopsim::error::Location::file(scenario),
            message: "band, step, max and tol must be positive".into(),
            help: Some("for example --step 0.1 --max 3.1 --tol 0.001".into()),
        });
    }
    let s = Scenario::load(scenario)?;
    for r in loopsim::region::convergence_region(&s, state, band, step, max, tol)? {
        // A scan that found no failure has no boundary: the region is at least its end.
        match r.first_failure {
            Some(f) => println!(
                "{:<10} converges from {state}(0) ≤ {:.4} (first failure at {f:.4}; {} runs)",
                r.plant.name(),
                r.largest,
                r.runs
            ),
            None => println!(
                "{:<10} converges from {state}(0) ≥ {:.4} (no failure up to the scan's end --max {max}; {} runs)",
                r.plant.name(),
                r.largest,
                r.runs
            ),
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `loopsim validate`: builds a scenario without running it and prints what it holds.
fn cmd_validate(scenario: &Path, format: FormatArg) -> loopsim::Result<ExitCode> {
    let v = loopsim::validate::validate(scenario)?;
    if format.json() {
        print_json(&v)?;
    } else {
        print!("{}", v.text());
    }
    for w in &v.warnings {
        eprintln!("warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}

/// `loopsim sweep`: runs a sweep (or one shard), prints its summary, writes its table.
fn cmd_sweep(args: &SweepArgs) -> loopsim::Result<ExitCode> {
    use loopsim::sweep::{Record, RunOptions, Sweep};
    let path = args.sweep.as_deref().expect("clap requires the sweep file");
    let sweep = Sweep::load(path)?;
    let jobs = jobs_or_cores(args.jobs);
    let prefix = args.out.clone().unwrap_or_else(|| {
        let name = sweep.spec.name();
        PathBuf::from(match args.shard {
            Some(s) => format!("{name}.shard-{}-of-{}", s.index, s.count),
            None => name,
        })
    });
    let record = match args.record {
        RecordArg::Every => Record::Every,
        RecordArg::Failed => Record::Failed,
        RecordArg::None => Record::None,
    };
    let record_dir = (record != Record::None).then(|| with_suffix(&prefix, ".runs"));
    if let Some(dir) = &record_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| loopsim::Error::io("cannot create the recordings' folder", dir, e))?;
    }
    let start = std::time::Instant::now();
    let table = sweep.run(&RunOptions {
        jobs,
        shard: args.shard,
        record,
        record_dir: record_dir.clone(),
        progress: true,
    })?;
    let elapsed = start.elapsed().as_secs_f64();
    let summary = loopsim::sweep::summary::summarize(&sweep, &table, elapsed, jobs);
    if args.format.json() {
        let (parquet, csv) = write_table(&table, &prefix, false)?;
        print_json(&SweepJson {
            summary: &summary,
            parquet: &parquet,
            csv: &csv,
            recordings: record_dir.as_deref(),
        })?;
    } else {
        print!("{}", summary.text());
        write_table(&table, &prefix, true)?;
        if let Some(dir) = record_dir {
            println!("recordings {}", dir.display());
        }
    }
    // A sweep none of whose runs could run is bad input (a key every run sets wrongly, say).
    let errors = loopsim::sweep::summary::first_error(&table);
    let ran_none = table.rows() > 0
        && table.column("error").is_some_and(|c| match &c.values {
            loopsim::sweep::table::Values::Str(v) => v.iter().all(Option::is_some),
            _ => false,
        });
    if let (true, Some((_, why))) = (ran_none, errors) {
        eprintln!("error: no run of the sweep could run; the first said:\n{why}");
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}

/// `PREFIX` + suffix (`runs/a` + `.csv` → `runs/a.csv`).
fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut p = prefix.to_path_buf().into_os_string();
    p.push(suffix);
    PathBuf::from(p)
}

/// `loopsim sweep --format json`: the summary and the files written.
#[derive(serde::Serialize)]
struct SweepJson<'a> {
    #[serde(flatten)]
    summary: &'a loopsim::sweep::summary::SweepSummary,
    parquet: &'a Path,
    csv: &'a Path,
    /// The folder of the runs' recordings (--record every or failed).
    recordings: Option<&'a Path>,
}

/// Writes PREFIX.parquet and PREFIX.csv, says where when `say`, and returns the two paths.
fn write_table(
    table: &loopsim::sweep::table::Table,
    prefix: &Path,
    say: bool,
) -> loopsim::Result<(PathBuf, PathBuf)> {
    let parquet = with_suffix(prefix, ".parquet");
    table.write_parquet(&parquet)?;
    let csv = with_suffix(prefix, ".csv");
    table.write_csv(&csv)?;
    if say {
        println!("written    {} and {}", parquet.display(), csv.display());
    }
    Ok((parquet, csv))
}

/// `loopsim sweep merge`: joins shard tables into the whole sweep's table.
fn cmd_sweep_merge(out: &Path, inputs: &[PathBuf]) -> loopsim::Result<ExitCode> {
    use loopsim::sweep::table::Table;
    let mut tables = Vec::new();
    for input in inputs {
        let path = match input.extension().and_then(|e| e.to_str()) {
            Some("parquet" | "csv") => input.clone(),
            _ => with_suffix(input, ".parquet"),
        };
        let table = if path.extension().is_some_and(|e| e == "csv") {
            Table::read_csv(&path)?
        } else {
            Table::read_parquet(&path)?
        };
        tables.push((path, table));
    }
    let merged = Table::merge(tables)?;
    let prefix = match out.extension().and_then(|e| e.to_str()) {
        Some("parquet" | "csv") => out.with_extension(""),
        _ => out.to_path_buf(),
    };
    println!("merged     {} shards, {} runs", inputs.len(), merged.rows());
    write_table(&merged, &prefix, true)?;
    Ok(ExitCode::SUCCESS)
}

/// `--jobs N`, or one thread per core.
fn jobs_or_cores(jobs: Option<u16>) -> usize {
    jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, usize::from),
        usize::from,
    )
}

/// `loopsim report`: writes the HTML page of a recording, a sweep table or a reproduction (run
/// first, for `report reproduce`).
fn cmd_report(args: ReportArgs) -> loopsim::Result<ExitCode> {
    let (input, out) = match args.action {
        Some(ReportAction::Reproduce { paper, mut options }) => {
            let name = paper.command().trim_start_matches("reproduce ");
            let prefix = options
                .out
                .get_or_insert_with(|| PathBuf::from(name))
                .clone();
            cmd_reproduce(paper, &options)?;
            (
                with_suffix(&prefix, ".json"),
                Some(with_suffix(&prefix, ".html")),
            )
        }
        None => (args.input.expect("clap requires INPUT"), args.out),
    };
    let built = loopsim::report::build(&input)?;
    let out = out.unwrap_or_else(|| loopsim::report::default_out(&input));
    loopsim::report::write(&built, &out)?;
    println!(
        "written    {} ({} plots, {} KB)",
        out.display(),
        built.plots,
        built.html.len().div_ceil(1024)
    );
    Ok(ExitCode::SUCCESS)
}
