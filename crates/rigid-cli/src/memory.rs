//! In-memory inputs and outputs for the commands: names that stand for files.
//!
//! A command reads its inputs with `common::open(ctx, NAME)` and writes its output with
//! `common::create_output(ctx, NAME, …)`. On the command line every NAME is a path. A caller
//! that runs a command on data in memory (the Python package) registers, in the context's
//! [`Memory`], a [`Reader`] under each input's NAME and a [`MemoryOutput`] under the output's;
//! the command then reads and writes those, with the same rows, columns, checks and messages
//! (which name the input by its NAME, e.g. `table: column 'x', row 3: …`). The notes a command
//! would print on stderr (warnings) are kept instead, for the caller to hand on.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use rigid_arrow::{MemoryOutput, Reader};

use crate::common::{CliError, Res};

/// The registered inputs and outputs and the kept notes.
#[derive(Default)]
struct Registry {
    inputs: HashMap<String, Reader>,
    input_names: HashSet<String>,
    outputs: HashMap<String, MemoryOutput>,
    notes: Vec<String>,
}

/// In-memory inputs and outputs by name, shared by the clones of a context; inactive (the
/// default) on the command line, where every name is a path.
#[derive(Clone, Default)]
pub struct Memory(Option<Arc<Mutex<Registry>>>);

impl std::fmt::Debug for Memory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            None => f.write_str("Memory(inactive)"),
            Some(r) => {
                let r = r.lock().unwrap_or_else(PoisonError::into_inner);
                f.debug_struct("Memory")
                    .field("inputs", &r.input_names)
                    .field("outputs", &r.outputs.keys().collect::<Vec<_>>())
                    .finish_non_exhaustive()
            }
        }
    }
}

impl Memory {
    /// An active, empty registry.
    #[must_use]
    pub fn new() -> Self {
        Self(Some(Arc::default()))
    }

    fn registry(&self) -> Option<MutexGuard<'_, Registry>> {
        self.0
            .as_ref()
            .map(|r| r.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Whether inputs and outputs are in memory (not on the command line).
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.0.is_some()
    }

    /// Registers `reader` as the input `name` (read once). Does nothing when inactive.
    pub fn add_input(&self, name: &str, reader: Reader) {
        if let Some(mut r) = self.registry() {
            r.input_names.insert(name.to_owned());
            r.inputs.insert(name.to_owned(), reader);
        }
    }

    /// Registers an output `name` and returns it, to take its batches from once the command
    /// finished (an inactive registry keeps nothing: the output is never filled).
    pub fn add_output(&self, name: &str) -> MemoryOutput {
        let out = MemoryOutput::new();
        if let Some(mut r) = self.registry() {
            r.outputs.insert(name.to_owned(), out.clone());
        }
        out
    }

    /// The input `name`, taken out (`None`: not an in-memory input, a path).
    ///
    /// # Errors
    /// A data error when it was read already (one input read twice by one command).
    pub fn take_input(&self, name: &str) -> Res<Option<Reader>> {
        let Some(mut r) = self.registry() else {
            return Ok(None);
        };
        match r.inputs.remove(name) {
            Some(reader) => Ok(Some(reader)),
            None if r.input_names.contains(name) => Err(CliError::data(format!(
                "{name}: an in-memory input can be read only once"
            ))),
            None => Ok(None),
        }
    }

    /// Whether `name` is an in-memory input (registered, read or not).
    #[must_use]
    pub fn has_input(&self, name: &str) -> bool {
        self.registry()
            .is_some_and(|r| r.input_names.contains(name))
    }

    /// The in-memory output `name` (`None`: a path).
    #[must_use]
    pub fn output(&self, name: &str) -> Option<MemoryOutput> {
        self.registry().and_then(|r| r.outputs.get(name).cloned())
    }

    /// Whether `name` is an in-memory output.
    #[must_use]
    pub fn has_output(&self, name: &str) -> bool {
        self.output(name).is_some()
    }

    /// Keeps the note `msg` when active (returns `false` when inactive: print it).
    pub fn keep_note(&self, msg: &str) -> bool {
        match self.registry() {
            Some(mut r) => {
                r.notes.push(msg.to_owned());
                true
            }
            None => false,
        }
    }

    /// The notes kept so far, taken out.
    #[must_use]
    pub fn take_notes(&self) -> Vec<String> {
        self.registry()
            .map(|mut r| std::mem::take(&mut r.notes))
            .unwrap_or_default()
    }
}
