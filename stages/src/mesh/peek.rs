//! Vertex and face counts of a mesh file without parsing it: OFF and PLY headers, OBJ `v`/`f`
//! lines. Used to estimate an item's memory before admitting it; `None` when the header
//! cannot be read (the parser then reports the problem).

use std::path::Path;

/// `(vertices, faces)` as the file declares them (PLY/OFF) or counts them (OBJ lines).
pub fn peek_counts(name: &str, bytes: &[u8]) -> Option<(u64, u64)> {
    let ext = Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "off" => peek_off(bytes),
        "ply" => peek_ply(bytes),
        "obj" => Some(peek_obj(bytes)),
        _ => None,
    }
}

fn peek_off(bytes: &[u8]) -> Option<(u64, u64)> {
    let head = std::str::from_utf8(&bytes[..bytes.len().min(4096)])
        .or_else(|e| std::str::from_utf8(&bytes[..e.valid_up_to()]))
        .ok()?;
    let mut tokens = head
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    let first = tokens.next()?;
    let nv = if first.ends_with("OFF") {
        tokens.next()?.parse().ok()?
    } else {
        first.parse().ok()?
    };
    Some((nv, tokens.next()?.parse().ok()?))
}

fn peek_ply(bytes: &[u8]) -> Option<(u64, u64)> {
    let end = bytes.windows(10).position(|w| w == b"end_header")?;
    let head = std::str::from_utf8(&bytes[..end]).ok()?;
    let mut counts = (None, None);
    for line in head.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        if let ["element", what, n] = t.as_slice() {
            let n = n.parse().ok();
            match *what {
                "vertex" => counts.0 = n,
                "face" => counts.1 = n,
                _ => {}
            }
        }
    }
    Some((counts.0?, counts.1.unwrap_or(0)))
}

fn peek_obj(bytes: &[u8]) -> (u64, u64) {
    let (mut v, mut f) = (0, 0);
    for line in bytes.split(|&b| b == b'\n') {
        match line {
            [b'v', b' ' | b'\t', ..] => v += 1,
            [b'f', b' ' | b'\t', ..] => f += 1,
            _ => {}
        }
    }
    (v, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_come_from_headers_and_lines() {
        assert_eq!(peek_counts("a.off", b"OFF\n# c\n8 12 0\n"), Some((8, 12)));
        assert_eq!(peek_counts("a.off", b"OFF 3 1 0\n0 0 0\n"), Some((3, 1)));
        assert_eq!(peek_counts("a.off", b"COFF\r\n4 2 0\r\n"), Some((4, 2)));
        let ply = b"ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nelement face 7\nend_header\n";
        assert_eq!(peek_counts("a.ply", ply), Some((5, 7)));
        assert_eq!(
            peek_counts("a.obj", b"v 0 0 0\nv 1 0 0\nvt 0 0\nv 0 1 0\nf 1 2 3\n"),
            Some((3, 1))
        );
        assert_eq!(peek_counts("a.off", b"garbage"), None);
        assert_eq!(peek_counts("a.stl", b""), None);
    }
}
