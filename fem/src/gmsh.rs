//! Import of hexahedral meshes from Gmsh `.msh` files, format 4.1, ASCII or
//! binary.
//!
//! The `$Entities`, `$Nodes` and `$Elements` sections are parsed by the
//! [`mshio`] crate; `$PhysicalNames` (text in both encodings, which `mshio`
//! skips) is read here. Any other section is skipped.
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
//!   ascending tag, keeping only nodes used by a hexahedron.
//! * The result passes [`HexMesh::check_valid`]: finite node coordinates of
//!   a sane magnitude, and a positive scaled Jacobian at every element corner.
//!   Parametric nodes (`Mesh.SaveParametric = 1`) are not supported.
//!
//! Errors name the file and, for malformed content, the line (ASCII) or the
//! byte offset (binary); errors found after parsing name the Gmsh element or
//! node tag.

use crate::{generators::face_nodes, hex8, HexMesh, MeshError, Quad, Vec3};
use mshio::error::MshParserErrorKind;
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;

/// Where in a file a syntax error was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Position {
    /// 1-based line (ASCII files, and the text sections of binary files).
    Line(usize),
    /// Byte offset from the start of a binary file.
    Byte(usize),
    /// Not known.
    Unknown,
}

impl fmt::Display for Position {
    /// The suffix after the file name: `:12`, ` (byte 345)` or nothing.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Position::Line(n) => write!(f, ":{n}"),
            Position::Byte(b) => write!(f, " (byte {b})"),
            Position::Unknown => Ok(()),
        }
    }
}

/// Errors from reading a Gmsh file.
#[derive(Debug, thiserror::Error)]
pub enum GmshError {
    /// The file could not be read.
    #[error("cannot read Gmsh mesh {file}: {source}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        source: std::io::Error,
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
    #[error("{file}: element block {block} (entity {entity_dim} {entity_tag}): volume element type {element_type} ({name}) is not supported: only 8-node hexahedra (Gmsh type 5) can be imported; recombine the mesh into hexahedra (e.g. Mesh.RecombineAll = 1 with transfinite volumes) and save as format 4.1")]
    NonHexVolume {
        /// File name.
        file: String,
        /// 1-based index of the element block in `$Elements`.
        block: usize,
        /// Dimension of the block's entity.
        entity_dim: i32,
        /// Tag of the block's entity.
        entity_tag: i32,
        /// Gmsh element type number.
        element_type: u32,
        /// Its name.
        name: &'static str,
    },
    /// A lower-dimensional element type that cannot belong to a hex mesh.
    #[error("{file}: element block {block} (entity {entity_dim} {entity_tag}): element type {element_type} ({name}) is not supported: expected points (15), lines (1), quadrangles (3) or hexahedra (5)")]
    UnsupportedElement {
        /// File name.
        file: String,
        /// 1-based index of the element block in `$Elements`.
        block: usize,
        /// Dimension of the block's entity.
        entity_dim: i32,
        /// Tag of the block's entity.
        entity_tag: i32,
        /// Gmsh element type number.
        element_type: u32,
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
    #[error("{file}: element {element} refers to node tag {node}, which is not in $Nodes")]
    UnknownNode {
        /// File name.
        file: String,
        /// Element tag.
        element: u64,
        /// Missing node tag.
        node: u64,
    },
    /// A hexahedron with zero volume.
    #[error("{file}: hexahedron {element} is degenerate (Jacobian {jacobian:e} at its centre)")]
    Degenerate {
        /// File name.
        file: String,
        /// Element tag.
        element: u64,
        /// det(dx/dxi) at the centre.
        jacobian: f64,
    },
    /// A point or line of a physical group uses a node no hexahedron uses,
    /// or a quadrangle of a physical group is not a boundary face.
    #[error("{file}: {what} {element} of physical group \"{group}\" is not on the hexahedral mesh{detail}")]
    NotOnMesh {
        /// File name.
        file: String,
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
    #[error("{file}: {source}{gmsh}")]
    Invalid {
        /// File name.
        file: String,
        /// What is wrong, with 0-based node and element indices.
        source: MeshError,
        /// The offending node or element by its Gmsh tag, ` [Gmsh ... N]`.
        gmsh: String,
    },
}

/// Reads a Gmsh 4.1 mesh of hexahedra (ASCII or binary) from `path`.
pub fn read_msh(path: impl AsRef<Path>) -> Result<HexMesh, GmshError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| GmshError::Io {
        file: file.clone(),
        source,
    })?;
    parse_msh_bytes(&bytes, &file)
}

/// Parses the text of a Gmsh 4.1 ASCII mesh; `file` names it in errors.
pub fn parse_msh(text: &str, file: &str) -> Result<HexMesh, GmshError> {
    parse_msh_bytes(text.as_bytes(), file)
}

/// Parses the content of a Gmsh 4.1 mesh, ASCII or binary; `file` names it
/// in errors.
pub fn parse_msh_bytes(bytes: &[u8], file: &str) -> Result<HexMesh, GmshError> {
    let syntax = |at: Position, message: String| GmshError::Syntax {
        file: file.to_string(),
        at,
        message,
    };
    let layout = Layout::scan(bytes).map_err(|(at, m)| syntax(at, m))?;
    let names = match layout.physical_names {
        Some(start) => physical_names(bytes, start).map_err(|(at, m)| syntax(at, m))?,
        None => BTreeMap::new(),
    };
    let buf = layout.patched(bytes);
    let input = &buf[layout.start..];
    // mshio 0.4 still has `unimplemented!` and unchecked arithmetic on some
    // malformed input; a bad file must be an error, not a crash.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mshio::parse_msh_bytes(input).map_err(|e| describe(&e, &buf, layout.binary))
    }));
    let msh = match parsed {
        Ok(Ok(msh)) => msh,
        Ok(Err((at, m))) => return Err(syntax(at, m)),
        Err(panic) => {
            let why = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown cause");
            return Err(syntax(Position::Unknown, format!("malformed Gmsh file ({why})")));
        }
    };
    from_msh(msh, names, &layout, file)
}

