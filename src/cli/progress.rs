//! Progress of long steps on stderr, and the main job's observer that shows it.

use std::sync::Mutex;

use hinfgen::job::{Observer, Stage};

/// A long step's progress on stderr (the ε search's solves, the simulation's tasks): a
/// bar on a terminal, and otherwise (piped, CI) a line "<what>: done/total <unit>,
/// elapsed" at most once a second and at the end, so a long step is never silent.
/// Hidden when `show` is false (e.g. for `--json`).
pub(crate) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// (start, last line printed, done, total) when not on a terminal.
    plain: Option<std::sync::Mutex<(std::time::Instant, std::time::Instant, usize, usize)>>,
    what: &'static str,
    unit: &'static str,
}

impl Progress {
    pub(crate) fn new(show: bool, what: &'static str, unit: &'static str) -> Progress {
        use std::io::IsTerminal;
        let (bar, plain) = if !show {
            (None, None)
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(0);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "  {what} {{bar:30}} {{pos}}/{{len}} {unit} {{elapsed}}"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            (Some(bar), None)
        } else {
            let now = std::time::Instant::now();
            (None, Some(std::sync::Mutex::new((now, now, 0, 0))))
        };
        Progress {
            bar,
            plain,
            what,
            unit,
        }
    }

    pub(crate) fn update(&self, done: usize, total: usize) {
        if let Some(bar) = &self.bar {
            if total > 0 {
                bar.set_length(total as u64);
            }
            bar.set_position(done as u64);
        }
        if let Some(m) = &self.plain {
            if let Ok(mut t) = m.lock() {
                let now = std::time::Instant::now();
                (t.2, t.3) = (done, total);
                if now.duration_since(t.1).as_secs_f64() >= 1.0 {
                    t.1 = now;
                    self.line(done, total, now.duration_since(t.0));
                }
            }
        }
    }

    fn line(&self, done: usize, total: usize, elapsed: std::time::Duration) {
        let of = if total > 0 {
            format!("/{total}")
        } else {
            String::new()
        };
        eprintln!(
            "  {}: {done}{of} {}, {:.1} s",
            self.what,
            self.unit,
            elapsed.as_secs_f64()
        );
    }

    pub(crate) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if let Some(Ok(t)) = self.plain.as_ref().map(|m| m.lock()) {
            if t.2 > 0 {
                self.line(t.2, t.3, t.0.elapsed());
            }
        }
    }
}

/// The main job's stages as progress lines: a [`Progress`] per stage, started when the
/// stage first reports.
pub(crate) struct JobProgress {
    current: Mutex<Option<(Stage, Progress)>>,
}

impl JobProgress {
    pub(crate) fn new() -> JobProgress {
        JobProgress {
            current: Mutex::new(None),
        }
    }
}

fn labels(stage: Stage) -> (&'static str, &'static str) {
    match stage {
        Stage::Search => ("ε search", "solves"),
        Stage::Gate => ("gate", "runs"),
        Stage::Experiments => ("simulate", "tasks"),
        Stage::Baseline => ("the same spec without its options", "tasks"),
    }
}

impl Observer for JobProgress {
    fn progress(&self, stage: Stage, done: usize, total: usize) {
        let Ok(mut current) = self.current.lock() else {
            return;
        };
        if current.as_ref().is_none_or(|(s, _)| *s != stage) {
            if let Some((_, p)) = current.take() {
                p.finish();
            }
            let (what, unit) = labels(stage);
            *current = Some((stage, Progress::new(true, what, unit)));
        }
        if let Some((_, p)) = current.as_ref() {
            p.update(done, total);
        }
    }

    fn finished(&self, stage: Stage) {
        if let Ok(mut current) = self.current.lock() {
            if current.as_ref().is_some_and(|(s, _)| *s == stage) {
                if let Some((_, p)) = current.take() {
                    p.finish();
                }
            }
        }
    }
}
