//! Where a measurement was made: the commit, the machine (CPU model, cores, memory) and the
//! thread count, written at the head of every results file a benchmark writes, so that a
//! figure can be traced to the code and the machine that produced it.

use std::process::Command;

/// The commit, machine and threads of this process.
#[derive(Clone, Debug)]
pub struct Provenance {
    /// `git rev-parse --short=12 HEAD` of the source tree, `-dirty` when tracked files were
    /// modified, or `unknown` outside a checkout.
    pub commit: String,
    /// `model name` of `/proc/cpuinfo`, or `unknown`.
    pub cpu: String,
    /// Logical cores the OS reports.
    pub cores: usize,
    /// `MemTotal` of `/proc/meminfo`, in GiB (0 when unknown).
    pub memory_gib: f64,
    /// Threads of the numerics (the rayon pool).
    pub threads: usize,
}

impl Provenance {
    /// Reads the commit of the tree this binary was built from, and this machine.
    pub fn here() -> Self {
        let repo = env!("CARGO_MANIFEST_DIR");
        let git = |args: &[&str]| {
            Command::new("git")
                .arg("-C")
                .arg(repo)
                .args(args)
                .output()
                .ok()
                .filter(|o| o.status.success())
                .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        };
        let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
            Some(c) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
                Some(s) if !s.is_empty() => format!("{c}-dirty"),
                _ => c,
            },
            None => "unknown".into(),
        };
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let cpu = cpuinfo
            .lines()
            .find_map(|l| {
                l.strip_prefix("model name")
                    .map(|r| r.trim_start_matches([' ', '\t', ':']))
            })
            .unwrap_or("unknown")
            .to_string();
        let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
        let kib: f64 = meminfo
            .lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|r| r.split_whitespace().next())
            .and_then(|k| k.parse().ok())
            .unwrap_or(0.0);
        Self {
            commit,
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            memory_gib: kib / (1 << 20) as f64,
            threads: rayon::current_num_threads(),
        }
    }

    /// One line: `commit …, CPU, N cores, M GiB, T threads`.
    pub fn line(&self) -> String {
        format!(
            "symflow {}, {}, {} cores, {:.1} GiB, {} threads",
            self.commit, self.cpu, self.cores, self.memory_gib, self.threads
        )
    }

    /// The head of a CSV results file: the line as a `#` comment (`pandas.read_csv(…,
    /// comment="#")` skips it).
    pub fn csv_comment(&self) -> String {
        format!("# {}\n", self.line())
    }
}

/// This machine's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else `localhost`),
/// reduced to `[A-Za-z0-9.-]` so that it can stand in a file name.
pub fn hostname() -> String {
    let raw = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default();
    let clean: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect();
    if clean.is_empty() {
        "localhost".into()
    } else {
        clean
    }
}
