//! Progress for long commands: a bar on a terminal, a line at every tenth of the way in a log.

use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar over `total` (simulated seconds, actions, or 1 for a fraction); without a terminal (a
/// log file, CI), where the bar draws nothing, a line at every tenth of the way instead.
pub struct Progress {
    bar: ProgressBar,
    total: f64,
    /// What follows the message in a line (` simulated` for simulated time).
    unit: &'static str,
    tenths: u64,
    started: std::time::Instant,
}

impl Progress {
    pub fn new(total: f64, label: &str, unit: &'static str) -> Self {
        let bar = ProgressBar::new((total * 1000.0).round() as u64);
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "{{prefix}} [{{bar:40}}] {{msg}}{unit}, {{elapsed_precise}} elapsed, ETA {{eta}}"
            ))
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        Self { bar, total, unit, tenths: 0, started: std::time::Instant::now() }
    }

    /// No terminal: the bar draws nothing and lines come instead.
    #[cfg_attr(not(feature = "learner"), allow(dead_code))] // only `train` asks
    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }

    /// A new total (the work shrank: some of it was found done, e.g. a cached run).
    pub fn set_total(&mut self, total: f64) {
        if total != self.total {
            self.total = total;
            self.bar.set_length((total * 1000.0).round() as u64);
        }
    }

    pub fn set(&mut self, x: f64, message: String) {
        self.bar.set_position((x * 1000.0).round() as u64);
        if self.bar.is_hidden() && crossed_tenth(&mut self.tenths, x, self.total) {
            let elapsed = self.started.elapsed().as_secs_f64();
            eprintln!("{}: {message}{}, {elapsed:.0} s elapsed", self.bar.prefix(), self.unit);
        }
        self.bar.set_message(message);
    }

    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}

/// Whether `x` of `total` has reached a tenth of the way past `tenths` (the last one a line was
/// printed for), which it then becomes: a log's progress lines.
pub fn crossed_tenth(tenths: &mut u64, x: f64, total: f64) -> bool {
    let tenth = (10.0 * x / total).floor() as u64;
    let crossed = tenth > *tenths;
    if crossed {
        *tenths = tenth;
    }
    crossed
}
