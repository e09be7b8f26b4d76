//! Progress on stderr for long commands: a redrawn line or bar on a terminal;
//! when stderr is a file or a pipe (a batch job's log), plain lines every few
//! seconds with the elapsed time and an ETA, never carriage returns.
//!
//! The plain-line interval is 5 s; `DERAIL_PROGRESS_EVERY_S` overrides it (for
//! tests and for logs that want more or fewer lines).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Plain-line interval when stderr is not a terminal, s.
pub fn plain_interval() -> Duration {
    let s = std::env::var("DERAIL_PROGRESS_EVERY_S")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(5.0);
    Duration::from_secs_f64(s)
}

/// Whether stderr is a terminal.
pub fn stderr_is_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// `12.3 s`, `4 min 05 s`.
pub fn format_duration(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 59.95 {
        format!("{s:.1} s")
    } else {
        let whole = s.round() as u64;
        format!("{} min {:02} s", whole / 60, whole % 60)
    }
}

/// ETA from the fraction done and the time elapsed (None before any progress).
pub fn eta(done: f64, elapsed: Duration) -> Option<Duration> {
    (done > 0.0 && done.is_finite())
        .then(|| Duration::from_secs_f64(elapsed.as_secs_f64() * (1.0 - done.min(1.0)) / done))
}

/// A progress bar over `len` units (sweep runs). On a terminal it is drawn by
/// indicatif; otherwise a background thread prints `k/n runs, elapsed, ETA`
/// lines until [`Bar::finish`].
pub struct Bar {
    /// The bar the work increments.
    pub pb: ProgressBar,
    stop: Arc<AtomicBool>,
    lines: Option<std::thread::JoinHandle<()>>,
}

impl Bar {
    /// A bar over `len` `unit`s.
    pub fn new(len: u64, unit: &'static str) -> Bar {
        let stop = Arc::new(AtomicBool::new(false));
        if stderr_is_terminal() {
            let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
            let template =
                format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed}} elapsed, ETA {{eta}}");
            if let Ok(style) = ProgressStyle::with_template(&template) {
                pb.set_style(style);
            }
            return Bar {
                pb,
                stop,
                lines: None,
            };
        }
        let pb = ProgressBar::hidden();
        pb.set_length(len);
        let (p, s) = (pb.clone(), stop.clone());
        let every = plain_interval();
        let lines = std::thread::spawn(move || {
            let start = Instant::now();
            let mut next = every;
            while !s.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(20).min(every));
                if start.elapsed() < next {
                    continue;
                }
                next += every;
                let (k, n) = (p.position(), p.length().unwrap_or(0).max(1));
                let eta = eta(k as f64 / n as f64, start.elapsed())
                    .map_or("-".to_string(), format_duration);
                eprintln!(
                    "{k}/{n} {unit}, {} elapsed, ETA {eta}",
                    format_duration(start.elapsed())
                );
            }
        });
        Bar {
            pb,
            stop,
            lines: Some(lines),
        }
    }

    /// Stop drawing (clears a terminal bar; ends the plain lines).
    pub fn finish(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.lines.take() {
            let _ = h.join();
        }
        self.pb.finish_and_clear();
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Progress through simulated time (one run): a redrawn `t = … / … s` line on
/// a terminal every 0.5 s, plain lines with an ETA every few seconds otherwise.
pub struct TimeTicker {
    duration_s: f64,
    start: Instant,
    last: Instant,
    terminal: bool,
    every: Duration,
    drew: bool,
}

impl TimeTicker {
    /// A ticker for a run of `duration_s` simulated seconds.
    pub fn new(duration_s: f64) -> TimeTicker {
        let terminal = stderr_is_terminal();
        TimeTicker {
            duration_s,
            start: Instant::now(),
            last: Instant::now(),
            terminal,
            every: if terminal {
                Duration::from_millis(500)
            } else {
                plain_interval()
            },
            drew: false,
        }
    }

    /// Report simulated time `t_s`; `note` is appended (`(derailed)`).
    pub fn tick(&mut self, t_s: f64, note: &str) {
        if self.last.elapsed() < self.every {
            return;
        }
        self.last = Instant::now();
        if self.terminal {
            eprint!("\r  t = {t_s:.3} / {:.3} s{note}", self.duration_s);
            self.drew = true;
        } else {
            let eta = eta(t_s / self.duration_s, self.start.elapsed())
                .map_or("-".to_string(), format_duration);
            eprintln!(
                "t = {t_s:.3} / {:.3} s, {} elapsed, ETA {eta}{note}",
                self.duration_s,
                format_duration(self.start.elapsed())
            );
        }
    }

    /// Clear a drawn terminal line (nothing to do for plain lines).
    pub fn finish(&self) {
        if self.terminal && self.drew {
            eprint!("\r{:60}\r", "");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the ETA is elapsed·(1 − f)/f (half done after 10 s: 10 s to
    /// go), undefined before any progress; durations print in s below a minute
    /// and in min + s above.
    #[test]
    fn eta_and_durations() {
        assert_eq!(
            eta(0.5, Duration::from_secs(10)),
            Some(Duration::from_secs(10))
        );
        assert_eq!(eta(0.0, Duration::from_secs(10)), None);
        assert_eq!(format_duration(Duration::from_millis(12_340)), "12.3 s");
        assert_eq!(format_duration(Duration::from_secs(245)), "4 min 05 s");
    }
}