/// What the Gmsh header says and where the sections that need attention are,
/// found before `mshio` parses the file.
struct Layout {
    /// Offset of the `$MeshFormat` line.
    start: usize,
    binary: bool,
    /// Offset of the line after `$PhysicalNames`, and its line number.
    physical_names: Option<(usize, usize)>,
    /// Line of the `$Nodes` count line (ASCII).
    nodes_line: usize,
    /// Where `maxNodeTag` of the `$Nodes` header must be rewritten, and with what.
    patch: Option<(std::ops::Range<usize>, Vec<u8>)>,
    /// The rewritten `maxNodeTag`, to confirm mshio read the patched header.
    patched_max: Option<u64>,
}

/// Lines of `bytes`: (1-based number, offset of the line start, offset of
/// the next line, content without surrounding whitespace). In a binary file
/// the binary data splits into meaningless "lines"; only exact section-header
/// lines are used.
fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, usize, usize, &[u8])> {
    let mut offset = 0;
    bytes.split(|&b| b == b'\n').enumerate().map(move |(i, l)| {
        let start = offset;
        offset += l.len() + 1;
        (i + 1, start, offset, l.trim_ascii())
    })
}

/// The line containing byte `offset`.
fn line_of(bytes: &[u8], offset: usize) -> usize {
    1 + bytes[..offset.min(bytes.len())].iter().filter(|&&b| b == b'\n').count()
}

/// The whitespace-free token at `offset`, for messages ("end of file" at the end).
fn token_at(bytes: &[u8], offset: usize) -> String {
    let rest = &bytes[offset.min(bytes.len())..];
    let rest = &rest[rest.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(rest.len())..];
    if rest.is_empty() {
        return "end of file".into();
    }
    let end = rest.iter().position(|b| b.is_ascii_whitespace()).unwrap_or(rest.len()).min(24);
    format!("\"{}\"", String::from_utf8_lossy(&rest[..end]))
}

/// The next `n` whitespace-separated tokens from `offset`, as byte ranges.
fn tokens_from(bytes: &[u8], mut offset: usize, n: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        while offset < bytes.len() && bytes[offset].is_ascii_whitespace() {
            offset += 1;
        }
        let start = offset;
        while offset < bytes.len() && !bytes[offset].is_ascii_whitespace() {
            offset += 1;
        }
        if start == offset {
            break;
        }
        out.push(start..offset);
    }
    out
}

type Located = (Position, String);

