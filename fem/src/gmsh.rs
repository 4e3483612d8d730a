//! Import of hexahedral meshes from Gmsh `.msh` files, format 4.1, ASCII or
//! binary.
//!
//! Read sections: `$MeshFormat`, `$PhysicalNames`, `$Entities` (for the
//! physical groups of each entity), `$Nodes` and `$Elements`; any other
//! section is skipped. A binary file (file type 1) must have 8-byte `size_t`
//! (data size 8, as 64-bit Gmsh writes); both byte orders are read, told
//! apart by the integer 1 after the header. Its `$Entities`, `$Nodes` and
//! `$Elements` are binary with the same layout as in ASCII, and
//! `$PhysicalNames` is text, as Gmsh writes it.
//!
//! * Volume elements must be 8-node hexahedra (Gmsh type 5, node order as
//!   VTK and [`crate::hex8`]); any other volume element is an error.
//!   Hexahedra with a negative Jacobian are re-ordered (mirrored) so every
//!   element of the result is positively oriented.
//! * Points (type 15), lines (type 1) and quadrangles (type 3) are used only
//!   through their physical groups: every physical group becomes a node set
//!   of its nodes, and a physical group of quadrangles also becomes a face
//!   set (each quadrangle must be a face on the boundary of the hexahedral
//!   mesh; the face set holds it outward oriented). Physical volumes become
//!   node sets too. A group is named by `$PhysicalNames`, or
//!   `physical_<dim>_<tag>` when it has no name.
//! * Node tags may be sparse and in any order: nodes are numbered by
//!   ascending tag, keeping only nodes used by a hexahedron. Parametric
//!   nodes (`Mesh.SaveParametric = 1`) are read; their parametric
//!   coordinates are ignored.
//! * The result passes [`HexMesh::check_valid`] (checked after mirrored
//!   hexahedra are re-ordered): finite node coordinates of a sane magnitude
//!   and a positive scaled Jacobian at every element corner.
//!
//! Limits: other format versions and binary files whose `size_t` is not 8
//! bytes are refused; in an ASCII file each element must be on one line, as
//! Gmsh writes it (other numbers may be laid out freely);
//! `$PartitionedEntities` is skipped, so the physical groups of a
//! partitioned mesh are lost.
//!
//! Malformed input is an error, never a panic; a count is checked against
//! the bytes left in the file before anything is allocated for it. Errors
//! name the file and where: `file:line` in an ASCII file, `file (byte N)`
//! in a binary one; errors about a node or element also give its Gmsh tag.

use crate::{generators::face_nodes, hex8, HexMesh, MeshError, Quad, Vec3};
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;

/// Where in a file something was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Position {
    /// 1-based line of an ASCII file.
    Line(usize),
    /// Byte offset from the start of a binary file.
    Byte(usize),
}

impl fmt::Display for Position {
    /// The suffix after the file name: `:12` or ` (byte 345)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Position::Line(n) => write!(f, ":{n}"),
            Position::Byte(b) => write!(f, " (byte {b})"),
        }
    }
}

/// Errors from reading a Gmsh file.
#[derive(Debug, thiserror::Error)]
pub enum GmshError {
    /// The file could not be read.
    #[error("cannot read Gmsh mesh {file}: {error}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        error: std::io::Error,
    },
    /// Malformed content.
    #[error("{file}{at}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// Where in the file.
        at: Position,
        /// What was expected and what was found.
        message: String,
    },
    /// A volume element that is not an 8-node hexahedron.
    #[error("{file}{at}: volume element type {element_type} ({name}) is not supported: only 8-node hexahedra (Gmsh type 5) can be imported; recombine the mesh into hexahedra (e.g. Mesh.RecombineAll = 1 with transfinite volumes) and save as format 4.1")]
    NonHexVolume {
        /// File name.
        file: String,
        /// The element block header.
        at: Position,
        /// Gmsh element type number.
        element_type: i32,
        /// Its name.
        name: &'static str,
    },
    /// A lower-dimensional element type that cannot belong to a hex mesh.
    #[error("{file}{at}: element type {element_type} ({name}) is not supported: expected points (15), lines (1), quadrangles (3) or hexahedra (5)")]
    UnsupportedElement {
        /// File name.
        file: String,
        /// The element block header.
        at: Position,
        /// Gmsh element type number.
        element_type: i32,
        /// Its name.
        name: &'static str,
    },
    /// A required section is absent.
    #[error("{file}: missing section ${section}")]
    MissingSection {
        /// File name.
        file: String,
        /// Section name without the `$`.
        section: &'static str,
    },
    /// The file holds no hexahedra.
    #[error("{file}: no hexahedra (element type 5) found")]
    NoHexahedra {
        /// File name.
        file: String,
    },
    /// An element refers to a node tag absent from `$Nodes`.
    #[error("{file}{at}: element {element} refers to node tag {node}, which is not in $Nodes")]
    UnknownNode {
        /// File name.
        file: String,
        /// The element.
        at: Position,
        /// Element tag.
        element: u64,
        /// Missing node tag.
        node: u64,
    },
    /// A hexahedron with zero volume.
    #[error("{file}{at}: hexahedron {element} is degenerate (Jacobian {jacobian:e} at its centre)")]
    Degenerate {
        /// File name.
        file: String,
        /// The element.
        at: Position,
        /// Element tag.
        element: u64,
        /// det(dx/dxi) at the centre.
        jacobian: f64,
    },
    /// A point or line of a physical group uses a node no hexahedron uses,
    /// or a quadrangle of a physical group is not a boundary face.
    #[error("{file}{at}: {what} {element} of physical group \"{group}\" is not on the hexahedral mesh{detail}")]
    NotOnMesh {
        /// File name.
        file: String,
        /// The element.
        at: Position,
        /// "point", "line" or "quadrangle".
        what: &'static str,
        /// Element tag.
        element: u64,
        /// Group name.
        group: String,
        /// Extra explanation.
        detail: &'static str,
    },
    /// The mesh parses but is not usable (see [`HexMesh::check_valid`]).
    #[error("{file}{at}: {error}{gmsh}")]
    Invalid {
        /// File name.
        file: String,
        /// The offending node's coordinates or element.
        at: Position,
        /// What is wrong, with 0-based node and element indices.
        error: MeshError,
        /// The offending node or element by its Gmsh tag, ` [Gmsh ... N]`.
        gmsh: String,
    },
}

/// Reads a Gmsh 4.1 mesh of hexahedra (ASCII or binary) from `path`.
pub fn read_msh(path: impl AsRef<Path>) -> Result<HexMesh, GmshError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|error| GmshError::Io { file: file.clone(), error })?;
    parse_msh_bytes(&bytes, &file)
}

