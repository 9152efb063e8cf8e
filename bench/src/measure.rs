//! One measurement: one engine on one input in a fresh child process, observed from outside.
//!
//! The child loads the points and says `ready`; the parent reads the child's `VmRSS` from
//! `/proc/<pid>/status` (the baseline: program plus loaded input), resets its peak-RSS counter
//! (`echo 5 > /proc/<pid>/clear_refs`) and says `go`; the child runs the timed call and says
//! `done <seconds>`, keeping its result; the parent reads `VmHWM` (peak RSS since the reset).
//! Peak memory of the call, output included, is `VmHWM − baseline`. Only then may the child
//! dump its mesh for validation. This module never interprets the mesh.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// What one measurement saw.
#[derive(Clone, Debug, Default)]
pub struct Sample {
    /// Seconds of the triangulation call, timed inside the child.
    pub seconds: f64,
    /// `VmHWM − VmRSS(after load)` in bytes.
    pub peak_bytes: u64,
    /// Whether the peak counter could be reset after loading (else the peak includes loading).
    pub peak_reset: bool,
    /// CPU seconds of the child during the call, read from `/proc` (see `cpu_seconds`); much
    /// less than `seconds` means the child waited for a core.
    pub cpu_seconds: f64,
    /// The `key=value` extras of the `done` line.
    pub extras: Vec<(String, String)>,
}

/// A running engine process.
struct Proc {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<String>,
    timeout: Duration,
}

impl Proc {
    fn spawn(mut cmd: Command, timeout: Duration) -> Result<Proc, String> {
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
        let stdin = child.stdin.take().expect("piped stdin");
        let stdout = child.stdout.take().expect("piped stdout");
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Ok(Proc {
            child,
            stdin,
            lines,
            timeout,
        })
    }

    fn send(&mut self, msg: &str) -> Result<(), String> {
        writeln!(self.stdin, "{msg}")
            .and_then(|_| self.stdin.flush())
            .map_err(|e| format!("engine process gone ({e})"))
    }

    /// The next line, which must start with `word`; an `error ...` line, EOF or timeout is an error.
    fn expect(&mut self, word: &str) -> Result<String, String> {
        match self.lines.recv_timeout(self.timeout) {
            Ok(line) if line.starts_with(word) => Ok(line[word.len()..].trim().to_string()),
            Ok(line) if line.starts_with("error") => Err(line[5..].trim().to_string()),
            Ok(line) => Err(format!("unexpected reply {line:?} (wanted {word})")),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(format!(
                "no {word} within {} s (killed)",
                self.timeout.as_secs()
            )),
            Err(_) => {
                let status = self.child.wait().map(|s| s.to_string()).unwrap_or_default();
                Err(format!("engine process ended before {word} ({status})"))
            }
        }
    }

    fn status_kb(&self, key: &str) -> Result<u64, String> {
        let pid = self.child.id();
        let text = std::fs::read_to_string(format!("/proc/{pid}/status"))
            .map_err(|e| format!("/proc/{pid}/status: {e}"))?;
        text.lines()
            .find_map(|l| {
                l.strip_prefix(key).and_then(|r| {
                    r.trim_start_matches(':')
                        .split_whitespace()
                        .next()?
                        .parse()
                        .ok()
                })
            })
            .ok_or_else(|| format!("no {key} in /proc/{pid}/status"))
    }

    /// CPU time so far in seconds, all threads: the nanosecond on-CPU times of
    /// `/proc/<pid>/task/*/schedstat`, or else user + system ticks of `/proc/<pid>/stat`.
    fn cpu_seconds(&self) -> Result<f64, String> {
        let pid = self.child.id();
        let mut ns = 0u64;
        let mut seen = false;
        if let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
            for t in tasks.flatten() {
                let text = std::fs::read_to_string(t.path().join("schedstat")).unwrap_or_default();
                if let Some(v) = text
                    .split_whitespace()
                    .next()
                    .and_then(|v| v.parse::<u64>().ok())
                {
                    ns += v;
                    seen = true;
                }
            }
        }
        if seen {
            return Ok(ns as f64 * 1e-9);
        }
        let text = std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .map_err(|e| format!("/proc/{pid}/stat: {e}"))?;
        // Fields after the command name (which is in parentheses and may hold spaces):
        // state is field 3, utime field 14, stime field 15.
        let rest = text.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
        let f: Vec<&str> = rest.split_whitespace().collect();
        match (
            f.get(11).and_then(|v| v.parse::<u64>().ok()),
            f.get(12).and_then(|v| v.parse::<u64>().ok()),
        ) {
            (Some(u), Some(s)) => Ok((u + s) as f64 / clock_ticks_per_second()),
            _ => Err(format!("cannot read CPU times from /proc/{pid}/stat")),
        }
    }

    fn reset_peak(&self) -> bool {
        std::fs::write(format!("/proc/{}/clear_refs", self.child.id()), "5").is_ok()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        // Ends only this measurement's own child (if it is still there), by its handle.
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = writeln!(self.stdin, "exit");
            let _ = self.stdin.flush();
            std::thread::sleep(Duration::from_millis(20));
            if matches!(self.child.try_wait(), Ok(None)) {
                let _ = self.child.kill();
            }
        }
        let _ = self.child.wait();
    }
}

/// Runs one measurement. With `dump`, the child then writes its mesh there (after the
/// measurement, outside the timed region and after the peak was read).
pub fn measure(cmd: Command, timeout: Duration, dump: Option<&Path>) -> Result<Sample, String> {
    let after: Vec<(String, &str)> = dump
        .map(|path| (format!("dump {}", path.display()), "dumped"))
        .into_iter()
        .collect();
    measure_then(cmd, timeout, &after).map(|(s, _)| s)
}

/// Runs one measurement, then (after the peak was read) sends each `(message, reply word)` of
/// `after` in turn and collects the rest of each reply line.
pub fn measure_then(
    cmd: Command,
    timeout: Duration,
    after: &[(String, &str)],
) -> Result<(Sample, Vec<String>), String> {
    let mut p = Proc::spawn(cmd, timeout)?;
    p.expect("ready")?;
    let base_kb = p.status_kb("VmRSS")?;
    let peak_reset = p.reset_peak();
    let cpu0 = p.cpu_seconds()?;
    p.send("go")?;
    let done = p.expect("done")?;
    let hwm_kb = p.status_kb("VmHWM")?;
    let cpu1 = p.cpu_seconds()?;
    let mut words = done.split_whitespace();
    let seconds: f64 = words
        .next()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("bad done line {done:?}"))?;
    let extras = words
        .filter_map(|w| w.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let mut replies = Vec::new();
    for (msg, word) in after {
        p.send(msg)?;
        replies.push(p.expect(word)?);
    }
    p.send("exit")?;
    let _ = p.child.wait();
    let sample = Sample {
        seconds,
        peak_bytes: hwm_kb.saturating_sub(base_kb) * 1024,
        peak_reset,
        cpu_seconds: (cpu1 - cpu0).max(0.0),
        extras,
    };
    Ok((sample, replies))
}

/// `getconf CLK_TCK` (100 on Linux unless told otherwise).
pub fn clock_ticks_per_second() -> f64 {
    static TCK: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *TCK.get_or_init(|| {
        Command::new("getconf")
            .arg("CLK_TCK")
            .output()
            .ok()
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or(100.0)
    })
}
