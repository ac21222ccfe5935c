//! PLY reader: `ascii`, `binary_little_endian` and `binary_big_endian`; vertex `x, y, z` of any
//! scalar type; face lists (`vertex_indices` or `vertex_index`) with any integer count and
//! index types, fan-triangulated; every other element and property skipped.

use super::error::{MeshError, MeshErrorKind};
use super::text::{check_index, fan, At};
use super::Mesh;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
    fn is_int(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar(String, Scalar),
    List(String, Scalar, Scalar),
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Ascii,
    Binary { big_endian: bool },
}

/// Parses a PLY file's bytes. `name` is used in errors.
///
/// # Errors
/// Malformed headers, missing `x`/`y`/`z` or face list, truncated bodies, out-of-range indices,
/// non-finite coordinates, and element counts the file cannot hold (checked before allocating).
pub fn parse_ply(name: &str, bytes: &[u8]) -> Result<Mesh, MeshError> {
    parse_ply_coloured(name, bytes).map(|(mesh, _)| mesh)
}

/// A mesh and, when the file has them, its per-vertex colours.
pub type ColouredMesh = (Mesh, Option<Vec<[u8; 3]>>);

/// As [`parse_ply`], with the per-vertex colours when the vertices have `red`, `green` and
/// `blue` properties (each read as a number in 0–255 and rounded; `None` otherwise).
///
/// # Errors
/// As [`parse_ply`].
pub fn parse_ply_coloured(name: &str, bytes: &[u8]) -> Result<ColouredMesh, MeshError> {
    let (format, elements, body, body_line) = parse_header(name, bytes)?;
    let vertex = elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| {
            MeshError::new(
                name,
                None,
                MeshErrorKind::Syntax("no `element vertex` in the header".into()),
            )
        })?;
    let face = elements.iter().position(|e| e.name == "face");
    let xyz = ["x", "y", "z"].map(|c| {
        elements[vertex]
            .props
            .iter()
            .position(|p| matches!(p, Property::Scalar(n, _) if n == c))
    });
    let rgb = ["red", "green", "blue"].map(|c| {
        elements[vertex]
            .props
            .iter()
            .position(|p| matches!(p, Property::Scalar(n, _) if n == c))
    });
    let rgb = match rgb {
        [Some(r), Some(g), Some(b)] => Some([r, g, b]),
        _ => None,
    };
    let mut colours = Vec::new();
    let [Some(ix), Some(iy), Some(iz)] = xyz else {
        return Err(MeshError::new(
            name,
            None,
            MeshErrorKind::Syntax("`element vertex` lacks an x, y or z property".into()),
        ));
    };
    let face_list = match face {
        Some(f) => Some(
            elements[f]
                .props
                .iter()
                .position(|p| matches!(p, Property::List(n, _, _) if n == "vertex_indices" || n == "vertex_index"))
                .ok_or_else(|| {
                    MeshError::new(name, None, MeshErrorKind::Syntax("`element face` has no `vertex_indices` list".into()))
                })?,
        ),
        None => None,
    };
    // Lower bound on the body size, before allocating anything from header counts.
    let min_bytes = |e: &Element| -> u64 {
        let per: u64 = e
            .props
            .iter()
            .map(|p| match (format, p) {
                (Format::Ascii, _) => 2,
                (Format::Binary { .. }, Property::Scalar(_, s)) => s.size() as u64,
                (Format::Binary { .. }, Property::List(_, c, _)) => c.size() as u64,
            })
            .sum();
        per.max(1).saturating_mul(e.count)
    };
    let needed = elements
        .iter()
        .map(min_bytes)
        .fold(0u64, |a, b| a.saturating_add(b));
    if needed > body.len() as u64 {
        let nf = face.map_or(0, |f| elements[f].count);
        return Err(MeshError::new(
            name,
            None,
            MeshErrorKind::CountsExceedFile {
                vertices: elements[vertex].count,
                faces: nf,
                needed: needed + (bytes.len() - body.len()) as u64,
                size: bytes.len() as u64,
            },
        ));
    }
    let n_verts = elements[vertex].count;
    if n_verts > u32::MAX as u64 {
        return Err(MeshError::new(
            name,
            None,
            MeshErrorKind::TooMany {
                what: "vertices",
                count: n_verts,
                max: u32::MAX as u64,
            },
        ));
    }

    let mut reader = Reader::new(name, format, body, body_line);
    let mut positions = Vec::with_capacity(n_verts as usize);
    let mut faces = Vec::new();
    let mut poly = Vec::new();
    let mut values = Vec::new();
    for (ei, element) in elements.iter().enumerate() {
        for item in 0..element.count {
            reader.begin_record(element, item)?;
            for (pi, prop) in element.props.iter().enumerate() {
                match prop {
                    Property::Scalar(_, s) => {
                        let v = reader.scalar(*s)?;
                        if ei == vertex {
                            values.push((pi, v));
                        }
                    }
                    Property::List(_, count_ty, item_ty) => {
                        let count = reader.scalar(*count_ty)?;
                        if !(count >= 0.0) || count.fract() != 0.0 {
                            return Err(reader.err(MeshErrorKind::Syntax(format!(
                                "list length {count} is not a count"
                            ))));
                        }
                        let count = count as u64;
                        let is_faces = Some(ei) == face && Some(pi) == face_list;
                        if is_faces {
                            if count < 3 {
                                return Err(reader.err(MeshErrorKind::FaceTooSmall {
                                    face: item,
                                    corners: count,
                                }));
                            }
                            if !item_ty.is_int() {
                                return Err(reader.err(MeshErrorKind::Syntax(
                                    "face indices must be integers".into(),
                                )));
                            }
                            poly.clear();
                        }
                        for _ in 0..count {
                            let v = reader.scalar(*item_ty)?;
                            if is_faces {
                                let at = At {
                                    name,
                                    line: reader.line,
                                };
                                poly.push(check_index(&at, v as i64, item, n_verts).map_err(
                                    |mut e| {
                                        e.line = reader.line_opt();
                                        e
                                    },
                                )?);
                            }
                        }
                        if is_faces {
                            fan(&poly, &mut faces);
                        }
                    }
                }
            }
            reader.end_record()?;
            if ei == vertex {
                let get = |want: usize| {
                    values
                        .iter()
                        .find(|(p, _)| *p == want)
                        .map(|(_, v)| *v)
                        .unwrap_or(0.0)
                };
                let p = [get(ix), get(iy), get(iz)];
                if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
                    return Err(reader.err(MeshErrorKind::NonFinite {
                        vertex: item,
                        value,
                    }));
                }
                positions.push(p);
                if let Some(rgb) = rgb {
                    colours.push(rgb.map(|c| get(c).round().clamp(0.0, 255.0) as u8));
                }
                values.clear();
            }
        }
    }
    Ok((Mesh::new(positions, faces), rgb.map(|_| colours)))
}