impl Layout {
    fn scan(bytes: &[u8]) -> Result<Layout, Located> {
        let mut it = lines(bytes).filter(|l| !l.3.is_empty());
        let (n, start, _, first) = it
            .next()
            .ok_or((Position::Line(1), "empty file, expected $MeshFormat".to_string()))?;
        if first != b"$MeshFormat" {
            let found = String::from_utf8_lossy(&first[..first.len().min(40)]);
            return Err((Position::Line(n), format!("expected $MeshFormat first, found \"{found}\"")));
        }
        let (n, _, hend, h) = it
            .next()
            .ok_or((Position::Line(n), "unexpected end of file in $MeshFormat".to_string()))?;
        let h = std::str::from_utf8(h).unwrap_or("");
        let t: Vec<&str> = h.split_whitespace().collect();
        let at = Position::Line(n);
        let version = t.first().copied().unwrap_or("");
        if version.parse::<f64>() != Ok(4.1) {
            return Err((
                at,
                format!("Gmsh format version \"{version}\" is not supported: save the mesh as version 4.1 (Mesh.MshFileVersion = 4.1)"),
            ));
        }
        let binary = match t.get(1).copied() {
            Some("0") => false,
            Some("1") => true,
            other => {
                return Err((
                    at,
                    format!("expected file type 0 (ASCII) or 1 (binary), found \"{}\"", other.unwrap_or("")),
                ))
            }
        };
        let size_t: usize = match t.get(2).and_then(|s| s.parse().ok()) {
            Some(s @ (4 | 8)) => s,
            Some(s) if !binary && s < 256 => s,
            _ => {
                return Err((
                    at,
                    format!(
                        "expected data size 8 (sizeof(size_t)), found \"{}\"",
                        t.get(2).copied().unwrap_or("")
                    ),
                ))
            }
        };
        // Binary: the header line is followed by the integer 1 in the file's byte order.
        let little = if binary {
            let p = hend;
            let one: [u8; 4] = bytes
                .get(p..p + 4)
                .and_then(|s| s.try_into().ok())
                .ok_or((Position::Byte(p), "binary header: missing the endianness marker".to_string()))?;
            match (i32::from_le_bytes(one), i32::from_be_bytes(one)) {
                (1, _) => true,
                (_, 1) => false,
                _ => return Err((Position::Byte(p), "binary header: the endianness marker is not 1".to_string())),
            }
        } else {
            true
        };

        let mut layout = Layout {
            start,
            binary,
            physical_names: None,
            nodes_line: n,
            patch: None,
            patched_max: None,
        };
        // Gmsh writes `$PhysicalNames` (always text) before the binary
        // sections; in a binary file only look there, where no binary data
        // can masquerade as a section header.
        let mut in_binary = false;
        let (mut nodes, mut elements) = (None, None);
        for (n, _, end, l) in lines(bytes) {
            match l {
                b"$PhysicalNames" if !in_binary && layout.physical_names.is_none() => layout.physical_names = Some((end, n + 1)),
                b"$Nodes" if nodes.is_none() => nodes = Some((n, end)),
                b"$Elements" if elements.is_none() => elements = Some((n, end)),
                _ => {}
            }
            if binary && matches!(l, b"$Entities" | b"$PartitionedEntities" | b"$Nodes" | b"$Elements") {
                in_binary = true;
            }
        }
        // The four size_t of a section header: (count of blocks, count, min tag, max tag).
        let header = |p: usize| -> Option<([u64; 4], Vec<std::ops::Range<usize>>)> {
            let mut v = [0u64; 4];
            let mut ranges = Vec::with_capacity(4);
            for (k, x) in v.iter_mut().enumerate() {
                if binary {
                    let r = p + k * size_t..p + (k + 1) * size_t;
                    let b = bytes.get(r.clone())?;
                    let mut w = [0u8; 8];
                    if little {
                        w[..size_t].copy_from_slice(b);
                        *x = u64::from_le_bytes(w);
                    } else {
                        w[8 - size_t..].copy_from_slice(b);
                        *x = u64::from_be_bytes(w);
                    }
                    ranges.push(r);
                } else {
                    let r = tokens_from(bytes, if k == 0 { p } else { ranges[k - 1].end }, 1).pop()?;
                    *x = std::str::from_utf8(&bytes[r.clone()]).ok()?.parse().ok()?;
                    ranges.push(r);
                }
            }
            Some((v, ranges))
        };
        let at = |n: usize, p: usize| if binary { Position::Byte(p) } else { Position::Line(n + 1) };
        // mshio computes `count - 1` unchecked: a zero count would overflow.
        if let Some((n, p)) = elements {
            if let Some(([_, 0, _, _], _)) = header(p) {
                return Err((at(n, p), "$Elements holds no elements".into()));
            }
        }
        if let Some((n, p)) = nodes {
            layout.nodes_line = n + 1;
            if let Some(([_, count, min, max], ranges)) = header(p) {
                if count == 0 {
                    return Err((at(n, p), "$Nodes holds no nodes".into()));
                }
                // mshio keeps the node tags only when they are sparse
                // (max - min > count - 1) and otherwise assumes they run
                // min, min + 1, ... in file order, which dense tags written
                // out of order break. A larger max tag makes it keep them.
                if min >= 1 && max >= min && max - min < count {
                    let new = min.checked_add(count).filter(|&m| size_t == 8 || m <= u32::MAX as u64);
                    let new = new.ok_or((at(n, p), format!("node tags {min}..{max} are too large")))?;
                    let bytes = if !binary {
                        new.to_string().into_bytes()
                    } else if little {
                        new.to_le_bytes()[..size_t].to_vec()
                    } else {
                        new.to_be_bytes()[8 - size_t..].to_vec()
                    };
                    layout.patch = Some((ranges[3].clone(), bytes));
                    layout.patched_max = Some(new);
                }
            }
        }
        Ok(layout)
    }

    /// Where `$Nodes` errors found after parsing are reported.
    fn nodes_at(&self) -> Position {
        if self.binary {
            Position::Unknown
        } else {
            Position::Line(self.nodes_line)
        }
    }

    /// The file content for mshio, with the `$Nodes` header patched.
    fn patched<'a>(&self, bytes: &'a [u8]) -> std::borrow::Cow<'a, [u8]> {
        match &self.patch {
            None => bytes.into(),
            Some((range, new)) => {
                let mut v = Vec::with_capacity(bytes.len() + new.len());
                v.extend_from_slice(&bytes[..range.start]);
                v.extend_from_slice(new);
                v.extend_from_slice(&bytes[range.end..]);
                v.into()
            }
        }
    }
}

