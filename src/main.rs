//! The `loopsim` command line: run and validate scenarios headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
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
        #[arg(long, value_name = "FILE.rrd")]
        out: Option<PathBuf>,
    },
    /// Solve a controller/estimator design problem (LQR, H∞, H2, pole regions, PDC, Kalman).
    Synth {
        /// The design spec (TOML).
        spec: PathBuf,
        /// Where to write the gains (overrides the spec's [output] gains).
        #[arg(long, value_name = "FILE.toml")]
        out: Option<PathBuf>,
    },
    /// Check a scenario (and its URDF and controller design) without running it.
    Validate {
        /// The scenario file (TOML).
        scenario: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn execute(command: Command) -> loopsim::Result<ExitCode> {
    match command {
        Command::Run { scenario, out } => {
            let s = Scenario::load(&scenario)?;
            let report = loopsim::runner::run(&s, out.as_deref())?;
            print!("{}", report.summary());
            if let Some(e) = report.divergence() {
                eprintln!("error: {e}");
                eprintln!("  note: the recording keeps everything up to that point");
                return Ok(ExitCode::from(1));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Synth { spec, out } => {
            let s = loopsim::design::Spec::load(&spec)?;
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
        Command::Validate { scenario } => {
            let s = Scenario::load(&scenario)?;
            let setup = s.build()?;
            let layout = setup.model.layout();
            println!("{}: ok", scenario.display());
            println!(
                "  model      {:?} from {}",
                s.file.model.kind,
                setup.robot.path.display()
            );
            let states: Vec<String> = layout
                .states
                .iter()
                .map(|v| format!("{} [{}]", v.name, v.unit))
                .collect();
            let inputs: Vec<String> = layout
                .inputs
                .iter()
                .map(|v| format!("{} [{}], |u| ≤ {}", v.name, v.unit, v.limit))
                .collect();
            println!("  states     {}", states.join(", "));
            println!("  inputs     {}", inputs.join(", "));
            println!("  controller {}", setup.controller.describe());
            println!(
                "  run        {} steps of {} s on {:?}",
                setup.steps, s.file.physics.dt_s, setup.plants
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