/// The text of a Gmsh 4.1 ASCII file holding `elements` (8-node hexahedra,
/// Gmsh type 5, node order as [`crate::hex8`]) over `nodes` (m): one volume
/// entity, node tags `1..=nodes.len()` in order, no physical groups.
/// Coordinates are written in Rust's shortest round-trip form, so
/// [`parse_msh`] reads back the same numbers. Nothing is checked: a tangled
/// element is written as it is (the reader refuses it).
pub fn msh_ascii(nodes: &[Vec3], elements: &[[usize; 8]]) -> String {
    use std::fmt::Write as _;
    let (n, e) = (nodes.len(), elements.len());
    let mut t = format!("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 {n} 1 {n}\n3 1 0 {n}\n");
    for k in 1..=n {
        let _ = writeln!(t, "{k}");
    }
    for p in nodes {
        let _ = writeln!(t, "{:e} {:e} {:e}", p.x, p.y, p.z);
    }
    let _ = write!(t, "$EndNodes\n$Elements\n1 {e} 1 {e}\n3 1 5 {e}\n");
    for (k, h) in elements.iter().enumerate() {
        let _ = write!(t, "{}", k + 1);
        for a in h {
            let _ = write!(t, " {}", a + 1);
        }
        t.push('\n');
    }
    t.push_str("$EndElements\n");
    t
}

/// Parses the text of a Gmsh 4.1 ASCII mesh; `file` names it in errors.
pub fn parse_msh(text: &str, file: &str) -> Result<HexMesh, GmshError> {
    parse_msh_bytes(text.as_bytes(), file)
}

/// Parses the content of a Gmsh 4.1 mesh, ASCII or binary; `file` names it
/// in errors.
pub fn parse_msh_bytes(bytes: &[u8], file: &str) -> Result<HexMesh, GmshError> {
    let mut reader = Reader {
        file,
        bytes,
        pos: 0,
        binary: None,
    };
    let raw = reader.sections()?;
    build(&reader, raw)
}

/// (name, dimension, nodes if supported else 0) of a Gmsh element type.
fn element_info(t: i32) -> (&'static str, u8, usize) {
    match t {
        1 => ("2-node line", 1, 2),
        2 => ("3-node triangle", 2, 0),
        3 => ("4-node quadrangle", 2, 4),
        4 => ("4-node tetrahedron", 3, 0),
        5 => ("8-node hexahedron", 3, 8),
        6 => ("6-node prism", 3, 0),
        7 => ("5-node pyramid", 3, 0),
        8 => ("3-node line", 1, 0),
        9 => ("6-node triangle", 2, 0),
        10 => ("9-node quadrangle", 2, 0),
        11 => ("10-node tetrahedron", 3, 0),
        12 => ("27-node hexahedron", 3, 0),
        13 => ("18-node prism", 3, 0),
        14 => ("14-node pyramid", 3, 0),
        15 => ("1-node point", 0, 1),
        16 => ("8-node quadrangle", 2, 0),
        17 => ("20-node hexahedron", 3, 0),
        18 => ("15-node prism", 3, 0),
        19 => ("13-node pyramid", 3, 0),
        _ => ("unknown type", 255, 0),
    }
}

/// A number as Gmsh stores it: a text token in an ASCII file, its bytes in
/// the file's byte order in a binary one.
trait Number: std::str::FromStr {
    /// Size in a binary file.
    const BYTES: usize;
    /// The value of exactly `BYTES` bytes.
    fn from_bytes(b: &[u8], little_endian: bool) -> Self;
}

macro_rules! number {
    ($($t:ty),*) => {$(
        impl Number for $t {
            const BYTES: usize = std::mem::size_of::<$t>();
            fn from_bytes(b: &[u8], little_endian: bool) -> Self {
                let mut a = [0; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                if little_endian { <$t>::from_le_bytes(a) } else { <$t>::from_be_bytes(a) }
            }
        }
    )*};
}
// Gmsh's int, size_t (8 bytes, checked in $MeshFormat) and double.
number!(i32, u64, f64);

/// A token for messages, quoted and shortened; "end of file" if empty.
fn shown(t: &[u8]) -> String {
    if t.is_empty() {
        return "end of file".into();
    }
    format!("\"{}\"", String::from_utf8_lossy(&t[..t.len().min(40)]))
}

/// An element as read: where it starts, its tag, entity and node tags.
struct Element<N> {
    at: usize,
    tag: u64,
    entity: (i32, i32),
    nodes: N,
}

/// What the sections hold, before the mesh is built.
#[derive(Default)]
struct Raw {
    /// Physical group (dim, tag) -> name.
    names: BTreeMap<(i32, i32), String>,
    /// Entity (dim, tag) -> its physical groups.
    groups: HashMap<(i32, i32), Vec<i32>>,
    /// Node tag -> coordinates and the offset where they start.
    nodes: BTreeMap<u64, (Vec3, usize)>,
    hexes: Vec<Element<[u64; 8]>>,
    /// Points, lines and quadrangles, for the physical groups.
    others: Vec<Element<Vec<u64>>>,
}

/// A cursor over the file; numbers are text until `$MeshFormat` says binary.
struct Reader<'a> {
    file: &'a str,
    bytes: &'a [u8],
    pos: usize,
    /// `Some(little_endian)` in a binary file.
    binary: Option<bool>,
}

impl<'a> Reader<'a> {
    /// The position of byte `offset` as errors give it.
    fn at(&self, offset: usize) -> Position {
        match self.binary {
            Some(_) => Position::Byte(offset),
            None => Position::Line(1 + self.bytes[..offset.min(self.bytes.len())].iter().filter(|&&b| b == b'\n').count()),
        }
    }

    fn error(&self, offset: usize, message: impl Into<String>) -> GmshError {
        GmshError::Syntax {
            file: self.file.to_string(),
            at: self.at(offset),
            message: message.into(),
        }
    }

    fn skip_space(&mut self) {
        while self.bytes.get(self.pos).is_some_and(u8::is_ascii_whitespace) {
            self.pos += 1;
        }
    }

    /// The offset of the next number (past whitespace in an ASCII file).
    fn mark(&mut self) -> usize {
        if self.binary.is_none() {
            self.skip_space();
        }
        self.pos
    }

    /// The next whitespace-delimited token and its offset; empty at the end.
    fn token(&mut self) -> (usize, &'a [u8]) {
        self.skip_space();
        let start = self.pos;
        while self.bytes.get(self.pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.pos += 1;
        }
        (start, &self.bytes[start..self.pos])
    }