/// Turns an mshio error into a position and a message: the chain of what was
/// being parsed, what went wrong, and (ASCII) the token there.
fn describe(e: &mshio::MshParserError<&[u8]>, buf: &[u8], binary: bool) -> Located {
    let offset_of = |rest: &[u8]| (rest.as_ptr() as usize).saturating_sub(buf.as_ptr() as usize).min(buf.len());
    let msh: Vec<&(&[u8], MshParserErrorKind)> = e.filter_msh_errors().collect();
    // The innermost Gmsh-level entry says where the offending item starts;
    // the innermost entry of all is where parsing stopped.
    let offset = msh
        .first()
        .copied()
        .or(e.backtrace.first())
        .map_or(buf.len(), |(rest, _)| offset_of(rest));
    let mut parts: Vec<String> = msh.iter().rev().filter_map(|(_, k)| k.context().map(str::to_string)).collect();
    if let Some((_, k)) = msh.iter().find(|(_, k)| k.context().is_none()) {
        parts.push(k.to_string().trim_end_matches('.').to_string());
    }
    if binary {
        if parts.is_empty() {
            parts.push("malformed content".into());
        }
        return (Position::Byte(offset), parts.join(": "));
    }
    if parts.is_empty() {
        // Typically a count that does not match what follows it.
        let section = buf[..offset]
            .split(|&b| b == b'\n')
            .rev()
            .map(<[u8]>::trim_ascii)
            .find(|l| l.starts_with(b"$"))
            .map_or("the file".into(), |l| String::from_utf8_lossy(l).into_owned());
        parts.push(format!(
            "unexpected content in {section} (does a count match the entries that follow it?)"
        ));
    }
    // Name what an element must look like: the block header gives its type.
    if msh.iter().any(|(_, k)| *k == MshParserErrorKind::InvalidElementDefinition) {
        let block = msh
            .iter()
            .find(|(_, k)| k.context().is_some_and(|c| c.starts_with("element entity block")));
        let etype = block.and_then(|(rest, _)| {
            let t = tokens_from(buf, offset_of(rest), 3).pop()?;
            std::str::from_utf8(&buf[t]).ok()?.parse::<u32>().ok()
        });
        if let Some((name, Some(nodes), _)) = etype.map(element_info) {
            parts.push(format!("expected an element tag and {nodes} node tags per {name}"));
        }
    }
    (
        Position::Line(line_of(buf, offset)),
        format!("{} (at {})", parts.join(": "), token_at(buf, offset)),
    )
}

/// Parses `$PhysicalNames` from `(offset, line)` of its first content line.
fn physical_names(bytes: &[u8], (offset, first): (usize, usize)) -> Result<BTreeMap<(i32, i32), String>, Located> {
    let mut it = lines(&bytes[offset.min(bytes.len())..])
        .map(|(n, _, _, l)| (n + first - 1, l))
        .filter(|l| !l.1.is_empty());
    let mut next = |what: &str| -> Result<(usize, &str), Located> {
        let (n, l) = it.next().ok_or((
            Position::Line(line_of(bytes, bytes.len())),
            format!("unexpected end of file, expected {what}"),
        ))?;
        let s = std::str::from_utf8(l).map_err(|_| (Position::Line(n), format!("expected {what}, found non-text bytes")))?;
        Ok((n, s))
    };
    let (n, l) = next("number of physical names")?;
    let count: usize = l
        .parse()
        .map_err(|_| (Position::Line(n), format!("expected number of physical names, found \"{l}\"")))?;
    let mut names = BTreeMap::new();
    for _ in 0..count {
        let (n, l) = next("a physical name")?;
        let bad = |what: &str| (Position::Line(n), format!("expected {what}, found \"{l}\""));
        let mut it = l.splitn(3, char::is_whitespace);
        let dim: i32 = it.next().and_then(|t| t.parse().ok()).ok_or_else(|| bad("physical dimension"))?;
        let tag: i32 = it.next().and_then(|t| t.parse().ok()).ok_or_else(|| bad("physical tag"))?;
        let name = it
            .next()
            .map(str::trim)
            .and_then(|r| r.strip_prefix('"'))
            .and_then(|r| r.strip_suffix('"'))
            .ok_or_else(|| bad("dimension, tag and a quoted physical name"))?;
        names.insert((dim, tag), name.to_string());
    }
    let (n, l) = next("$EndPhysicalNames")?;
    if l != "$EndPhysicalNames" {
        return Err((Position::Line(n), format!("expected $EndPhysicalNames, found \"{l}\"")));
    }
    Ok(names)
}

fn element_info(t: u32) -> (&'static str, Option<usize>, u8) {
    // (name, node count, dimension)
    match t {
        1 => ("2-node line", Some(2), 1),
        2 => ("3-node triangle", Some(3), 2),
        3 => ("4-node quadrangle", Some(4), 2),
        4 => ("4-node tetrahedron", Some(4), 3),
        5 => ("8-node hexahedron", Some(8), 3),
        6 => ("6-node prism", Some(6), 3),
        7 => ("5-node pyramid", Some(5), 3),
        8 => ("3-node line", Some(3), 1),
        9 => ("6-node triangle", Some(6), 2),
        10 => ("9-node quadrangle", Some(9), 2),
        11 => ("10-node tetrahedron", Some(10), 3),
        12 => ("27-node hexahedron", Some(27), 3),
        13 => ("18-node prism", Some(18), 3),
        14 => ("14-node pyramid", Some(14), 3),
        15 => ("1-node point", Some(1), 0),
        16 => ("8-node quadrangle", Some(8), 2),
        17 => ("20-node hexahedron", Some(20), 3),
        18 => ("15-node prism", Some(15), 3),
        19 => ("13-node pyramid", Some(13), 3),
        _ => ("higher-order or special element", None, 255),
    }
}

/// A hexahedron as read: (element tag, (entity dim, entity tag), node tags).
type RawHex = (u64, (i32, i32), [u64; 8]);

/// A lower-dimensional element kept for the physical groups.
struct Tagged {
    tag: u64,
    entity: (i32, i32),
    nodes: Vec<u64>,
}

