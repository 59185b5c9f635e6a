//! Progress of long work (training, drives, renders): a bar on a terminal, plain lines in a log.
//!
//! The bar is drawn on standard error when it is a terminal. Otherwise (a log file, a pipe) the
//! same progress goes to standard error as a plain line at the start, every [`LINE_EVERY`] of wall
//! time and at the end, so a log shows the work moving instead of minutes of silence.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Wall time between two plain progress lines.
pub const LINE_EVERY: Duration = Duration::from_secs(10);

/// A progress indicator of `total` units.
pub struct Progress {
    label: String,
    unit: String,
    total: u64,
    pos: u64,
    msg: String,
    bar: Option<ProgressBar>,
    last_line: Option<Instant>,
}

impl Progress {
    /// A bar on a terminal, plain lines otherwise. `label` starts each plain line (the command's
    /// name); `unit` follows the counts (`steps`, `m`, `frames`).
    pub fn new(label: &str, total: u64, unit: &str) -> Self {
        Self::with_terminal(label, total, unit, std::io::stderr().is_terminal())
    }

    /// As [`Progress::new`], with the choice between bar (`terminal`) and plain lines given.
    pub fn with_terminal(label: &str, total: u64, unit: &str, terminal: bool) -> Self {
        let bar = terminal.then(|| {
            let b = ProgressBar::new(total);
            let template = format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{msg}}");
            b.set_style(
                ProgressStyle::with_template(&template)
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            label: label.into(),
            unit: unit.into(),
            total,
            pos: 0,
            msg: String::new(),
            bar,
            last_line: None,
        }
    }

    /// Moves to `pos` units done.
    pub fn set_position(&mut self, pos: u64) {
        self.pos = pos;
        if let Some(b) = &self.bar {
            b.set_position(pos);
        }
        self.maybe_line();
    }

    /// Adds `n` units done.
    pub fn inc(&mut self, n: u64) {
        self.set_position(self.pos + n);
    }

    /// The text after the counts (a speed, the latest test result).
    pub fn set_message(&mut self, msg: String) {
        if let Some(b) = &self.bar {
            b.set_message(msg.clone());
        }
        self.msg = msg;
    }

    /// Prints a line of its own (above the bar on a terminal).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{}: {line}", self.label),
        }
    }

    /// The plain progress line as it stands.
    pub fn line(&self) -> String {
        let pct = if self.total > 0 { 100.0 * self.pos as f64 / self.total as f64 } else { 100.0 };
        let msg = if self.msg.is_empty() { String::new() } else { format!(", {}", self.msg) };
        format!("{}: {}/{} {} ({pct:.0} %){msg}", self.label, self.pos, self.total, self.unit)
    }

    fn maybe_line(&mut self) {
        if self.bar.is_some() {
            return;
        }
        if self.last_line.is_none_or(|t| t.elapsed() >= LINE_EVERY) {
            eprintln!("{}", self.line());
            self.last_line = Some(Instant::now());
        }
    }

    /// Clears the bar, or prints the last plain line.
    pub fn finish(self) {
        match &self.bar {
            Some(b) => b.finish_and_clear(),
            None => eprintln!("{} done", self.line()),
        }
    }
}
