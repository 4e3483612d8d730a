//! Import of hexahedral meshes from Gmsh `.msh` files, format 4.1 ASCII.
//!
//! Read sections: `$MeshFormat` (must be 4.1, ASCII), `$PhysicalNames`,
//! `$Entities` (for the physical groups of each entity), `$Nodes` and
//! `$Elements`; any other section is skipped.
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
//!
//! Errors name the file and, for malformed content, the line.

use crate::{generators::face_nodes, hex8, HexMesh, Quad, Vec3};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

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
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// A volume element that is not an 8-node hexahedron.
    #[error("{file}:{line}: volume element type {element_type} ({name}) is not supported: only 8-node hexahedra (Gmsh type 5) can be imported; recombine the mesh into hexahedra (e.g. Mesh.RecombineAll = 1 with transfinite volumes) and save as format 4.1")]
    NonHexVolume {
        /// File name.
        file: String,
        /// Line of the element block header.
        line: usize,
        /// Gmsh element type number.
        element_type: u32,
        /// Its name.
        name: &'static str,
    },
    /// A lower-dimensional element type that cannot belong to a hex mesh.
    #[error("{file}:{line}: element type {element_type} ({name}) is not supported: expected points (15), lines (1), quadrangles (3) or hexahedra (5)")]
    UnsupportedElement {
        /// File name.
        file: String,
        /// Line of the element block header.
        line: usize,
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
    #[error("{file}:{line}: element {element} refers to node tag {node}, which is not in $Nodes")]
    UnknownNode {
        /// File name.
        file: String,
        /// Line of the element.
        line: usize,
        /// Element tag.
        element: u64,
        /// Missing node tag.
        node: u64,
    },
    /// A hexahedron with zero volume.
    #[error("{file}:{line}: hexahedron {element} is degenerate (Jacobian {jacobian:e} at its centre)")]
    Degenerate {
        /// File name.
        file: String,
        /// Line of the element.
        line: usize,
        /// Element tag.
        element: u64,
        /// det(dx/dxi) at the centre.
        jacobian: f64,
    },
    /// A point or line of a physical group uses a node no hexahedron uses,
    /// or a quadrangle of a physical group is not a boundary face.
    #[error("{file}:{line}: {what} {element} of physical group \"{group}\" is not on the hexahedral mesh{detail}")]
    NotOnMesh {
        /// File name.
        file: String,
        /// Line of the element.
        line: usize,
        /// "point", "line" or "quadrangle".
        what: &'static str,
        /// Element tag.
        element: u64,
        /// Group name.
        group: String,
        /// Extra explanation.
        detail: &'static str,
    },
}

/// Reads a Gmsh 4.1 ASCII mesh of hexahedra from `path`.
pub fn read_msh(path: impl AsRef<Path>) -> Result<HexMesh, GmshError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| GmshError::Io {
        file: file.clone(),
        source,
    })?;
    parse_msh(&text, &file)
}

/// Parses the text of a Gmsh 4.1 ASCII mesh; `file` names it in errors.
pub fn parse_msh(text: &str, file: &str) -> Result<HexMesh, GmshError> {
    Parser {
        file,
        lines: text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).collect(),
        pos: 0,
    }
    .run()
}

fn element_info(t: u32) -> (&'static str, Option<usize>, u8) {
    // (name, node count if supported for skipping, dimension)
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
        _ => ("unknown type", None, 255),
    }
}

struct Parser<'a> {
    file: &'a str,
    lines: Vec<(usize, &'a str)>,
    pos: usize,
}

/// A hexahedron as read: (line, element tag, (entity dim, entity tag), node tags).
type RawHex = (usize, u64, (u8, i64), [u64; 8]);

/// A lower-dimensional element kept for the physical groups.
struct Tagged {
    line: usize,
    tag: u64,
    entity: (u8, i64),
    nodes: Vec<u64>,
}

