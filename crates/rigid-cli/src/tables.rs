//! The commands on Arrow tables in memory, for the Python package (`rigid.arrow`): a command
//! by name, its input tables, and its flags by name (`quat_order` for `--quat-order`), run as
//! the command line runs it — the same clap definition parses the flags, the same command code
//! reads, checks and writes, so rows, columns, checks and messages are the CLI's
//! (`CONVENTIONS.md`, "The command line"). The inputs are named like files in messages: `table`
//! (the one input), `a` and `b` (`compose`, `align`), `scan` and `traj` (`deskew`), a flag's
//! own name for a table given to a flag that takes a file (`poses`); the output is `output`.

use arrow_array::RecordBatch;
use arrow_schema::{ArrowError, SchemaRef};
use clap::{ArgAction, CommandFactory, Parser};
use rigid_arrow::{MemoryOutput, MemorySource, Reader};

use crate::cli::{Cli, Command};
use crate::common::{CliError, Ctx};
use crate::memory::Memory;
use crate::run::{context, ctx_of, run};

/// The name of the output in messages.
pub const OUTPUT: &str = "output";

/// One command callable on tables: its name here, the CLI command it runs, the names of its
/// positional inputs, and whether it gives a report (`--json`) instead of a table.
#[derive(Clone, Copy, Debug)]
pub struct Spec {
    /// The function's name (`transform`, `relative`, …).
    pub name: &'static str,
    /// The CLI command.
    pub command: &'static str,
    /// The positional inputs, in the CLI's order.
    pub inputs: &'static [&'static str],
    /// `inspect` and `validate`: a JSON report, no table.
    pub report: bool,
}

/// Every command that reads tables and writes a table or a report.
pub const COMMANDS: &[Spec] = &[
    spec("transform", &["table"], false),
    spec("convert", &["table"], false),
    spec("compose", &["a", "b"], false),
    spec("invert", &["table"], false),
    spec("relative", &["table"], false),
    spec("accumulate", &["table"], false),
    spec("integrate", &["table"], false),
    spec("deskew", &["scan", "traj"], false),
    spec("average", &["table"], false),
    spec("align", &["a", "b"], false),
    spec("validate", &["table"], true),
    spec("inspect", &["table"], true),
];

const fn spec(name: &'static str, inputs: &'static [&'static str], report: bool) -> Spec {
    Spec {
        name,
        command: name,
        inputs,
        report,
    }
}

/// The command `name` ([`COMMANDS`]).
#[must_use]
pub fn find(name: &str) -> Option<&'static Spec> {
    COMMANDS.iter().find(|s| s.name == name)
}

/// Flags of the CLI that have no meaning for a table in memory: the output's format and
/// compression, the report format, and the global flags (`threads` is the caller's pool).
const NOT_FOR_TABLES: &[&str] = &["format", "compression", "json", "quiet", "threads", "help"];

/// A table handed to a command: its schema and its batches, read as the command goes (any
/// iterator of record batches: an Arrow C stream, a `RecordBatchReader`, a `Vec`'s).
pub struct Table {
    /// The schema of every batch.
    pub schema: SchemaRef,
    /// The batches.
    pub batches: Box<dyn Iterator<Item = Result<RecordBatch, ArrowError>> + Send>,
}

impl Table {
    /// A table of `schema` without rows.
    #[must_use]
    pub fn empty(schema: SchemaRef) -> Self {
        Self {
            schema,
            batches: Box::new(std::iter::empty()),
        }
    }

    /// The input named `label` in messages.
    fn source(self, label: &str) -> Reader {
        Reader::from_source(Box::new(MemorySource::from_iter(
            label,
            self.schema,
            self.batches,
        )))
    }
}

/// A flag's value.
pub enum Value {
    /// A switch (`--inverse`): on or off.
    Switch(bool),
    /// A value as the command line takes it (`1,0,0,1,0,0,0`, `wxyz`, `0.5`).
    Text(String),
    /// A table, for a flag that takes a file (`--poses`).
    Table(Table),
    /// Not given (Python's `None`).
    Absent,
}