/// Collects what the mesh needs from mshio's representation.
fn from_msh(
    msh: mshio::MshFile<u64, i32, f64>,
    names: BTreeMap<(i32, i32), String>,
    layout: &Layout,
    file: &str,
) -> Result<HexMesh, GmshError> {
    let syntax = |at: Position, message: String| GmshError::Syntax {
        file: file.to_string(),
        at,
        message,
    };
    let mut entity_groups: HashMap<(i32, i32), Vec<i32>> = HashMap::new();
    if let Some(e) = &msh.data.entities {
        let points = e.points.iter().map(|x| (0, x.tag, &x.physical_tags));
        let curves = e.curves.iter().map(|x| (1, x.tag, &x.physical_tags));
        let surfaces = e.surfaces.iter().map(|x| (2, x.tag, &x.physical_tags));
        let volumes = e.volumes.iter().map(|x| (3, x.tag, &x.physical_tags));
        for (dim, tag, phys) in points.chain(curves).chain(surfaces).chain(volumes) {
            entity_groups.insert((dim, tag), phys.clone());
        }
    }

    let Some(section) = msh.data.nodes else {
        return Err(GmshError::MissingSection {
            file: file.into(),
            section: "Nodes",
        });
    };
    if layout.patched_max.is_some_and(|m| m != section.max_node_tag) {
        // Binary data that happened to look like a `$Nodes` line.
        return Err(syntax(Position::Unknown, "could not locate the $Nodes header".into()));
    }
    let mut nodes: BTreeMap<u64, Vec3> = BTreeMap::new();
    let mut next_tag = section.min_node_tag;
    for (b, block) in section.node_blocks.iter().enumerate() {
        let tags: Vec<u64> = match &block.node_tags {
            Some(map) => {
                let mut tags = vec![None; block.nodes.len()];
                for (&tag, &i) in map {
                    tags[i] = Some(tag);
                }
                tags.into_iter()
                    .collect::<Option<_>>()
                    .ok_or_else(|| syntax(layout.nodes_at(), format!("node block {} lists a node tag twice", b + 1)))?
            }
            // Tags min, min + 1, ... in file order (mshio's reading of dense tags).
            None => (next_tag..next_tag + block.nodes.len() as u64).collect(),
        };
        next_tag += block.nodes.len() as u64;
        for (tag, p) in tags.into_iter().zip(&block.nodes) {
            if nodes.insert(tag, Vec3::new(p.x, p.y, p.z)).is_some() {
                return Err(syntax(layout.nodes_at(), format!("node tag {tag} appears twice")));
            }
        }
    }
    if nodes.len() as u64 != section.num_nodes {
        return Err(syntax(
            layout.nodes_at(),
            format!("$Nodes announces {} nodes, its blocks hold {}", section.num_nodes, nodes.len()),
        ));
    }

    let Some(section) = msh.data.elements else {
        return Err(GmshError::MissingSection {
            file: file.into(),
            section: "Elements",
        });
    };
    let mut hexes: Vec<RawHex> = Vec::new();
    let mut others: Vec<Tagged> = Vec::new();
    for (b, block) in section.element_blocks.into_iter().enumerate() {
        let etype = block.element_type as u32;
        let (name, _, tdim) = element_info(etype);
        let (entity_dim, entity_tag) = (block.entity_dim, block.entity_tag);
        let file = file.to_string();
        if etype != 5 && (tdim == 3 || entity_dim == 3) {
            return Err(GmshError::NonHexVolume {
                file,
                block: b + 1,
                entity_dim,
                entity_tag,
                element_type: etype,
                name,
            });
        }
        if !matches!(etype, 1 | 3 | 5 | 15) {
            return Err(GmshError::UnsupportedElement {
                file,
                block: b + 1,
                entity_dim,
                entity_tag,
                element_type: etype,
                name,
            });
        }
        for e in block.elements {
            if etype == 5 {
                let conn: [u64; 8] = e.nodes.as_slice().try_into().expect("mshio reads 8 nodes per hexahedron");
                hexes.push((e.element_tag, (entity_dim, entity_tag), conn));
            } else {
                others.push(Tagged {
                    tag: e.element_tag,
                    entity: (entity_dim, entity_tag),
                    nodes: e.nodes,
                });
            }
        }
    }
    if hexes.is_empty() {
        return Err(GmshError::NoHexahedra { file: file.into() });
    }
    build(file, names, entity_groups, nodes, hexes, others)
}

