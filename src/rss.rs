//! Peak resident memory of this process, where the OS gives it (Linux `/proc`).

/// Peak resident set size in bytes (`VmHWM`), or `None` off Linux.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak to the current RSS (Linux: `5` to `/proc/self/clear_refs`); returns
/// whether it worked, so that callers can say the peak is cumulative otherwise.
pub fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}