    /// Consumes the rest of a section header line, and nothing more: binary
    /// data may start with whitespace bytes.
    fn end_line(&mut self) {
        let rest = &self.bytes[self.pos..];
        self.pos += rest.iter().position(|&b| b == b'\n').map_or(rest.len(), |i| i + 1);
    }

    /// The next non-blank line of text (also in a binary file), trimmed, and
    /// its offset.
    fn line(&mut self, what: &str) -> Result<(usize, &'a str), GmshError> {
        self.skip_space();
        let start = self.pos;
        let rest = &self.bytes[start..];
        let len = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos = (start + len + 1).min(self.bytes.len());
        match std::str::from_utf8(&rest[..len]).map(str::trim) {
            Ok("") => Err(self.error(start, format!("unexpected end of file, expected {what}"))),
            Ok(l) => Ok((start, l)),
            Err(_) => Err(self.error(start, format!("expected {what}, found non-text bytes"))),
        }
    }

    /// The next number.
    fn num<T: Number>(&mut self, what: &str) -> Result<T, GmshError> {
        let Some(little) = self.binary else {
            let (at, t) = self.token();
            let value = std::str::from_utf8(t).ok().and_then(|s| s.parse().ok());
            return value.ok_or_else(|| self.error(at, format!("expected {what}, found {}", shown(t))));
        };
        let b = self.bytes.get(self.pos..self.pos + T::BYTES);
        let b = b.ok_or_else(|| self.error(self.pos, format!("unexpected end of file, expected {what}")))?;
        self.pos += T::BYTES;
        Ok(T::from_bytes(b, little))
    }

    /// An entity dimension, 0 to 3.
    fn dim(&mut self) -> Result<i32, GmshError> {
        let at = self.mark();
        match self.num("entity dimension")? {
            d @ 0..=3 => Ok(d),
            d => Err(self.error(at, format!("entity dimension {d} is not 0, 1, 2 or 3"))),
        }
    }

    /// A count of items of at least `values` numbers (`bytes` bytes in a
    /// binary file), checked against the rest of the file before anything
    /// is allocated for them.
    fn count(&mut self, what: &str, values: usize, bytes: usize) -> Result<usize, GmshError> {
        let at = self.mark();
        let n: u64 = self.num(what)?;
        let left = self.bytes.len() - self.pos;
        let most = left / if self.binary.is_some() { bytes } else { values };
        if n > most as u64 {
            let message = format!("{what} is {n}, but the {left} bytes left in the file hold at most {most} (is it cut short?)");
            return Err(self.error(at, message));
        }
        Ok(n as usize)
    }

    /// The header of `$Nodes` and `$Elements`: its offset, the number of
    /// blocks and of items (the tag range is not needed).
    fn section_header(&mut self, item: &str) -> Result<(usize, u64, u64), GmshError> {
        let at = self.mark();
        let blocks = self.num(&format!("number of {item} blocks"))?;
        let total = self.num(&format!("number of {item}s"))?;
        for what in ["minimum", "maximum"] {
            self.num::<u64>(&format!("{what} {item} tag"))?;
        }
        Ok((at, blocks, total))
    }

    /// The start of a block of nodes or elements: its offset, its entity
    /// (dim, tag) and the int that follows (parametric flag, element type).
    fn block_header(&mut self, what: &str) -> Result<(usize, (i32, i32), i32), GmshError> {
        let at = self.mark();
        let dim = self.dim()?;
        let entity = (dim, self.num("entity tag")?);
        Ok((at, entity, self.num(what)?))
    }

    fn expect_end(&mut self, section: &str) -> Result<(), GmshError> {
        let (at, t) = self.token();
        if t != format!("$End{section}").as_bytes() {
            let hint = format!(" (does a count in ${section} match the entries that follow it?)");
            let hint = if section == "MeshFormat" { "" } else { &hint };
            return Err(self.error(at, format!("expected $End{section}, found {}{hint}", shown(t))));
        }
        Ok(())
    }

    fn sections(&mut self) -> Result<Raw, GmshError> {
        let (at, t) = self.token();
        if t != b"$MeshFormat" {
            return Err(self.error(at, format!("expected $MeshFormat first, found {}", shown(t))));
        }
        self.end_line();
        self.mesh_format()?;
        let mut raw = Raw::default();
        let (mut seen_nodes, mut seen_elements) = (false, false);
        loop {
            let (at, t) = self.token();
            if t.is_empty() {
                break;
            }
            let Some(section) = t.strip_prefix(b"$") else {
                return Err(self.error(at, format!("expected a section header such as $Nodes, found {}", shown(t))));
            };
            self.end_line();
            match section {
                b"PhysicalNames" => self.physical_names(&mut raw.names)?,
                b"Entities" => self.entities(&mut raw.groups)?,
                b"Nodes" if !seen_nodes => {
                    self.nodes(&mut raw.nodes)?;
                    seen_nodes = true;
                }
                b"Elements" if !seen_elements => {
                    self.elements(&mut raw)?;
                    seen_elements = true;
                }
                b"MeshFormat" | b"Nodes" | b"Elements" => return Err(self.error(at, format!("a second {} section", shown(t)))),
                _ => self.skip_section(section)?,
            }
        }
        let file = self.file.to_string();
        if !seen_nodes {
            return Err(GmshError::MissingSection { file, section: "Nodes" });
        }
        if !seen_elements {
            return Err(GmshError::MissingSection { file, section: "Elements" });
        }
        Ok(raw)
    }

    fn skip_section(&mut self, name: &[u8]) -> Result<(), GmshError> {
        let end = [b"\n$End", name].concat();
        // From the header's line break, so that an empty section is found.
        let from = self.pos.saturating_sub(1);
        match self.bytes[from..].windows(end.len()).position(|w| w == end) {
            Some(i) => {
                self.pos = from + i + end.len();
                Ok(())
            }
            None => Err(self.error(self.bytes.len(), format!("unexpected end of file, expected {}", shown(&end[1..])))),
        }
    }