fn build(
    file: &str,
    names: BTreeMap<(i32, i32), String>,
    entity_groups: HashMap<(i32, i32), Vec<i32>>,
    all_nodes: BTreeMap<u64, Vec3>,
    hexes: Vec<RawHex>,
    others: Vec<Tagged>,
) -> Result<HexMesh, GmshError> {
    let file = file.to_string();
    for &(element, _, conn) in &hexes {
        if let Some(&node) = conn.iter().find(|t| !all_nodes.contains_key(t)) {
            return Err(GmshError::UnknownNode { file, element, node });
        }
    }
    // Keep nodes used by hexahedra, numbered by ascending tag.
    let mut used: Vec<u64> = hexes.iter().flat_map(|h| h.2).collect();
    used.sort_unstable();
    used.dedup();
    let index: HashMap<u64, usize> = used.iter().enumerate().map(|(i, &t)| (t, i)).collect();
    let nodes: Vec<Vec3> = used.iter().map(|t| all_nodes[t]).collect();
    let elements = hexes.iter().map(|h| h.2.map(|t| index[&t])).collect();
    let mut mesh = HexMesh::new(nodes, elements).expect("indices come from the node map");
    let invalid = |source: MeshError| {
        let gmsh = match &source {
            MeshError::BadCoordinate { node, .. } => format!(" [Gmsh node tag {}]", used[*node]),
            MeshError::NotPositive { element, node, .. } => {
                format!(" [Gmsh hexahedron {}, node tag {}]", hexes[*element].0, used[*node])
            }
            _ => String::new(),
        };
        GmshError::Invalid {
            file: file.clone(),
            source,
            gmsh,
        }
    };
    // Coordinates first: a far or non-finite node makes the Jacobians below
    // meaningless, and the message should name the node.
    mesh.check_coordinates().map_err(invalid)?;
    let grad = hex8::shape_gradients([0.0; 3]);
    for (e, &(tag, _, _)) in hexes.iter().enumerate() {
        let c = mesh.elements[e];
        let det = hex8::jacobian(&mesh.element_coords(e), &grad).determinant();
        if det.is_nan() || det == 0.0 {
            return Err(GmshError::Degenerate {
                file,
                element: tag,
                jacobian: det,
            });
        }
        if det < 0.0 {
            mesh.elements[e] = [c[0], c[3], c[2], c[1], c[4], c[7], c[6], c[5]];
        }
    }
    mesh.check_valid().map_err(invalid)?;

    // Physical groups of the lower-dimensional elements.
    let group_name = |dim: i32, tag: i32| names.get(&(dim, tag)).cloned().unwrap_or_else(|| format!("physical_{dim}_{tag}"));
    let mut boundary: HashMap<[usize; 4], Quad> = HashMap::new();
    if others.iter().any(|o| o.nodes.len() == 4) {
        for q in mesh.boundary_quads() {
            let mut k = q.nodes;
            k.sort_unstable();
            boundary.insert(k, q);
        }
    }
    let mut node_sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut face_sets: BTreeMap<String, Vec<Quad>> = BTreeMap::new();
    for o in &others {
        let Some(phys) = entity_groups.get(&o.entity) else { continue };
        let what = match o.nodes.len() {
            1 => "point",
            2 => "line",
            _ => "quadrangle",
        };
        for &p in phys {
            let group = group_name(o.entity.0, p);
            let mut idx = Vec::with_capacity(o.nodes.len());
            for t in &o.nodes {
                match index.get(t) {
                    Some(&i) => idx.push(i),
                    None => {
                        return Err(GmshError::NotOnMesh {
                            file,
                            what,
                            element: o.tag,
                            group,
                            detail: ": it uses a node that no hexahedron uses",
                        })
                    }
                }
            }
            if o.nodes.len() == 4 {
                let mut k = [idx[0], idx[1], idx[2], idx[3]];
                k.sort_unstable();
                let Some(&q) = boundary.get(&k) else {
                    return Err(GmshError::NotOnMesh {
                        file,
                        what,
                        element: o.tag,
                        group,
                        detail: " boundary: face sets must be boundary faces",
                    });
                };
                face_sets.entry(group.clone()).or_default().push(q);
            }
            node_sets.entry(group).or_default().extend(idx);
        }
    }
    // Physical volumes: node sets of their hexahedra.
    for (e, h) in hexes.iter().enumerate() {
        if let Some(phys) = entity_groups.get(&h.1) {
            for &p in phys {
                node_sets.entry(group_name(3, p)).or_default().extend(mesh.elements[e]);
            }
        }
    }
    for v in node_sets.values_mut() {
        v.sort_unstable();
        v.dedup();
    }
    for f in face_sets.values_mut() {
        f.sort_unstable_by_key(|q| (q.element, q.local_face));
        f.dedup();
    }
    for (name, f) in &face_sets {
        let nodes = face_nodes(f);
        let set = node_sets.entry(name.clone()).or_default();
        set.extend(nodes);
        set.sort_unstable();
        set.dedup();
    }
    mesh.node_sets = node_sets;
    mesh.face_sets = face_sets;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality;

    /// Two unit cubes along x with sparse node tags, a named top surface
    /// (both top quads), a named point and an unnamed line.
    const TWO_CUBES: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
0 7 "corner"
2 1 "top face"
3 2 "body"
$EndPhysicalNames
$Entities
1 1 1 1
1 0 0 0 1 7
1 0 0 0 2 0 0 1 3 2 1 -2
1 0 0 1 2 1 1 1 1 0
1 0 0 0 2 1 1 1 2 0
$EndEntities
$Nodes
3 12 10 120
0 1 0 1
10
0 0 0
1 1 0 1
40
2 0 0
3 1 0 10
20
30
50
60
70
80
90
100
110
120
1 0 0
0 1 0
1 1 0
2 1 0
0 0 1
1 0 1
2 0 1
0 1 1
1 1 1
2 1 1
$EndNodes
$Elements
4 6 1 6
0 1 15 1
1 10
1 1 1 1
2 10 20
2 1 3 2
3 70 80 110 100
4 80 90 120 110
3 1 5 2
5 10 20 50 30 70 80 110 100
6 20 40 60 50 80 90 120 110
$EndElements
"#;

    /// The `$Nodes` and `$Elements` of [`TWO_CUBES`] with tags t / 10: dense,
    /// but not in ascending order in the file.
    const TWO_CUBES_DENSE_TAGS: &str = "$Nodes
3 12 1 12
0 1 0 1
1
0 0 0
1 1 0 1
4
2 0 0
3 1 0 10
2
3
5
6
7
8
9
10
11
12
1 0 0
0 1 0
1 1 0
2 1 0
0 0 1
1 0 1
2 0 1
0 1 1
1 1 1
2 1 1
$EndNodes
$Elements
4 6 1 6
0 1 15 1
1 1
1 1 1 1
2 1 2
2 1 3 2
3 7 8 11 10
4 8 9 12 11
3 1 5 2
5 1 2 5 3 7 8 11 10
6 2 4 6 5 8 9 12 11
$EndElements
";

    #[test]
    fn reads_hand_written_two_cube_mesh() {
        let m = parse_msh(TWO_CUBES, "two-cubes.msh").unwrap();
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

    #[test]
    fn malformed_input_names_the_line() {
        // A bad coordinate on line 36 ("1 0 0" becomes "1 x 0").
        let lines: Vec<&str> = TWO_CUBES.lines().collect();
        assert_eq!(lines[35], "1 0 0");
        let bad = TWO_CUBES.replacen("\n1 0 0\n0 1 0\n", "\n1 x 0\n0 1 0\n", 1);
        let e = err(&bad);
        assert!(e.starts_with("bad.msh:36:") && e.contains("\"x\""), "{e}");
        // A hexahedron with seven nodes (line 58).
        let e = err(&TWO_CUBES.replace("6 20 40 60 50 80 90 120 110", "6 20 40 60 50 80 90 120"));
        assert!(e.starts_with("bad.msh:58:") && e.contains("8 node tags"), "{e}");
        // Truncated file.
        let e = err(&TWO_CUBES[..TWO_CUBES.find("$Elements").unwrap()]);
        assert!(e.contains("missing section $Elements"), "{e}");
        // Unknown node: found after parsing, so named by element tag, not line.
        let e = err(&TWO_CUBES.replace("6 20 40 60 50", "6 20 41 60 50"));
        assert!(
            e.starts_with("bad.msh:") && e.contains("element 6") && e.contains("node tag 41"),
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
    }

    #[test]
    fn input_that_trips_mshio_is_an_error_not_a_panic() {
        // mshio would compute `count - 1` on these zero counts.
        let e = err("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 1 1\n$EndNodes\n");
        assert!(e.starts_with("bad.msh:5:") && e.contains("no nodes"), "{e}");
        let e = err(&TWO_CUBES.replace("4 6 1 6", "4 0 1 6"));
        assert!(e.starts_with("bad.msh:48:") && e.contains("no elements"), "{e}");
        // ... and has no binary reader for these sizes.
        let e = err("$MeshFormat\n4.1 1 3\n\x01\x00\x00\x00\n$EndMeshFormat\n");
        assert!(e.starts_with("bad.msh:2:") && e.contains("data size"), "{e}");
        let e = err("$MeshFormat\n4.1 1 8\n\x02\x00\x00\x00\n$EndMeshFormat\n");
        assert!(e.contains("endianness"), "{e}");
        let e = err("");
        assert!(e.contains("$MeshFormat"), "{e}");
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

    /// [`TWO_CUBES`] in binary Gmsh 4.1 (little or big endian), written
    /// from the format specification; node tags are `node_tag(t)` of the
    /// ASCII tags t.
    fn two_cubes_binary(little: bool, node_tag: fn(u64) -> u64) -> Vec<u8> {
        struct W(Vec<u8>, bool);
        impl W {
            fn text(&mut self, s: &str) {
                self.0.extend_from_slice(s.as_bytes());
            }
            fn int(&mut self, v: i32) {
                let b = if self.1 { v.to_le_bytes() } else { v.to_be_bytes() };
                self.0.extend_from_slice(&b);
            }
            fn size(&mut self, v: u64) {
                let b = if self.1 { v.to_le_bytes() } else { v.to_be_bytes() };
                self.0.extend_from_slice(&b);
            }
            fn double(&mut self, v: f64) {
                let b = if self.1 { v.to_le_bytes() } else { v.to_be_bytes() };
                self.0.extend_from_slice(&b);
            }
        }
        let mut w = W(Vec::new(), little);
        w.text("$MeshFormat\n4.1 1 8\n");
        w.int(1);
        w.text("\n$EndMeshFormat\n");
        w.text("$PhysicalNames\n3\n0 7 \"corner\"\n2 1 \"top face\"\n3 2 \"body\"\n$EndPhysicalNames\n");
        w.text("$Entities\n");
        for n in [1, 1, 1, 1] {
            w.size(n);
        }
        // Point 1 in physical group 7.
        w.int(1);
        for x in [0.0; 3] {
            w.double(x);
        }
        w.size(1);
        w.int(7);
        // (tag, bounding box, physical tags, bounding entities) of the curve,
        // the surface and the volume.
        type Entity<'a> = (i32, [f64; 6], &'a [i32], &'a [i32]);
        let entities: [Entity; 3] = [
            (1, [0.0, 0.0, 0.0, 2.0, 0.0, 0.0], &[3], &[1, -2]),
            (1, [0.0, 0.0, 1.0, 2.0, 1.0, 1.0], &[1], &[]),
            (1, [0.0, 0.0, 0.0, 2.0, 1.0, 1.0], &[2], &[]),
        ];
        for (tag, bbox, phys, bounds) in entities {
            w.int(tag);
            for x in bbox {
                w.double(x);
            }
            w.size(phys.len() as u64);
            for &p in phys {
                w.int(p);
            }
            w.size(bounds.len() as u64);
            for &b in bounds {
                w.int(b);
            }
        }
        w.text("\n$EndEntities\n$Nodes\n");
        // (dim, tag, ASCII node tags) of the node blocks, and the coordinates of each tag.
        let blocks: [(i32, i32, &[u64]); 3] = [(0, 1, &[10]), (1, 1, &[40]), (3, 1, &[20, 30, 50, 60, 70, 80, 90, 100, 110, 120])];
        let coords = |t: u64| match t {
            10 => [0.0, 0.0, 0.0],
            20 => [1.0, 0.0, 0.0],
            30 => [0.0, 1.0, 0.0],
            40 => [2.0, 0.0, 0.0],
            50 => [1.0, 1.0, 0.0],
            60 => [2.0, 1.0, 0.0],
            70 => [0.0, 0.0, 1.0],
            80 => [1.0, 0.0, 1.0],
            90 => [2.0, 0.0, 1.0],
            100 => [0.0, 1.0, 1.0],
            110 => [1.0, 1.0, 1.0],
            _ => [2.0, 1.0, 1.0],
        };
        let tags: Vec<u64> = blocks.iter().flat_map(|b| b.2.iter().map(|&t| node_tag(t))).collect();
        for v in [3, 12, *tags.iter().min().unwrap(), *tags.iter().max().unwrap()] {
            w.size(v);
        }
        for (dim, tag, ts) in blocks {
            w.int(dim);
            w.int(tag);
            w.int(0);
            w.size(ts.len() as u64);
            for &t in ts {
                w.size(node_tag(t));
            }
            for &t in ts {
                for x in coords(t) {
                    w.double(x);
                }
            }
        }
        w.text("\n$EndNodes\n$Elements\n");
        for v in [4, 6, 1, 6] {
            w.size(v);
        }
        let elements: [(i32, i32, i32, &[&[u64]]); 4] = [
            (0, 1, 15, &[&[1, 10]]),
            (1, 1, 1, &[&[2, 10, 20]]),
            (2, 1, 3, &[&[3, 70, 80, 110, 100], &[4, 80, 90, 120, 110]]),
            (
                3,
                1,
                5,
                &[&[5, 10, 20, 50, 30, 70, 80, 110, 100], &[6, 20, 40, 60, 50, 80, 90, 120, 110]],
            ),
        ];
        for (dim, tag, etype, els) in elements {
            w.int(dim);
            w.int(tag);
            w.int(etype);
            w.size(els.len() as u64);
            for e in els {
                w.size(e[0]);
                for &t in &e[1..] {
                    w.size(node_tag(t));
                }
            }
        }
        w.text("\n$EndElements\n");
        w.0
    }

    #[test]
    fn binary_file_gives_the_same_mesh_as_ascii() {
        let ascii = parse_msh(TWO_CUBES, "two-cubes.msh").unwrap();
        for little in [true, false] {
            let bin = two_cubes_binary(little, |t| t);
            let m = parse_msh_bytes(&bin, "two-cubes-binary.msh").unwrap();
            assert_same_mesh(&m, &ascii, 0.0);
        }
    }

    #[test]
    fn dense_node_tags_out_of_order_keep_their_tags() {
        // Tags 1..12, but the first blocks hold tags 1 and 4: numbering must
        // follow the tags, not the order in the file.
        let ascii = parse_msh(TWO_CUBES, "two-cubes.msh").unwrap();
        for little in [true, false] {
            let bin = two_cubes_binary(little, |t| t / 10);
            let m = parse_msh_bytes(&bin, "dense.msh").unwrap();
            assert_same_mesh(&m, &ascii, 0.0);
        }
        let dense = format!("{}{}", &TWO_CUBES[..TWO_CUBES.find("$Nodes").unwrap()], TWO_CUBES_DENSE_TAGS);
        let m = parse_msh(&dense, "dense.msh").unwrap();
        assert_same_mesh(&m, &ascii, 0.0);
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
        let cut = &bin[..bin.len() - 100];
        let e = parse_msh_bytes(cut, "cut.msh").unwrap_err().to_string();
        assert!(e.starts_with("cut.msh (byte "), "{e}");
    }

    #[test]
    fn tangled_hexahedron_is_rejected() {
        // Swapping two top nodes of hexahedron 5 twists its top face: the
        // Jacobian at the centre stays positive, two corners are negative.
        let text = TWO_CUBES.replace("5 10 20 50 30 70 80 110 100", "5 10 20 50 30 70 80 100 110");
        let e = err(&text);
        assert!(e.starts_with("bad.msh: element 0 is inverted, tangled or degenerate"), "{e}");
        assert!(e.contains("Gmsh hexahedron 5") && e.contains("scaled Jacobian -"), "{e}");
        // The same in a binary file.
        let mut bin = two_cubes_binary(true, |t| t);
        let conn: Vec<u8> = [5u64, 10, 20, 50, 30, 70, 80, 110, 100]
            .iter()
            .flat_map(|t| t.to_le_bytes())
            .collect();
        let at = bin.windows(conn.len()).position(|w| w == conn).unwrap();
        bin[at + 6 * 8..at + 9 * 8].copy_from_slice(&[80u64, 100, 110].map(u64::to_le_bytes).concat());
        let e = parse_msh_bytes(&bin, "bad.msh").unwrap_err().to_string();
        assert!(e.contains("Gmsh hexahedron 5"), "{e}");
    }

    #[test]
    fn far_node_is_rejected() {
        // Node tag 110 at (1, 1, 1e300): areas and volumes would overflow.
        let e = err(&TWO_CUBES.replace("0 1 1\n1 1 1\n", "0 1 1\n1 1 1e300\n"));
        assert!(e.starts_with("bad.msh: node 10 has coordinate z = 1e300"), "{e}");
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
        let dir = scratch_dir("gmsh-meshio");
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
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
