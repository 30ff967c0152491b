//! A run's controller process: started without a shell, its standard error kept
//! (the last lines go into a failed run's sentence), killed with its process group
//! when the run ends in any way (it exited, stopped, failed, an error or a panic of
//! the campaign) by dropping it, so nothing it started outlives its run unless it
//! left the group (`setsid`). If the campaign itself dies (SIGKILL), the kernel
//! kills the process (`PR_SET_PDEATHSIG`), but not the processes it started: no one
//! is left to kill its group (a shell wrapper should `exec` its controller).

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The most bytes of standard error kept: the end of it.
const STDERR_KEPT: usize = 4096;
/// The lines of standard error a failure sentence quotes.
const STDERR_LINES: usize = 3;
/// How long to wait for the reader of standard error to see its end after the exit.
const STDERR_GRACE: Duration = Duration::from_millis(200);

/// The end of a process's standard error, and whether it was read to its end.
#[derive(Default)]
struct Tail {
    bytes: Vec<u8>,
    closed: bool,
}

/// A running controller process.
pub struct ControllerProcess {
    child: Child,
    tail: Arc<Mutex<Tail>>,
    exited: Option<ExitStatus>,
}

impl ControllerProcess {
    /// Starts `argv` with `env` added to this process's environment; standard input
    /// and output are closed, standard error kept.
    pub fn start(argv: &[String], env: &[(&str, String)]) -> Result<Self, String> {
        let mut command = Command::new(&argv[0]);
        // Its own process group, so that a kill reaches what it started (a shell
        // wrapper's children) and a terminal's Ctrl-C reaches the campaign only, which
        // stops and kills it.
        // SAFETY: getpid, prctl and getppid are async-signal-safe system calls.
        let campaign = unsafe { libc::getpid() };
        unsafe {
            command.pre_exec(move || {
                // Dies with the campaign; if the campaign died already, do not start.
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 || libc::getppid() != campaign {
                    return Err(std::io::Error::other("the campaign is gone"));
                }
                Ok(())
            });
        }
        command
            .process_group(0)
            .args(&argv[1..])
            .envs(env.iter().map(|(k, v)| (*k, v.as_str())))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command
            .spawn()
            .map_err(|e| format!("the controller command {} could not be started: {e}", argv[0]))?;
        let tail = Arc::new(Mutex::new(Tail::default()));
        if let Some(mut stderr) = child.stderr.take() {
            let tail = tail.clone();
            // Detached: a grandchild that inherited the pipe may keep it open.
            std::thread::spawn(move || {
                let mut buffer = [0u8; 1024];
                while let Ok(n @ 1..) = stderr.read(&mut buffer) {
                    let mut t = tail.lock().unwrap_or_else(|p| p.into_inner());
                    t.bytes.extend_from_slice(&buffer[..n]);
                    let excess = t.bytes.len().saturating_sub(STDERR_KEPT);
                    t.bytes.drain(..excess);
                }
                tail.lock().unwrap_or_else(|p| p.into_inner()).closed = true;
            });
        }
        Ok(ControllerProcess {
            child,
            tail,
            exited: None,
        })
    }

    /// How it exited, if it has (it does not wait).
    pub fn exited(&mut self) -> Option<ExitStatus> {
        if self.exited.is_none() {
            self.exited = self.child.try_wait().ok().flatten();
        }
        self.exited
    }

    /// Kills its process group (what it started and left running, also after it
    /// exited) and it, if it still runs, and reaps it.
    pub fn kill(&mut self) {
        // SAFETY: kill has no memory preconditions. The group is the child's own: its
        // id is not given to another process while the group has a member, and an
        // empty group is refused (ESRCH).
        unsafe { libc::kill(-(self.child.id() as libc::pid_t), libc::SIGKILL) };
        if self.exited().is_none() {
            let _ = self.child.kill();
            self.exited = self.child.wait().ok();
        }
    }

    /// The last lines of its standard error, joined with " / ", or "" if it wrote none.
    pub fn stderr_tail(&self) -> String {
        let start = Instant::now();
        while !self.tail.lock().unwrap_or_else(|p| p.into_inner()).closed && start.elapsed() < STDERR_GRACE {
            std::thread::sleep(Duration::from_millis(2));
        }
        let t = self.tail.lock().unwrap_or_else(|p| p.into_inner());
        let text = String::from_utf8_lossy(&t.bytes);
        let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        let tail = lines[lines.len().saturating_sub(STDERR_LINES)..].join(" / ");
        printable(&tail)
    }
}

/// `text` with every control character escaped (`\u{1b}`), tabs as spaces: what a
/// process wrote goes into a sentence a terminal shows, where an escape sequence or a
/// backspace could recolour or hide the rest.
fn printable(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\t' => out.push(' '),
            c if c.is_control() => out.extend(c.escape_default()),
            c => out.push(c),
        }
    }
    out
}

impl Drop for ControllerProcess {
    fn drop(&mut self) {
        self.kill();
    }
}

/// How a process exited, as a phrase: "exited with status 3", "was killed by signal 9".
pub fn describe_exit(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with status {code}"),
        (None, Some(signal)) => format!("was killed by signal {signal}"),
        (None, None) => "ended".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::printable;

    #[test]
    fn control_characters_of_a_process_are_escaped() {
        assert_eq!(
            printable("\x1b[31mRED\x1b[0m\u{8}\u{8}EVIL\0\tend"),
            "\\u{1b}[31mRED\\u{1b}[0m\\u{8}\\u{8}EVIL\\u{0} end"
        );
        assert_eq!(printable("plain words, Ünïcode"), "plain words, Ünïcode");
    }
}
