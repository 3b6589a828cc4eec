//! The `hinfgen` command line: parses the arguments and dispatches to one function per
//! command (src/cli/); every pipeline step is the library's.

mod cli;

use std::process::ExitCode;

use clap::Parser;

use cli::args::{Cli, Command};
use cli::{commands, Failure};

fn main() -> ExitCode {
    hinfgen::lever::set_names(cli::flag);
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Check { urdf, spec, base }) => commands::check(&urdf, spec.as_deref(), base),
        Some(Command::Init { urdf, base, out }) => commands::init(&urdf, base, out.as_deref()),
        Some(Command::Dynamics {
            urdf,
            at,
            gravity,
            base,
            json,
        }) => commands::dynamics(&urdf, &at, gravity, base, json),
        Some(Command::Linearize {
            urdf,
            spec,
            method,
            static_states,
            project,
            json,
        }) => commands::linearize(&urdf, spec.as_deref(), method, static_states, project, json),
        Some(Command::Synthesize {
            urdf,
            spec,
            search,
            static_states,
            json,
        }) => commands::synthesize(&urdf, spec.as_deref(), search, static_states, json),
        Some(Command::Report {
            urdf,
            spec,
            out,
            no_timings,
            overwrite_edits,
        }) => commands::report(
            &urdf,
            spec.as_deref(),
            out.as_deref(),
            !no_timings,
            commands::edits(overwrite_edits),
        ),
        Some(Command::Simulate {
            urdf,
            spec,
            design,
            experiment,
            substeps,
            model_links,
            noise,
            all,
            scalar,
            json,
        }) => {
            let opts = hinfgen::job::SimulateOptions {
                experiment,
                substeps,
                model_links,
                noise,
                roa_all: all,
                scalar,
                json,
            };
            commands::simulate(&urdf, spec.as_deref(), design.as_deref(), &opts)
        }
        None => match &cli.main.urdf {
            Some(urdf) => commands::main_job(&cli.main, urdf),
            None => Err(Failure::Message(
                "no URDF given: run `hinfgen robots/quadruped.urdf`, or `hinfgen --help`".into(),
            )),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Diagnostic(r)) => {
            eprintln!("{r:?}");
            ExitCode::FAILURE
        }
        Err(Failure::Message(m)) => {
            eprintln!("error: {m}");
            ExitCode::FAILURE
        }
    }
}