impl<'a> Parser<'a> {
    fn syntax(&self, line: usize, message: impl Into<String>) -> GmshError {
        GmshError::Syntax {
            file: self.file.to_string(),
            line,
            message: message.into(),
        }
    }

    fn last_line(&self) -> usize {
        self.lines.last().map_or(1, |l| l.0)
    }

    /// Next non-empty line.
    fn next_line(&mut self, what: &str) -> Result<(usize, &'a str), GmshError> {
        while self.pos < self.lines.len() {
            let l = self.lines[self.pos];
            self.pos += 1;
            if !l.1.is_empty() {
                return Ok(l);
            }
        }
        Err(self.syntax(self.last_line(), format!("unexpected end of file, expected {what}")))
    }

    /// Next non-empty line split into whitespace tokens.
    fn tokens(&mut self, what: &str) -> Result<(usize, Vec<&'a str>), GmshError> {
        let (n, l) = self.next_line(what)?;
        Ok((n, l.split_whitespace().collect()))
    }

    fn num<T: std::str::FromStr>(&self, line: usize, tok: Option<&&str>, what: &str) -> Result<T, GmshError> {
        let t = tok.ok_or_else(|| self.syntax(line, format!("missing {what}")))?;
        t.parse().map_err(|_| self.syntax(line, format!("expected {what}, found \"{t}\"")))
    }

    fn expect_end(&mut self, section: &str) -> Result<(), GmshError> {
        let (n, l) = self.next_line(&format!("$End{section}"))?;
        if l != format!("$End{section}") {
            return Err(self.syntax(n, format!("expected $End{section}, found \"{l}\"")));
        }
        Ok(())
    }

    fn run(mut self) -> Result<HexMesh, GmshError> {
        let mut names: BTreeMap<(u8, i64), String> = BTreeMap::new();
        let mut entity_groups: HashMap<(u8, i64), Vec<i64>> = HashMap::new();
        let mut nodes: BTreeMap<u64, Vec3> = BTreeMap::new();
        let mut hexes: Vec<RawHex> = Vec::new();
        let mut others: Vec<Tagged> = Vec::new();
        let (mut seen_format, mut seen_nodes, mut seen_elements) = (false, false, false);

        while self.pos < self.lines.len() {
            let (n, l) = self.lines[self.pos];
            self.pos += 1;
            if l.is_empty() {
                continue;
            }
            let Some(section) = l.strip_prefix('$') else {
                return Err(self.syntax(n, format!("expected a section header such as $MeshFormat, found \"{l}\"")));
            };
            if !seen_format && section != "MeshFormat" {
                return Err(self.syntax(n, format!("expected $MeshFormat first, found \"{l}\"")));
            }
            match section {
                "MeshFormat" => {
                    self.mesh_format()?;
                    seen_format = true;
                }
                "PhysicalNames" => self.physical_names(&mut names)?,
                "Entities" => self.entities(&mut entity_groups)?,
                "Nodes" => {
                    self.nodes(&mut nodes)?;
                    seen_nodes = true;
                }
                "Elements" => {
                    self.elements(&mut hexes, &mut others)?;
                    seen_elements = true;
                }
                other => {
                    // Skip an unknown section up to its end marker.
                    let end = format!("$End{other}");
                    loop {
                        let (_, l) = self.next_line(&end)?;
                        if l == end {
                            break;
                        }
                    }
                }
            }
        }
        let file = self.file.to_string();
        if !seen_format {
            return Err(GmshError::MissingSection {
                file,
                section: "MeshFormat",
            });
        }
        if !seen_nodes {
            return Err(GmshError::MissingSection { file, section: "Nodes" });
        }
        if !seen_elements {
            return Err(GmshError::MissingSection { file, section: "Elements" });
        }
        if hexes.is_empty() {
            return Err(GmshError::NoHexahedra { file });
        }
        self.build(names, entity_groups, nodes, hexes, others)
    }

