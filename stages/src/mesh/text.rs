//! Line-oriented helpers shared by the text readers (OFF, OBJ, ASCII PLY).

use super::error::{MeshError, MeshErrorKind};

/// Yields `(1-based line number, content)` with `#` comments stripped, CR removed and blank
/// lines skipped.
pub(crate) struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
}

impl<'a> Lines<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Self {
            inner: text.lines().enumerate(),
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);
    fn next(&mut self) -> Option<Self::Item> {
        for (i, raw) in self.inner.by_ref() {
            let no_comment = raw.split('#').next().unwrap_or("");
            let line = no_comment.trim();
            if !line.is_empty() {
                return Some((i + 1, line));
            }
        }
        None
    }
}

/// Context for turning token problems into errors that name the source and line.
pub(crate) struct At<'a> {
    pub(crate) name: &'a str,
    pub(crate) line: usize,
}

impl At<'_> {
    pub(crate) fn err(&self, kind: MeshErrorKind) -> MeshError {
        MeshError::new(self.name, Some(self.line), kind)
    }

    pub(crate) fn syntax(&self, msg: impl Into<String>) -> MeshError {
        self.err(MeshErrorKind::Syntax(msg.into()))
    }

    /// Parses a finite coordinate of vertex `vertex`.
    pub(crate) fn coord(&self, tok: Option<&str>, vertex: u64) -> Result<f64, MeshError> {
        let tok = tok
            .ok_or_else(|| self.syntax(format!("vertex {vertex} has fewer than 3 coordinates")))?;
        let value: f64 = tok
            .parse()
            .map_err(|_| self.syntax(format!("vertex {vertex}: `{tok}` is not a number")))?;
        if !value.is_finite() {
            return Err(self.err(MeshErrorKind::NonFinite { vertex, value }));
        }
        Ok(value)
    }

    /// Parses a non-negative integer `what` (a count or an index).
    pub(crate) fn uint(&self, tok: Option<&str>, what: &str) -> Result<u64, MeshError> {
        let tok = tok.ok_or_else(|| self.syntax(format!("missing {what}")))?;
        tok.parse()
            .map_err(|_| self.syntax(format!("{what}: `{tok}` is not a non-negative integer")))
    }
}

/// Checks a 0-based index against the vertex count.
pub(crate) fn check_index(
    at: &At<'_>,
    index: i64,
    face: u64,
    n_verts: u64,
) -> Result<u32, MeshError> {
    if index < 0 || index as u64 >= n_verts {
        return Err(at.err(MeshErrorKind::IndexOutOfRange {
            face,
            index,
            n_verts,
        }));
    }
    Ok(index as u32)
}

/// Fan-triangulates a polygon `(p0, p1, …)` into `(p0, pi, pi+1)`.
pub(crate) fn fan(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    for i in 1..poly.len() - 1 {
        out.push([poly[0], poly[i], poly[i + 1]]);
    }
}