    fn mesh_format(&mut self) -> Result<(), GmshError> {
        let (at, l) = self.line("version, file type and data size")?;
        let mut t = l.split_whitespace();
        let (version, file_type, size) = (t.next().unwrap_or(""), t.next(), t.next());
        if version.parse::<f64>() != Ok(4.1) {
            return Err(self.error(
                at,
                format!("Gmsh format version \"{version}\" is not supported: save the mesh as version 4.1 (Mesh.MshFileVersion = 4.1)"),
            ));
        }
        match file_type {
            Some("0") => {}
            Some("1") if size == Some("8") => {
                let one = self.bytes.get(self.pos..self.pos + 4).unwrap_or_default();
                self.binary = Some(match one {
                    [1, 0, 0, 0] => true,
                    [0, 0, 0, 1] => false,
                    _ => return Err(self.error(self.pos, "binary header: the endianness marker (the int 1) is missing")),
                });
                self.pos += 4;
            }
            Some("1") => {
                let size = size.unwrap_or("(missing)");
                return Err(self.error(at, format!("binary data size {size} is not supported: only 8 (64-bit size_t)")));
            }
            other => {
                let found = other.unwrap_or("");
                return Err(self.error(at, format!("expected file type 0 (ASCII) or 1 (binary), found \"{found}\"")));
            }
        }
        self.expect_end("MeshFormat")
    }

    fn physical_names(&mut self, names: &mut BTreeMap<(i32, i32), String>) -> Result<(), GmshError> {
        let (at, l) = self.line("number of physical names")?;
        let count: u64 = l
            .parse()
            .map_err(|_| self.error(at, format!("expected number of physical names, found \"{l}\"")))?;
        // Each name takes a line: a bad count ends at the end of the file.
        for _ in 0..count {
            let (at, l) = self.line("a physical name")?;
            let bad = |what: &str| self.error(at, format!("expected {what}, found \"{l}\""));
            let split = |s: &'a str| s.split_once(char::is_whitespace).unwrap_or((s, ""));
            let (dim, rest) = split(l);
            let (tag, rest) = split(rest.trim_start());
            let dim = dim.parse().map_err(|_| bad("physical dimension"))?;
            let tag = tag.parse().map_err(|_| bad("physical tag"))?;
            let name = rest.trim().strip_prefix('"').and_then(|r| r.strip_suffix('"'));
            names.insert((dim, tag), name.ok_or_else(|| bad("a quoted physical name"))?.to_string());
        }
        self.expect_end("PhysicalNames")
    }

    fn entities(&mut self, groups: &mut HashMap<(i32, i32), Vec<i32>>) -> Result<(), GmshError> {
        let mut counts = [0u64; 4];
        for c in &mut counts {
            *c = self.num("number of entities")?;
        }
        // Each entity is read before the next: a bad count soon hits the end.
        for (dim, count) in (0..).zip(counts) {
            for _ in 0..count {
                let tag = self.num("entity tag")?;
                for _ in 0..if dim == 0 { 3 } else { 6 } {
                    self.num::<f64>("entity coordinate")?;
                }
                let n = self.count("number of physical tags", 1, 4)?;
                let mut phys = Vec::with_capacity(n);
                for _ in 0..n {
                    phys.push(self.num("physical tag")?);
                }
                if dim > 0 {
                    for _ in 0..self.count("number of bounding entities", 1, 4)? {
                        self.num::<i32>("bounding entity tag")?;
                    }
                }
                groups.insert((dim, tag), phys);
            }
        }
        self.expect_end("Entities")
    }

    fn nodes(&mut self, nodes: &mut BTreeMap<u64, (Vec3, usize)>) -> Result<(), GmshError> {
        let (header, blocks, total) = self.section_header("node")?;
        for _ in 0..blocks {
            let (at, (dim, _), parametric) = self.block_header("parametric flag")?;
            let per = 3 + match parametric {
                0 => 0,
                1 => dim as usize,
                p => return Err(self.error(at, format!("node block: expected parametric flag 0 or 1, found {p}"))),
            };
            let n = self.count("number of nodes in block", 1 + per, 8 * (1 + per))?;
            // Tags first, then coordinates; in ASCII any whitespace layout.
            let mut tags = Vec::with_capacity(n);
            for _ in 0..n {
                tags.push((self.mark(), self.num::<u64>("node tag")?));
            }
            for (at, tag) in tags {
                let coords = self.mark();
                let mut x = [0.0; 3];
                for v in &mut x {
                    *v = self.num("node coordinate")?;
                }
                for _ in 3..per {
                    self.num::<f64>("parametric coordinate")?;
                }
                if nodes.insert(tag, (Vec3::from(x), coords)).is_some() {
                    return Err(self.error(at, format!("node tag {tag} appears twice")));
                }
            }
        }
        if nodes.len() as u64 != total {
            return Err(self.error(header, format!("$Nodes announces {total} nodes, its blocks hold {}", nodes.len())));
        }
        self.expect_end("Nodes")
    }

    fn elements(&mut self, raw: &mut Raw) -> Result<(), GmshError> {
        let (header, blocks, total) = self.section_header("element")?;
        let mut read = 0u64;
        for _ in 0..blocks {
            let (block, entity, element_type) = self.block_header("element type")?;
            let dim = entity.0;
            let (name, type_dim, nn) = element_info(element_type);
            if nn == 0 || (dim == 3 && nn != 8) {
                let (file, at) = (self.file.to_string(), self.at(block));
                return Err(if type_dim == 3 || dim == 3 {
                    GmshError::NonHexVolume {
                        file,
                        at,
                        element_type,
                        name,
                    }
                } else {
                    GmshError::UnsupportedElement {
                        file,
                        at,
                        element_type,
                        name,
                    }
                });
            }
            let n = self.count("number of elements in block", 1 + nn, 8 * (1 + nn))?;
            for _ in 0..n {
                let at = self.mark();
                if self.binary.is_none() {
                    // Gmsh writes one element per line: a missing node tag is
                    // reported there, not as a bad tag on the next line.
                    let line = self.bytes[at..].split(|&b| b == b'\n').next().unwrap_or_default();
                    let k = line.split(u8::is_ascii_whitespace).filter(|t| !t.is_empty()).count();
                    if k != nn + 1 {
                        return Err(self.error(at, format!("a {name} needs a tag and {nn} node tags, found {k} values")));
                    }
                }
                let tag = self.num("element tag")?;
                let mut nodes = [0u64; 8];
                for t in &mut nodes[..nn] {
                    *t = self.num("node tag")?;
                }
                if nn == 8 {
                    raw.hexes.push(Element { at, tag, entity, nodes });
                } else {
                    let nodes = nodes[..nn].to_vec();
                    raw.others.push(Element { at, tag, entity, nodes });
                }
            }
            read = read.saturating_add(n as u64);
        }
        if read != total {
            return Err(self.error(header, format!("$Elements announces {total} elements, its blocks hold {read}")));
        }
        self.expect_end("Elements")
    }
}