    fn mesh_format(&mut self) -> Result<(), GmshError> {
        let (n, t) = self.tokens("version file-type data-size")?;
        let version = t.first().copied().unwrap_or("");
        if version != "4.1" {
            return Err(self.syntax(
                n,
                format!("Gmsh format version {version} is not supported: save the mesh as version 4.1 ASCII (Mesh.MshFileVersion = 4.1)"),
            ));
        }
        let ftype: u32 = self.num(n, t.get(1), "file type (0 = ASCII)")?;
        if ftype != 0 {
            return Err(self.syntax(n, "binary Gmsh files are not supported: save as ASCII (Mesh.Binary = 0)"));
        }
        self.expect_end("MeshFormat")
    }

    fn physical_names(&mut self, names: &mut BTreeMap<(u8, i64), String>) -> Result<(), GmshError> {
        let (n, t) = self.tokens("number of physical names")?;
        let count: usize = self.num(n, t.first(), "number of physical names")?;
        for _ in 0..count {
            let (n, l) = self.next_line("a physical name")?;
            let mut it = l.splitn(3, char::is_whitespace);
            let toks: Vec<&str> = it.by_ref().take(2).collect();
            let dim: u8 = self.num(n, toks.first(), "physical dimension")?;
            let tag: i64 = self.num(n, toks.get(1), "physical tag")?;
            let rest = it.next().unwrap_or("").trim();
            let name = rest
                .strip_prefix('"')
                .and_then(|r| r.strip_suffix('"'))
                .ok_or_else(|| self.syntax(n, format!("expected a quoted physical name, found \"{rest}\"")))?;
            names.insert((dim, tag), name.to_string());
        }
        self.expect_end("PhysicalNames")
    }

    fn entities(&mut self, groups: &mut HashMap<(u8, i64), Vec<i64>>) -> Result<(), GmshError> {
        let (n, t) = self.tokens("entity counts")?;
        let mut counts = [0usize; 4];
        for (d, c) in counts.iter_mut().enumerate() {
            *c = self.num(n, t.get(d), "number of entities")?;
        }
        for (dim, &count) in counts.iter().enumerate() {
            for _ in 0..count {
                let (n, t) = self.tokens("an entity")?;
                let tag: i64 = self.num(n, t.first(), "entity tag")?;
                let skip = if dim == 0 { 4 } else { 7 };
                let np: usize = self.num(n, t.get(skip), "number of physical tags")?;
                let mut phys = Vec::with_capacity(np);
                for k in 0..np {
                    phys.push(self.num(n, t.get(skip + 1 + k), "physical tag")?);
                }
                groups.insert((dim as u8, tag), phys);
            }
        }
        self.expect_end("Entities")
    }

    fn nodes(&mut self, nodes: &mut BTreeMap<u64, Vec3>) -> Result<(), GmshError> {
        let (n, t) = self.tokens("node header")?;
        let blocks: usize = self.num(n, t.first(), "number of node blocks")?;
        let total: usize = self.num(n, t.get(1), "number of nodes")?;
        for _ in 0..blocks {
            let (n, t) = self.tokens("node block header")?;
            let dim: usize = self.num(n, t.first(), "entity dimension")?;
            let parametric: u8 = self.num(n, t.get(2), "parametric flag (0 or 1)")?;
            let count: usize = self.num(n, t.get(3), "number of nodes in block")?;
            // Tags first, then coordinates; Gmsh writes one per line but
            // any whitespace layout is accepted.
            let tags = self.values::<u64>(count, "node tag")?;
            let per = 3 + if parametric == 1 { dim } else { 0 };
            let coords = self.values::<f64>(count * per, "node coordinate")?;
            for (k, &(line, tag)) in tags.iter().enumerate() {
                let c = &coords[k * per..k * per + 3];
                if nodes.insert(tag, Vec3::new(c[0].1, c[1].1, c[2].1)).is_some() {
                    return Err(self.syntax(line, format!("node tag {tag} appears twice")));
                }
            }
        }
        if nodes.len() != total {
            return Err(self.syntax(n, format!("header announces {total} nodes, the blocks hold {}", nodes.len())));
        }
        self.expect_end("Nodes")
    }