/// Why a command on tables failed.
#[derive(Debug)]
pub enum TablesError {
    /// An unknown command or flag, or a value of the wrong kind for its flag (Python's
    /// `TypeError`).
    Type(String),
    /// The command's own error, as the CLI reports it (code 2: usage, 1: data).
    Cli(CliError),
}

impl From<CliError> for TablesError {
    fn from(e: CliError) -> Self {
        Self::Cli(e)
    }
}

/// What a command gave.
#[derive(Debug)]
pub enum Outcome {
    /// The output table: its schema and batches.
    Table(SchemaRef, Vec<RecordBatch>),
    /// The report, as the CLI's `--json` (one JSON object).
    Report(String),
}

/// A finished command: what it gave and the notes (warnings) the CLI would have printed.
#[derive(Debug)]
pub struct Ran {
    /// The table or report.
    pub outcome: Outcome,
    /// The messages the CLI prints on stderr (`warning: …`).
    pub notes: Vec<String>,
}

/// How a flag of the CLI command `command` takes its value: `Some(true)` a switch, `Some(false)`
/// a value; `None` when the command has no such flag for tables. `name` is the flag's long name
/// with `_` for `-` (`quat_order`).
#[must_use]
pub fn flag_kind(command: &str, name: &str) -> Option<bool> {
    let long = name.replace('_', "-");
    if NOT_FOR_TABLES.contains(&long.as_str()) {
        return None;
    }
    let cli = Cli::command();
    let sub = cli.find_subcommand(command)?;
    let arg = sub
        .get_arguments()
        .find(|a| !a.is_positional() && a.get_long() == Some(long.as_str()))?;
    Some(matches!(
        arg.get_action(),
        ArgAction::SetTrue | ArgAction::SetFalse
    ))
}

/// A clap error as one line: its first paragraph (the error and the arguments it names, before
/// the usage and the tips), without the `error: ` prefix.
fn clap_message(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let head: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.is_empty() && !l.starts_with("Usage:"))
        .collect();
    let line = head.join(" ");
    line.strip_prefix("error: ").unwrap_or(&line).to_owned()
}

/// Runs the command `name` on the tables `inputs` (one per [`Spec::inputs`], in order) with
/// the flags `flags` (by name as [`flag_kind`] takes them).
///
/// # Errors
/// [`TablesError::Type`] for an unknown command or flag, a value of the wrong kind for its flag
/// or a wrong number of inputs; [`TablesError::Cli`] for everything the CLI reports (a usage
/// error with code 2, a data error with code 1). A report of failing rows (`validate`) is not
/// an error: its `ok` says so.
pub fn run_tables(
    name: &str,
    inputs: Vec<Table>,
    flags: Vec<(String, Value)>,
) -> Result<Ran, TablesError> {
    execute(name, inputs, flags).0
}

/// [`run_tables`], and the command's in-memory output (`None` for a report, or when the command
/// stopped before one was registered).
fn execute(
    name: &str,
    inputs: Vec<Table>,
    flags: Vec<(String, Value)>,
) -> (Result<Ran, TablesError>, Option<MemoryOutput>) {
    let Some(spec) = find(name) else {
        return (Err(TablesError::Type(format!("no command '{name}'"))), None);
    };
    let memory = Memory::new();
    let output = (!spec.report).then(|| memory.add_output(OUTPUT));
    let result = prepare(spec, &memory, inputs, flags).and_then(|argv| {
        let outcome = dispatch(&argv, &memory, output.as_ref())?;
        Ok(Ran {
            outcome,
            notes: memory.take_notes(),
        })
    });
    (result, output)
}