/// Numbers the nodes, orients and checks the hexahedra, and turns the
/// physical groups into node and face sets.
fn build(r: &Reader, raw: Raw) -> Result<HexMesh, GmshError> {
    let file = r.file.to_string();
    if raw.hexes.is_empty() {
        return Err(GmshError::NoHexahedra { file });
    }
    for h in &raw.hexes {
        if let Some(&node) = h.nodes.iter().find(|t| !raw.nodes.contains_key(t)) {
            let (at, element) = (r.at(h.at), h.tag);
            return Err(GmshError::UnknownNode { file, at, element, node });
        }
    }
    // Keep nodes used by hexahedra, numbered by ascending tag.
    let mut used: Vec<u64> = raw.hexes.iter().flat_map(|h| h.nodes).collect();
    used.sort_unstable();
    used.dedup();
    let index: HashMap<u64, usize> = used.iter().enumerate().map(|(i, &t)| (t, i)).collect();
    let nodes: Vec<Vec3> = used.iter().map(|t| raw.nodes[t].0).collect();
    let elements = raw.hexes.iter().map(|h| h.nodes.map(|t| index[&t])).collect();
    let mut mesh = HexMesh::new(nodes, elements).expect("indices come from the node map");
    let invalid = |error: MeshError| {
        let (at, gmsh) = match &error {
            MeshError::BadCoordinate { node, .. } => (raw.nodes[&used[*node]].1, format!(" [Gmsh node tag {}]", used[*node])),
            MeshError::NotPositive { element, node, .. } => {
                let h = &raw.hexes[*element];
                (h.at, format!(" [Gmsh hexahedron {}, node tag {}]", h.tag, used[*node]))
            }
            // check_valid reports nothing else.
            _ => (raw.hexes[0].at, String::new()),
        };
        GmshError::Invalid {
            file: file.clone(),
            at: r.at(at),
            error,
            gmsh,
        }
    };
    // Coordinates first: a far or non-finite node makes the Jacobians below
    // meaningless, and the message should name the node.
    mesh.check_coordinates().map_err(invalid)?;
    let grad = hex8::shape_gradients([0.0; 3]);
    for (e, h) in raw.hexes.iter().enumerate() {
        let c = mesh.elements[e];
        let det = hex8::jacobian(&mesh.element_coords(e), &grad).determinant();
        if det.is_nan() || det == 0.0 {
            let (at, element) = (r.at(h.at), h.tag);
            return Err(GmshError::Degenerate {
                file,
                at,
                element,
                jacobian: det,
            });
        }
        if det < 0.0 {
            mesh.elements[e] = [c[0], c[3], c[2], c[1], c[4], c[7], c[6], c[5]];
        }
    }
    mesh.check_valid().map_err(invalid)?;

    // Physical groups of the lower-dimensional elements.
    let group_name = |dim: i32, tag: i32| {
        raw.names
            .get(&(dim, tag))
            .cloned()
            .unwrap_or_else(|| format!("physical_{dim}_{tag}"))
    };
    let mut boundary: HashMap<[usize; 4], Quad> = HashMap::new();
    if raw.others.iter().any(|o| o.nodes.len() == 4) {
        for q in mesh.boundary_quads() {
            let mut k = q.nodes;
            k.sort_unstable();
            boundary.insert(k, q);
        }
    }
    let mut node_sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut face_sets: BTreeMap<String, Vec<Quad>> = BTreeMap::new();
    for o in &raw.others {
        let Some(phys) = raw.groups.get(&o.entity) else { continue };
        let what = ["point", "line", "quadrangle"][o.nodes.len().min(4) / 2];
        let not_on_mesh = |group: String, detail| GmshError::NotOnMesh {
            file: file.clone(),
            at: r.at(o.at),
            what,
            element: o.tag,
            group,
            detail,
        };
        for &p in phys {
            let group = group_name(o.entity.0, p);
            let Some(idx) = o.nodes.iter().map(|t| index.get(t).copied()).collect::<Option<Vec<usize>>>() else {
                return Err(not_on_mesh(group, ": it uses a node that no hexahedron uses"));
            };
            if let [a, b, c, d] = idx[..] {
                let mut k = [a, b, c, d];
                k.sort_unstable();
                let Some(&q) = boundary.get(&k) else {
                    return Err(not_on_mesh(group, " boundary: face sets must be boundary faces"));
                };
                face_sets.entry(group.clone()).or_default().push(q);
            }
            node_sets.entry(group).or_default().extend(idx);
        }
    }
    // Physical volumes: node sets of their hexahedra.
    for (e, h) in raw.hexes.iter().enumerate() {
        for &p in raw.groups.get(&h.entity).into_iter().flatten() {
            node_sets.entry(group_name(3, p)).or_default().extend(mesh.elements[e]);
        }
    }
    for f in face_sets.values_mut() {
        f.sort_unstable_by_key(|q| (q.element, q.local_face));
        f.dedup();
    }
    for (name, f) in &face_sets {
        node_sets.entry(name.clone()).or_default().extend(face_nodes(f));
    }
    for v in node_sets.values_mut() {
        v.sort_unstable();
        v.dedup();
    }
    mesh.node_sets = node_sets;
    mesh.face_sets = face_sets;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality;

    /// [`two_cubes`] in ASCII with its sparse tags, laid out as Gmsh writes it.
    static TWO_CUBES: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| String::from_utf8(two_cubes(None, |t| t, false)).unwrap());

    #[test]
    fn reads_two_cubes_with_sparse_tags_and_groups() {
        let m = parse_msh(&TWO_CUBES, "two-cubes.msh").unwrap();
        assert_eq!((m.n_nodes(), m.n_elements()), (12, 2));
        m.check_orientation().unwrap();
        assert!((quality::mesh_volume(&m) - 2.0).abs() < 1e-14);
        assert!((quality::min_scaled_jacobian(&m) - 1.0).abs() < 1e-14);
        // Node tags 10..120 map to 0..11 by ascending tag.
        assert_eq!(m.nodes[0], Vec3::zeros());
        assert_eq!(m.nodes[11], Vec3::new(2.0, 1.0, 1.0));
        let top = &m.face_sets["top face"];
        assert_eq!(top.len(), 2);
        for q in top {
            let p = q.nodes.map(|n| m.nodes[n]);
            assert!((p[2] - p[0]).cross(&(p[3] - p[1])).z > 0.0, "top faces point up");
        }
        assert_eq!(m.node_sets["top face"].len(), 6);
        assert_eq!(m.node_sets["corner"], vec![0]);
        assert_eq!(m.node_sets["physical_1_3"], vec![0, 1]);
        assert_eq!(m.node_sets["body"].len(), 12);
    }

    /// What [`msh_ascii`] writes reads back as the same mesh, to the bit.
    #[test]
    fn written_meshes_read_back_exactly() {
        let m = crate::generators::cube_sphere(5e-9, 4, 2);
        let back = parse_msh(&msh_ascii(&m.nodes, &m.elements), "written.msh").unwrap();
        assert_eq!(back.nodes, m.nodes);
        assert_eq!(back.elements, m.elements);
    }

    #[test]
    fn mirrored_hexahedron_is_reoriented() {
        let text = TWO_CUBES.replace("5 10 20 50 30 70 80 110 100", "5 10 30 50 20 70 100 110 80");
        let m = parse_msh(&text, "mirrored.msh").unwrap();
        m.check_orientation().unwrap();
        assert!((quality::mesh_volume(&m) - 2.0).abs() < 1e-14);
    }

    fn err(text: &str) -> String {
        parse_msh(text, "bad.msh").unwrap_err().to_string()
    }

    fn err_bytes(bytes: &[u8]) -> String {
        parse_msh_bytes(bytes, "bad.msh").unwrap_err().to_string()
    }

    #[test]
    fn malformed_input_names_the_line() {
        // A bad coordinate on line 36 ("1 0 0" becomes "1 x 0").
        assert_eq!(TWO_CUBES.lines().nth(35), Some("1 0 0"));
        let e = err(&TWO_CUBES.replacen("\n1 0 0\n0 1 0\n", "\n1 x 0\n0 1 0\n", 1));
        assert!(e.starts_with("bad.msh:36:") && e.contains("\"x\""), "{e}");
        // A hexahedron with seven nodes.
        let e = err(&TWO_CUBES.replace("6 20 40 60 50 80 90 120 110", "6 20 40 60 50 80 90 120"));
        assert!(e.starts_with("bad.msh:58:") && e.contains("8 node tags"), "{e}");
        // Truncated file.
        let e = err(&TWO_CUBES[..TWO_CUBES.find("$Elements").unwrap()]);
        assert!(e.contains("missing section $Elements"), "{e}");
        // Unknown node.
        let e = err(&TWO_CUBES.replace("6 20 40 60 50", "6 20 41 60 50"));
        assert!(
            e.starts_with("bad.msh:58:") && e.contains("element 6") && e.contains("node tag 41"),
            "{e}"
        );
        // Old format.
        let e = err(&TWO_CUBES.replace("4.1 0 8", "2.2 0 8"));
        assert!(e.starts_with("bad.msh:2:") && e.contains("4.1"), "{e}");
        // A count that does not match what follows names the section.
        let e = err(&TWO_CUBES.replace("$EndEntities", "1 2 3\n$EndEntities"));
        assert!(e.starts_with("bad.msh:16:") && e.contains("$Entities"), "{e}");
        // A bad physical name.
        let e = err(&TWO_CUBES.replace("2 1 \"top face\"", "2 1 top face"));
        assert!(e.starts_with("bad.msh:7:") && e.contains("quoted"), "{e}");
        // Tetrahedra: the block header is named.
        let e = err(&TWO_CUBES.replace(
            "3 1 5 2\n5 10 20 50 30 70 80 110 100\n6 20 40 60 50 80 90 120 110",
            "3 1 4 2\n5 10 20 50 30\n6 20 40 60 50",
        ));
        assert!(
            e.starts_with("bad.msh:56:") && e.contains("tetrahedron") && e.contains("type 5"),
            "{e}"
        );
    }

    #[test]
    fn bad_headers_and_counts_are_errors() {
        // Inputs that crashed mshio: zero counts, binary data sizes other than 8.
        let e = err("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 1 1\n$EndNodes\n");
        assert!(e.contains("missing section $Elements"), "{e}");
        let e = err(&TWO_CUBES.replace("4 6 1 6", "4 0 1 6"));
        assert!(e.starts_with("bad.msh:48:") && e.contains("announces 0 elements"), "{e}");
        let e = err("$MeshFormat\n4.1 1 3\n\x01\x00\x00\x00\n$EndMeshFormat\n");
        assert!(e.starts_with("bad.msh:2:") && e.contains("data size"), "{e}");
        let e = err("$MeshFormat\n4.1 1 8\n\x02\x00\x00\x00\n$EndMeshFormat\n");
        assert!(e.contains("endianness"), "{e}");
        assert!(err("").contains("$MeshFormat"));
        // Huge counts are refused before anything is allocated for them.
        let e = err(&TWO_CUBES.replace("3 1 0 10\n", "3 1 0 1000000000000\n"));
        assert!(e.starts_with("bad.msh:25:") && e.contains("bytes left"), "{e}");
        let bin = two_cubes(Some(true), |t| t, false);
        let nodes = bin.windows(7).position(|w| w == b"$Nodes\n").unwrap() + 7 + 32 + 12;
        let elements = bin.windows(10).position(|w| w == b"$Elements\n").unwrap() + 10 + 32 + 12;
        for (at, what) in [(nodes, "number of nodes in block"), (elements, "number of elements in block")] {
            let mut bad = bin.clone();
            bad[at..at + 8].copy_from_slice(&(1u64 << 62).to_le_bytes());
            let e = err_bytes(&bad);
            assert!(e.starts_with(&format!("bad.msh (byte {at}): {what} is 4611686018427387904")), "{e}");
        }
    }

    /// Asserts that two meshes read from different encodings are the same:
    /// numbering, connectivity, sets, and coordinates to `tol`.
    fn assert_same_mesh(a: &HexMesh, b: &HexMesh, tol: f64) {
        assert_eq!(a.elements, b.elements);
        assert_eq!(a.node_sets, b.node_sets);
        assert_eq!(a.face_sets, b.face_sets);
        assert_eq!(a.n_nodes(), b.n_nodes());
        for (p, q) in a.nodes.iter().zip(&b.nodes) {
            assert!((p - q).norm() <= tol, "{p:?} vs {q:?}");
        }
    }

    /// Numbers as Gmsh writes them: text (`None`) or binary in a byte order
    /// (`Some(little_endian)`).
    struct Writer(Vec<u8>, Option<bool>);

    impl Writer {
        fn put(&mut self, text: String, le: &[u8], be: &[u8]) {
            match self.1 {
                None => {
                    if !self.0.ends_with(b"\n") {
                        self.0.push(b' ');
                    }
                    self.0.extend(text.bytes());
                }
                Some(little) => self.0.extend_from_slice(if little { le } else { be }),
            }
        }
        fn int(&mut self, v: i32) {
            self.put(v.to_string(), &v.to_le_bytes(), &v.to_be_bytes());
        }
        fn size(&mut self, v: u64) {
            self.put(v.to_string(), &v.to_le_bytes(), &v.to_be_bytes());
        }
        fn double(&mut self, v: f64) {
            self.put(v.to_string(), &v.to_le_bytes(), &v.to_be_bytes());
        }
        /// Ends a line of numbers: ASCII only, binary data has no lines.
        fn end(&mut self) {
            if self.1.is_none() {
                self.0.push(b'\n');
            }
        }
        /// Text after a section's data, on a new line.
        fn text(&mut self, s: &str) {
            if self.1.is_some() {
                self.0.push(b'\n');
            }
            self.0.extend_from_slice(s.as_bytes());
        }
    }

    /// The node tag written for a tag of [`two_cubes`].
    type NodeTag = fn(u64) -> u64;

    /// Two unit cubes along x, written from the format specification in
    /// `order` (see [`Writer`]) with node tags `node_tag(t)` of the sparse
    /// tags t = 10, 20, ..., 120: a named top surface (both top quads), a
    /// named point, an unnamed line and a named volume. With `parametric`,
    /// the curve's node is parametric (u = 0.5).
    fn two_cubes(order: Option<bool>, node_tag: NodeTag, parametric: bool) -> Vec<u8> {
        let header: &[u8] = if order.is_some() {
            b"$MeshFormat\n4.1 1 8\n"
        } else {
            b"$MeshFormat\n4.1 0 8\n"
        };
        let mut w = Writer(header.to_vec(), order);
        if order.is_some() {
            w.int(1);
        }
        w.text("$EndMeshFormat\n$PhysicalNames\n3\n0 7 \"corner\"\n2 1 \"top face\"\n3 2 \"body\"\n$EndPhysicalNames\n$Entities\n");
        [1, 1, 1, 1].into_iter().for_each(|n| w.size(n));
        w.end();
        // (dim, coordinates or bounding box, physical tag, bounding entities), all tag 1.
        let entities: [(i32, &[f64], i32, &[i32]); 4] = [
            (0, &[0.0; 3], 7, &[]),
            (1, &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0], 3, &[1, -2]),
            (2, &[0.0, 0.0, 1.0, 2.0, 1.0, 1.0], 1, &[]),
            (3, &[0.0, 0.0, 0.0, 2.0, 1.0, 1.0], 2, &[]),
        ];
        for (dim, x, phys, bounds) in entities {
            w.int(1);
            x.iter().for_each(|&x| w.double(x));
            w.size(1);
            w.int(phys);
            if dim > 0 {
                w.size(bounds.len() as u64);
                bounds.iter().for_each(|&b| w.int(b));
            }
            w.end();
        }
        w.text("$EndEntities\n$Nodes\n");
        // (dim, node tags) of the node blocks, all of entity tag 1.
        let blocks: [(i32, &[u64]); 3] = [(0, &[10]), (1, &[40]), (3, &[20, 30, 50, 60, 70, 80, 90, 100, 110, 120])];
        let tags: Vec<u64> = blocks.iter().flat_map(|b| b.1.iter().map(|&t| node_tag(t))).collect();
        [3, 12, *tags.iter().min().unwrap(), *tags.iter().max().unwrap()]
            .into_iter()
            .for_each(|v| w.size(v));
        w.end();
        for (dim, ts) in blocks {
            let parametric = parametric && dim == 1;
            [dim, 1, parametric as i32].into_iter().for_each(|v| w.int(v));
            w.size(ts.len() as u64);
            w.end();
            for &t in ts {
                w.size(node_tag(t));
                w.end();
            }
            for &t in ts {
                // Coordinates of tags 10, 20, ..., 120.
                let (x, y, i) = (
                    [0, 1, 0, 2, 1, 2, 0, 1, 2, 0, 1, 2],
                    [0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 1],
                    (t / 10 - 1) as usize,
                );
                let x = [x[i], y[i], i / 6].map(|v| v as f64);
                x.into_iter().chain(parametric.then_some(0.5)).for_each(|x| w.double(x));
                w.end();
            }
        }
        w.text("$EndNodes\n$Elements\n");
        [4, 6, 1, 6].into_iter().for_each(|v| w.size(v));
        w.end();
        // (dim, type, elements as tag and node tags), all of entity tag 1.
        let elements: [(i32, i32, &[&[u64]]); 4] = [
            (0, 15, &[&[1, 10]]),
            (1, 1, &[&[2, 10, 20]]),
            (2, 3, &[&[3, 70, 80, 110, 100], &[4, 80, 90, 120, 110]]),
            (
                3,
                5,
                &[&[5, 10, 20, 50, 30, 70, 80, 110, 100], &[6, 20, 40, 60, 50, 80, 90, 120, 110]],
            ),
        ];
        for (dim, element_type, elements) in elements {
            [dim, 1, element_type].into_iter().for_each(|v| w.int(v));
            w.size(elements.len() as u64);
            w.end();
            for e in elements {
                w.size(e[0]);
                e[1..].iter().for_each(|&t| w.size(node_tag(t)));
                w.end();
            }
        }
        w.text("$EndElements\n");
        w.0
    }

    #[test]
    fn binary_and_ascii_give_the_same_mesh() {
        // Sparse tags, and dense tags whose first blocks hold tags 1 and 4:
        // numbering must follow the tags, not the order in the file.
        let ascii = parse_msh(&TWO_CUBES, "two-cubes.msh").unwrap();
        let tags: [(NodeTag, bool); 3] = [(|t| t, false), (|t| t / 10, false), (|t| t, true)];
        for order in [None, Some(true), Some(false)] {
            for (node_tag, parametric) in tags {
                let m = parse_msh_bytes(&two_cubes(order, node_tag, parametric), "two-cubes.msh");
                assert_same_mesh(&m.unwrap(), &ascii, 0.0);
            }
        }
        let text = TWO_CUBES.replace("1 1 0 1\n40\n2 0 0\n", "1 1 1 1\n40\n2 0 0 0.5\n");
        assert_same_mesh(&parse_msh(&text, "parametric.msh").unwrap(), &ascii, 0.0);
        let text = TWO_CUBES.replace('\n', "\r\n");
        assert_same_mesh(&parse_msh(&text, "crlf.msh").unwrap(), &ascii, 0.0);
    }

    fn data(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
    }

    #[test]
    fn reads_gmsh_written_ascii_and_binary_files_alike() {
        // Written by Gmsh itself (see tests/data/make_box_msh.py): a
        // 3 x 2 x 1 nm box of six hexahedra with physical groups.
        let a = read_msh(data("box-ascii.msh")).unwrap();
        let b = read_msh(data("box-binary.msh")).unwrap();
        // The ASCII file prints 16 significant digits; binary is exact.
        assert_same_mesh(&a, &b, 1e-15 * 3e-9);
        assert_eq!((a.n_nodes(), a.n_elements()), (24, 6));
        a.check_valid().unwrap();
        assert!((quality::mesh_volume(&a) - 6e-27).abs() < 1e-40);
        let top = &a.face_sets["top"];
        assert_eq!(top.len(), 6);
        for q in top {
            let p = q.nodes.map(|n| a.nodes[n]);
            assert!((p[2] - p[0]).cross(&(p[3] - p[1])).z > 0.0, "top faces point up");
            assert!(p.iter().all(|x| (x.z - 1e-9).abs() < 1e-20));
        }
        assert_eq!(a.node_sets["top"].len(), 12);
        assert_eq!(a.node_sets["liquid"].len(), 24);
        // The unnamed bottom edge along x, and the named corner.
        let edge = &a.node_sets["physical_1_13"];
        assert_eq!(edge.len(), 4);
        assert!(edge.iter().all(|&n| a.nodes[n].y == 0.0 && a.nodes[n].z == 0.0));
        assert_eq!(a.node_sets["corner"].len(), 1);
        assert_eq!(a.nodes[a.node_sets["corner"][0]], Vec3::zeros());
    }

    #[test]
    fn truncated_binary_file_names_the_byte() {
        let bin = std::fs::read(data("box-binary.msh")).unwrap();
        let e = err_bytes(&bin[..bin.len() - 100]);
        assert!(e.starts_with("bad.msh (byte ") && e.contains("cut short"), "{e}");
        let e = err_bytes(&bin[..bin.len() - 14]);
        assert!(
            e.starts_with(&format!("bad.msh (byte {}): expected $EndElements", bin.len() - 14)),
            "{e}"
        );
    }

    #[test]
    fn corrupted_files_are_errors_not_panics() {
        // Deterministic xorshift: byte changes, 8-byte overwrites (counts and
        // tags, huge or small) and truncations of the Gmsh-written files.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for name in ["box-ascii.msh", "box-binary.msh"] {
            let good = std::fs::read(data(name)).unwrap();
            let mut read = 0;
            for i in 0..300 {
                let mut b = good.clone();
                let k = next() as usize % (b.len() - 8);
                match i % 3 {
                    0 => b.truncate(k),
                    1 => {
                        for _ in 0..1 + next() % 3 {
                            let k = next() as usize % b.len();
                            b[k] = if next() % 2 == 0 {
                                b"0123456789-. \n"[next() as usize % 14]
                            } else {
                                next() as u8
                            };
                        }
                    }
                    _ => b[k..k + 8].copy_from_slice(&(next() >> (next() % 64)).to_le_bytes()),
                }
                read += parse_msh_bytes(&b, name).is_ok() as usize;
            }
            assert!(read < 100, "{name}: {read} of 300 corrupted files read");
        }
    }

    #[test]
    fn tangled_hexahedron_is_rejected() {
        // Swapping two top nodes of hexahedron 5 twists its top face: the
        // Jacobian at the centre stays positive, two corners are negative.
        let e = err(&TWO_CUBES.replace("5 10 20 50 30 70 80 110 100", "5 10 20 50 30 70 80 100 110"));
        assert!(e.starts_with("bad.msh:57: element 0 is inverted, tangled or degenerate"), "{e}");
        assert!(e.contains("Gmsh hexahedron 5") && e.contains("scaled Jacobian -"), "{e}");
        // The same in a binary file.
        let mut bin = two_cubes(Some(true), |t| t, false);
        let conn: Vec<u8> = [5u64, 10, 20, 50, 30, 70, 80, 110, 100]
            .iter()
            .flat_map(|t| t.to_le_bytes())
            .collect();
        let at = bin.windows(conn.len()).position(|w| w == conn).unwrap();
        bin[at + 6 * 8..at + 9 * 8].copy_from_slice(&[80u64, 100, 110].map(u64::to_le_bytes).concat());
        let e = err_bytes(&bin);
        assert!(
            e.starts_with(&format!("bad.msh (byte {at}): element 0")) && e.contains("Gmsh hexahedron 5"),
            "{e}"
        );
    }

    #[test]
    fn far_node_is_rejected() {
        // Node tag 110 at (1, 1, 1e300): areas and volumes would overflow.
        let e = err(&TWO_CUBES.replace("0 1 1\n1 1 1\n", "0 1 1\n1 1 1e300\n"));
        assert!(e.starts_with("bad.msh:44: node 10 has coordinate z = 1e300"), "{e}");
        assert!(e.contains("Gmsh node tag 110"), "{e}");
        let e = err(&TWO_CUBES.replace("0 1 1\n1 1 1\n", "0 1 1\n1 1 nan\n"));
        assert!(e.contains("Gmsh node tag 110") && e.contains("NaN"), "{e}");
    }

    #[test]
    fn missing_file_is_reported() {
        let e = read_msh("no-such-dir/missing.msh").unwrap_err().to_string();
        assert!(e.contains("missing.msh"), "{e}");
    }

    #[test]
    fn reads_files_written_by_meshio() {
        use crate::vtk::{run_meshio, scratch_dir, write_vtu, VtuFrame};
        let tmp = scratch_dir("gmsh-meshio");
        let dir = tmp.path();
        let m = crate::generators::cube_sphere(5e-9, 3, 2);
        let vtu = dir.join("ball.vtu");
        write_vtu(&vtu, &VtuFrame::hexahedra(&m.nodes, &m.elements)).unwrap();
        let (ascii, binary) = (dir.join("ball.msh"), dir.join("ball-binary.msh"));
        let script = format!(
            "import meshio\nm = meshio.read({:?})\nmeshio.write({:?}, m, file_format='gmsh', binary=False)\nmeshio.write({:?}, m, file_format='gmsh', binary=True)\n",
            vtu.display().to_string(),
            ascii.display().to_string(),
            binary.display().to_string()
        );
        if run_meshio(&script).is_none() {
            return;
        }
        let back = read_msh(&ascii).unwrap();
        assert_eq!((back.n_nodes(), back.n_elements()), (m.n_nodes(), m.n_elements()));
        assert_eq!(back.elements, m.elements);
        for (a, b) in back.nodes.iter().zip(&m.nodes) {
            assert!((a - b).norm() < 1e-15 * 5e-9 * 10.0);
        }
        // Binary doubles are exact.
        let bin = read_msh(&binary).unwrap();
        assert_eq!(bin.elements, m.elements);
        assert_eq!(bin.nodes, m.nodes);
    }
}