    /// `count` whitespace-separated values with their line numbers.
    fn values<T: std::str::FromStr>(&mut self, count: usize, what: &str) -> Result<Vec<(usize, T)>, GmshError> {
        let mut out = Vec::with_capacity(count);
        while out.len() < count {
            let (n, t) = self.tokens(what)?;
            if t[0].starts_with('$') {
                return Err(self.syntax(n, format!("expected {what}, found \"{}\"", t[0])));
            }
            for tok in &t {
                if out.len() == count {
                    return Err(self.syntax(n, format!("too many values: expected {count} of {what}")));
                }
                out.push((n, self.num(n, Some(tok), what)?));
            }
        }
        Ok(out)
    }

    fn elements(&mut self, hexes: &mut Vec<RawHex>, others: &mut Vec<Tagged>) -> Result<(), GmshError> {
        let (n, t) = self.tokens("element header")?;
        let blocks: usize = self.num(n, t.first(), "number of element blocks")?;
        for _ in 0..blocks {
            let (hn, t) = self.tokens("element block header")?;
            let edim: u8 = self.num(hn, t.first(), "entity dimension")?;
            let etag: i64 = self.num(hn, t.get(1), "entity tag")?;
            let etype: u32 = self.num(hn, t.get(2), "element type")?;
            let count: usize = self.num(hn, t.get(3), "number of elements in block")?;
            let (name, nn, tdim) = element_info(etype);
            let file = self.file.to_string();
            if etype != 5 && (tdim == 3 || edim == 3) {
                return Err(GmshError::NonHexVolume {
                    file,
                    line: hn,
                    element_type: etype,
                    name,
                });
            }
            if !matches!(etype, 1 | 3 | 5 | 15) {
                return Err(GmshError::UnsupportedElement {
                    file,
                    line: hn,
                    element_type: etype,
                    name,
                });
            }
            let nn = nn.expect("supported types have a node count");
            for _ in 0..count {
                let (n, t) = self.tokens("an element")?;
                if t.len() != nn + 1 {
                    return Err(self.syntax(n, format!("a {name} needs a tag and {nn} node tags, found {} values", t.len())));
                }
                let tag: u64 = self.num(n, t.first(), "element tag")?;
                let mut v = Vec::with_capacity(nn);
                for k in 0..nn {
                    v.push(self.num::<u64>(n, t.get(k + 1), "node tag")?);
                }
                if etype == 5 {
                    let mut a = [0u64; 8];
                    a.copy_from_slice(&v);
                    hexes.push((n, tag, (edim, etag), a));
                } else {
                    others.push(Tagged {
                        line: n,
                        tag,
                        entity: (edim, etag),
                        nodes: v,
                    });
                }
            }
        }
        self.expect_end("Elements")
    }