/// A parsed header: the format, the elements, the body and the body's first line number.
type Header<'a> = (Format, Vec<Element>, &'a [u8], usize);

/// Splits off and parses the header; returns the body and the body's first line number.
fn parse_header<'a>(name: &str, bytes: &'a [u8]) -> Result<Header<'a>, MeshError> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(MeshError::new(
                name,
                None,
                MeshErrorKind::Syntax("the header has no `end_header` line".into()),
            ));
        };
        line_no += 1;
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| {
                MeshError::new(
                    name,
                    Some(line_no),
                    MeshErrorKind::Syntax("the header is not text".into()),
                )
            })?
            .trim();
        let at = At {
            name,
            line: line_no,
        };
        let mut t = line.split_whitespace();
        let key = t.next().unwrap_or("");
        if line_no == 1 {
            if key != "ply" {
                return Err(at.syntax(format!("expected a `ply` header, found `{line}`")));
            }
            continue;
        }
        match key {
            "format" => {
                format = Some(match t.next() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::Binary { big_endian: false },
                    Some("binary_big_endian") => Format::Binary { big_endian: true },
                    other => {
                        return Err(
                            at.syntax(format!("unknown PLY format `{}`", other.unwrap_or("")))
                        )
                    }
                })
            }
            "comment" | "obj_info" | "" => {}
            "element" => {
                let ename = t
                    .next()
                    .ok_or_else(|| at.syntax("`element` without a name"))?;
                let count = at.uint(t.next(), "element count")?;
                elements.push(Element {
                    name: ename.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            "property" => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| at.syntax("`property` before any `element`"))?;
                let ty = t.next().unwrap_or("");
                let scalar = |s: Option<&str>| {
                    let s = s.unwrap_or("");
                    Scalar::parse(s)
                        .ok_or_else(|| at.syntax(format!("unknown property type `{s}`")))
                };
                let prop = if ty == "list" {
                    let c = scalar(t.next())?;
                    let i = scalar(t.next())?;
                    if !c.is_int() {
                        return Err(at.syntax("a list's count type must be an integer type"));
                    }
                    Property::List(t.next().unwrap_or("").to_string(), c, i)
                } else {
                    Property::Scalar(t.next().unwrap_or("").to_string(), scalar(Some(ty))?)
                };
                el.props.push(prop);
            }
            "end_header" => break,
            other => return Err(at.syntax(format!("unknown header keyword `{other}`"))),
        }
    }
    let format = format.ok_or_else(|| {
        MeshError::new(
            name,
            None,
            MeshErrorKind::Syntax("the header has no `format` line".into()),
        )
    })?;
    Ok((format, elements, &bytes[pos..], line_no + 1))
}