/// The command line of `spec` with its inputs and flags registered in `memory`.
fn prepare(
    spec: &Spec,
    memory: &Memory,
    inputs: Vec<Table>,
    flags: Vec<(String, Value)>,
) -> Result<Vec<String>, TablesError> {
    let name = spec.name;
    if inputs.len() != spec.inputs.len() {
        return Err(TablesError::Type(format!(
            "{name}() takes {} table(s), got {}",
            spec.inputs.len(),
            inputs.len()
        )));
    }
    let mut argv: Vec<String> = vec!["rigid".to_owned(), spec.command.to_owned()];
    for (label, source) in spec.inputs.iter().zip(inputs) {
        memory.add_input(label, source.source(label));
        argv.push((*label).to_owned());
    }
    if !spec.report {
        argv.push(OUTPUT.to_owned());
    }
    for (flag, value) in flags {
        let Some(switch) = flag_kind(spec.command, &flag) else {
            return Err(TablesError::Type(format!(
                "{name}() got an unexpected keyword argument '{flag}'"
            )));
        };
        let long = flag.replace('_', "-");
        match (switch, value) {
            (_, Value::Absent) | (true, Value::Switch(false)) => {}
            (true, Value::Switch(true)) => argv.push(format!("--{long}")),
            (true, _) => {
                return Err(TablesError::Type(format!(
                    "{name}(): {flag} takes True or False"
                )));
            }
            (false, Value::Switch(_)) => {
                return Err(TablesError::Type(format!(
                    "{name}(): {flag} takes a value, not True or False"
                )));
            }
            (false, Value::Text(t)) => argv.push(format!("--{long}={t}")),
            (false, Value::Table(source)) => {
                if spec.inputs.contains(&flag.as_str()) || flag == OUTPUT {
                    return Err(TablesError::Type(format!(
                        "{name}(): {flag} cannot take a table"
                    )));
                }
                memory.add_input(&flag, source.source(&flag));
                argv.push(format!("--{long}={flag}"));
            }
        }
    }
    if spec.report {
        argv.push("--json".to_owned());
    }
    Ok(argv)
}

/// Parses `argv` as the CLI does and runs the command over `memory`.
fn dispatch(
    argv: &[String],
    memory: &Memory,
    output: Option<&MemoryOutput>,
) -> Result<Outcome, TablesError> {
    let cli = Cli::try_parse_from(argv).map_err(|e| CliError::usage(clap_message(&e)))?;
    let ctx = Ctx {
        memory: memory.clone(),
        ..ctx_of(&cli.global)
    };
    Ok(match cli.command {
        Command::Inspect { ref input, .. } => {
            let ctx = context(&ctx, &cli.command)?;
            Outcome::Report(crate::commands::inspect::report(&ctx, input, true)?)
        }
        Command::Validate {
            ref input,
            tolerance,
            ..
        } => {
            let ctx = context(&ctx, &cli.command)?;
            let r = crate::commands::validate::validate(&ctx, input, tolerance)?;
            Outcome::Report(r.to_json())
        }
        command => {
            run(&ctx, command)?;
            let out = output
                .and_then(MemoryOutput::take)
                .ok_or_else(|| CliError::data(format!("{OUTPUT}: the command wrote no output")))?;
            Outcome::Table(out.0, out.1)
        }
    })
}

/// The schema the command `name` writes for inputs of the schemas `inputs` and the flags
/// `flags`, without data: the command run on zero rows up to the point where it creates its
/// output, whose schema is fixed there (an error about the missing rows after that point, such
/// as `average`'s "no rotations to average", does not change it). A table given to a flag
/// counts by its schema only.
///
/// # Errors
/// As [`run_tables`] for anything found before the output is created (a missing column, a bad
/// flag); [`TablesError::Type`] for a report command; the command's data error when it cannot
/// tell its output without rows (`align`, which needs points to align).
pub fn output_schema(
    name: &str,
    inputs: &[SchemaRef],
    flags: Vec<(String, Value)>,
) -> Result<SchemaRef, TablesError> {
    if find(name).is_some_and(|s| s.report) {
        return Err(TablesError::Type(format!(
            "{name} gives a report, not a table: it has no output schema"
        )));
    }
    let sources: Vec<Table> = inputs.iter().map(|s| Table::empty(s.clone())).collect();
    let flags = flags
        .into_iter()
        .map(|(f, v)| match v {
            Value::Table(s) => {
                let t = Value::Table(Table::empty(s.schema));
                (f, t)
            }
            v => (f, v),
        })
        .collect();
    let (result, output) = execute(name, sources, flags);
    match (result, output.and_then(|o| o.created_schema())) {
        (_, Some(schema)) => Ok(schema),
        (Err(e), None) => Err(e),
        (Ok(_), None) => Err(TablesError::Cli(CliError::data(format!(
            "{name}: no output schema without rows"
        )))),
    }
}

#[cfg(test)]
#[path = "tables/tests.rs"]
mod tests;
