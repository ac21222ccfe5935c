//! The error of a bad command line, pipeline or profile: `main` maps it to exit code 2
//! ([`crate::exit::USAGE`]). Commands and the profile loader raise it; nothing here depends
//! on them.

/// A usage error (exit code 2), with its message.
#[derive(Debug)]
pub struct PlanUsage(pub String);

impl std::fmt::Display for PlanUsage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlanUsage {}