/// Reads scalars from the body in either encoding, tracking the line in ASCII.
struct Reader<'a> {
    name: &'a str,
    format: Format,
    body: &'a [u8],
    pos: usize,
    line: usize,
    /// ASCII: the tokens of the current record's line.
    toks: std::str::SplitAsciiWhitespace<'a>,
    what: &'static str,
    expected: u64,
    item: u64,
}

impl<'a> Reader<'a> {
    fn new(name: &'a str, format: Format, body: &'a [u8], first_line: usize) -> Self {
        Self {
            name,
            format,
            body,
            pos: 0,
            line: first_line - 1,
            toks: "".split_ascii_whitespace(),
            what: "vertices",
            expected: 0,
            item: 0,
        }
    }

    fn line_opt(&self) -> Option<usize> {
        (self.format == Format::Ascii).then_some(self.line)
    }

    fn err(&self, kind: MeshErrorKind) -> MeshError {
        MeshError::new(self.name, self.line_opt(), kind)
    }

    fn truncated(&self) -> MeshError {
        MeshError::new(
            self.name,
            None,
            MeshErrorKind::Truncated {
                what: self.what,
                expected: self.expected,
                found: self.item,
            },
        )
    }

    fn begin_record(&mut self, element: &Element, item: u64) -> Result<(), MeshError> {
        self.what = match element.name.as_str() {
            "vertex" => "vertices",
            "face" => "faces",
            _ => "records",
        };
        self.expected = element.count;
        self.item = item;
        if self.format == Format::Ascii {
            loop {
                if self.pos >= self.body.len() {
                    return Err(self.truncated());
                }
                let len = self.body[self.pos..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .unwrap_or(self.body.len() - self.pos);
                let raw = &self.body[self.pos..self.pos + len];
                self.pos += len + 1;
                self.line += 1;
                let text = std::str::from_utf8(raw)
                    .map_err(|_| self.err(MeshErrorKind::Syntax("the body is not text".into())))?;
                if !text.trim().is_empty() {
                    self.toks = text.split_ascii_whitespace();
                    break;
                }
            }
        }
        Ok(())
    }

    fn end_record(&mut self) -> Result<(), MeshError> {
        if self.format == Format::Ascii && self.toks.next().is_some() {
            return Err(self.err(MeshErrorKind::Syntax(
                "more values on the line than the header declares".into(),
            )));
        }
        Ok(())
    }

    fn scalar(&mut self, ty: Scalar) -> Result<f64, MeshError> {
        match self.format {
            Format::Ascii => {
                let tok = self.toks.next().ok_or_else(|| {
                    self.err(MeshErrorKind::Syntax(
                        "fewer values on the line than the header declares".into(),
                    ))
                })?;
                let parsed = if ty.is_int() {
                    tok.parse::<i64>().map(|v| v as f64).ok()
                } else {
                    tok.parse::<f64>().ok()
                };
                parsed.ok_or(()).map_err(|()| {
                    self.err(MeshErrorKind::Syntax(format!(
                        "`{tok}` is not a valid {ty:?}"
                    )))
                })
            }
            Format::Binary { big_endian } => {
                let n = ty.size();
                let bytes = self
                    .body
                    .get(self.pos..self.pos + n)
                    .ok_or_else(|| self.truncated())?;
                self.pos += n;
                let mut buf = [0u8; 8];
                buf[..n].copy_from_slice(bytes);
                if big_endian {
                    buf[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => buf[0] as i8 as f64,
                    Scalar::U8 => buf[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([buf[0], buf[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([buf[0], buf[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(buf),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str =
        "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\n\
        property float y\nproperty float z\nproperty uchar red\nelement face 1\n\
        property list uchar int vertex_indices\nproperty uchar flags\nelement edge 1\n\
        property int vertex1\nproperty int vertex2\nend_header\n\
        0 0 0 255\n1 0 0 255\n1 1 0 255\n0 1 0 255\n4 0 1 2 3 7\n0 1\n";

    #[test]
    fn ascii_with_extra_properties_and_elements() {
        let m = parse_ply("t.ply", ASCII.as_bytes()).unwrap();
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
    }

    /// Writes the square of `ASCII` in binary with the given types and byte order.
    pub(crate) fn binary(big_endian: bool, double: bool, count_ty: &str, idx_ty: &str) -> Vec<u8> {
        let fmt = if big_endian {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let ft = if double { "double" } else { "float" };
        let mut out = format!(
            "ply\nformat {fmt} 1.0\nelement vertex 4\nproperty {ft} x\nproperty {ft} y\nproperty {ft} z\n\
             property short extra\nelement face 1\nproperty list {count_ty} {idx_ty} vertex_indices\nend_header\n"
        )
        .into_bytes();
        let put = |out: &mut Vec<u8>, b: Vec<u8>| {
            let mut b = b;
            if big_endian {
                b.reverse();
            }
            out.extend(b);
        };
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.5],
        ] {
            for c in p {
                put(
                    &mut out,
                    if double {
                        f64::to_le_bytes(c).to_vec()
                    } else {
                        f32::to_le_bytes(c as f32).to_vec()
                    },
                );
            }
            put(&mut out, (-3i16).to_le_bytes().to_vec());
        }
        let int = |v: u32, ty: &str| -> Vec<u8> {
            match ty {
                "uchar" | "char" => vec![v as u8],
                "ushort" | "short" => (v as u16).to_le_bytes().to_vec(),
                _ => v.to_le_bytes().to_vec(),
            }
        };
        put(&mut out, int(4, count_ty));
        for v in [0, 1, 2, 3] {
            put(&mut out, int(v, idx_ty));
        }
        out
    }

    #[test]
    fn binary_both_endians_float_double_and_index_types() {
        for be in [false, true] {
            for double in [false, true] {
                for (c, i) in [
                    ("uchar", "int"),
                    ("int", "uint"),
                    ("ushort", "short"),
                    ("uchar", "uchar"),
                ] {
                    let m = parse_ply("t.ply", &binary(be, double, c, i)).unwrap();
                    assert_eq!(
                        m.positions[3],
                        [0.0, 1.0, 0.5],
                        "be={be} double={double} {c} {i}"
                    );
                    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
                }
            }
        }
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        let e = |b: &[u8]| parse_ply("bad.ply", b).unwrap_err().to_string();
        let bin = binary(false, false, "uchar", "int");
        assert_eq!(
            e(&bin[..bin.len() - 3]),
            "bad.ply: the file ends after 0 of the 1 declared faces"
        );
        let short_ascii = &ASCII[..ASCII.find("1 1 0 255").unwrap()];
        let padded = short_ascii.replace(
            "0 0 0 255\n1 0 0 255",
            "0.0000000000 0.0000000000 0 255\n1.0000000000 0 0 255",
        );
        assert_eq!(
            e(padded.as_bytes()),
            "bad.ply: the file ends after 2 of the 4 declared vertices"
        );
        assert_eq!(
            e(&bin[..bin.len() - 30]),
            "bad.ply: the header declares 4 vertices and 1 faces, which need at least 247 bytes, but the file has only 233"
        );
        let bad_idx = ASCII.replace("4 0 1 2 3 7", "4 0 1 2 9 7");
        assert_eq!(
            e(bad_idx.as_bytes()),
            "bad.ply:20: face 0 refers to vertex 9, but the file has 4 vertices"
        );
        let nan = ASCII.replace("1 0 0 255", "1 nan 0 255");
        assert_eq!(
            e(nan.as_bytes()),
            "bad.ply:17: vertex 1 has a non-finite coordinate (NaN)"
        );
        let huge = ASCII.replace("element vertex 4", "element vertex 4000000000");
        assert!(e(huge.as_bytes()).starts_with(
            "bad.ply: the header declares 4000000000 vertices and 1 faces, which need at least"
        ));
        assert_eq!(
            e(b"ply\nformat ascii 1.0\nelement vertex 1\n"),
            "bad.ply: the header has no `end_header` line"
        );
        assert_eq!(
            e(b"plx\n"),
            "bad.ply:1: expected a `ply` header, found `plx`"
        );
        assert_eq!(
            e(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"),
            "bad.ply: `element vertex` lacks an x, y or z property"
        );
        assert_eq!(
            e(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n"),
            "bad.ply:4: unknown property type `quad`"
        );
        let short = ASCII.replace("1 1 0 255", "1 1 0");
        assert_eq!(
            e(short.as_bytes()),
            "bad.ply:18: fewer values on the line than the header declares"
        );
    }
}