    fn build(
        &self,
        names: BTreeMap<(u8, i64), String>,
        entity_groups: HashMap<(u8, i64), Vec<i64>>,
        all_nodes: BTreeMap<u64, Vec3>,
        hexes: Vec<RawHex>,
        others: Vec<Tagged>,
    ) -> Result<HexMesh, GmshError> {
        let file = self.file.to_string();
        for &(line, element, _, conn) in &hexes {
            if let Some(&node) = conn.iter().find(|t| !all_nodes.contains_key(t)) {
                return Err(GmshError::UnknownNode { file, line, element, node });
            }
        }
        // Keep nodes used by hexahedra, numbered by ascending tag.
        let mut used: Vec<u64> = hexes.iter().flat_map(|h| h.3).collect();
        used.sort_unstable();
        used.dedup();
        let index: HashMap<u64, usize> = used.iter().enumerate().map(|(i, &t)| (t, i)).collect();
        let nodes: Vec<Vec3> = used.iter().map(|t| all_nodes[t]).collect();
        let mut elements = Vec::with_capacity(hexes.len());
        let grad = hex8::shape_gradients([0.0; 3]);
        for &(line, tag, _, conn) in &hexes {
            let mut c = conn.map(|t| index[&t]);
            let det = hex8::jacobian(&c.map(|i| nodes[i]), &grad).determinant();
            if det.is_nan() || det == 0.0 {
                return Err(GmshError::Degenerate {
                    file,
                    line,
                    element: tag,
                    jacobian: det,
                });
            }
            if det < 0.0 {
                c = [c[0], c[3], c[2], c[1], c[4], c[7], c[6], c[5]];
            }
            elements.push(c);
        }
        let mut mesh = HexMesh::new(nodes, elements).expect("indices come from the node map");

        // Physical groups of the lower-dimensional elements.
        let group_name = |dim: u8, tag: i64| names.get(&(dim, tag)).cloned().unwrap_or_else(|| format!("physical_{dim}_{tag}"));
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
                                line: o.line,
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
                            line: o.line,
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
            if let Some(phys) = entity_groups.get(&h.2) {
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
        // A hexahedron with seven nodes.
        let e = err(&TWO_CUBES.replace("6 20 40 60 50 80 90 120 110", "6 20 40 60 50 80 90 120"));
        assert!(e.starts_with("bad.msh:58:") && e.contains("8 node tags"), "{e}");
        // Truncated file.
        let e = err(&TWO_CUBES[..TWO_CUBES.find("$Elements").unwrap()]);
        assert!(e.contains("missing section $Elements"), "{e}");
        // Unknown node.
        let e = err(&TWO_CUBES.replace("6 20 40 60 50", "6 20 41 60 50"));
        assert!(e.contains("bad.msh:58:") && e.contains("node tag 41"), "{e}");
        // Old format.
        let e = err(&TWO_CUBES.replace("4.1 0 8", "2.2 0 8"));
        assert!(e.starts_with("bad.msh:2:") && e.contains("4.1"), "{e}");
    }

    #[test]
    fn tetrahedra_are_rejected() {
        let text = TWO_CUBES.replace(
            "3 1 5 2\n5 10 20 50 30 70 80 110 100\n6 20 40 60 50 80 90 120 110",
            "3 1 4 2\n5 10 20 50 30\n6 20 40 60 50",
        );
        let e = err(&text);
        assert!(
            e.contains("bad.msh:56:") && e.contains("tetrahedron") && e.contains("type 5"),
            "{e}"
        );
    }

    #[test]
    fn missing_file_is_reported() {
        let e = read_msh("no-such-dir/missing.msh").unwrap_err().to_string();
        assert!(e.contains("missing.msh"), "{e}");
    }

    #[test]
    fn reads_a_file_written_by_meshio() {
        use crate::vtk::{run_meshio, scratch_dir, write_vtu, VtuFrame};
        let tmp = scratch_dir("gmsh-meshio");
        let dir = tmp.path();
        let m = crate::generators::cube_sphere(5e-9, 3, 2);
        let vtu = dir.join("ball.vtu");
        let msh = dir.join("ball.msh");
        write_vtu(&vtu, &VtuFrame::hexahedra(&m.nodes, &m.elements)).unwrap();
        let script = format!(
            "import meshio\nm = meshio.read({:?})\nmeshio.write({:?}, m, file_format='gmsh', binary=False)\n",
            vtu.display().to_string(),
            msh.display().to_string()
        );
        if run_meshio(&script).is_none() {
            return;
        }
        let back = read_msh(&msh).unwrap();
        assert_eq!((back.n_nodes(), back.n_elements()), (m.n_nodes(), m.n_elements()));
        assert_eq!(back.elements, m.elements);
        for (a, b) in back.nodes.iter().zip(&m.nodes) {
            assert!((a - b).norm() < 1e-15 * 5e-9 * 10.0);
        }
    }
}
