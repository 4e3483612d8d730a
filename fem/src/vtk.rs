//! VTK output for ParaView: XML UnstructuredGrid `.vtu` frames and a `.pvd`
//! collection that indexes them by time.
//!
//! Frames are ASCII (`format="ascii"`), Float64 for every real value, with
//! numbers written in shortest round-trip exponent form (`5e-9`), so a
//! reader gets back the exact f64 bits. Non-finite values are written as
//! `NaN`/`inf`. Point data and cell data are scalars or 3-vectors.
//!
//! Every file is written to a temporary sibling and renamed into place, so
//! a run that crashes mid-write leaves the previous complete file. Writing
//! goes straight from the caller's slices through one buffered writer: no
//! per-frame copies of the data.
//!
//! ```no_run
//! use fem::vtk::{write_vtu, Field, PvdWriter, VtuFrame};
//! let mesh = fem::generators::box_mesh(1.0, 1.0, 1.0, 2, 2, 2);
//! let p = vec![0.0; mesh.n_nodes()];
//! let mut pvd = PvdWriter::create("out/liquid.pvd")?;
//! let fields = [Field::scalar("pressure_Pa", &p)];
//! let name = fem::vtk::frame_file_name("liquid", 0);
//! write_vtu(pvd.dir().join(&name), &VtuFrame::hexahedra(&mesh.nodes, &mesh.elements).point_data(&fields).time(0.0))?;
//! pvd.push(0.0, &name)?;
//! # Ok::<(), fem::vtk::VtkError>(())
//! ```

use crate::surface::SurfaceMesh;
use crate::Vec3;
use std::fmt::Display;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// VTK cell type of the trilinear hexahedron.
pub const VTK_HEXAHEDRON: u8 = 12;
/// VTK cell type of the bilinear quadrilateral.
pub const VTK_QUAD: u8 = 9;

/// Errors from writing VTK files.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// An I/O error on a file.
    #[error("cannot write VTK file {file}: {error}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        error: std::io::Error,
    },
    /// A field's length does not match the number of points or cells.
    #[error("{location} field \"{name}\" has {len} values, expected {expected} (one per {per})")]
    FieldLength {
        /// "point" or "cell".
        location: &'static str,
        /// Field name.
        name: String,
        /// Its length.
        len: usize,
        /// Points or cells in the frame.
        expected: usize,
        /// "point" or "cell".
        per: &'static str,
    },
    /// A cell refers to a point that does not exist.
    #[error("cell {cell} refers to point {point}, but the frame has {n_points} points")]
    PointOutOfRange {
        /// Cell index.
        cell: usize,
        /// Offending point index.
        point: usize,
        /// Number of points.
        n_points: usize,
    },
    /// A field name that is empty or not valid in XML.
    #[error("invalid VTK field name {name:?}: use a non-empty name without quotes, '<', '>', '&' or control characters")]
    BadName {
        /// The name.
        name: String,
    },
}

/// The cells of a frame, as indices into its points.
#[derive(Clone, Copy, Debug)]
pub enum Cells<'a> {
    /// Trilinear hexahedra (VTK type 12, node order of [`crate::hex8`]).
    Hexahedra(&'a [[usize; 8]]),
    /// Bilinear quadrilaterals (VTK type 9).
    Quads(&'a [[usize; 4]]),
}

impl Cells<'_> {
    fn len(&self) -> usize {
        match self {
            Cells::Hexahedra(c) => c.len(),
            Cells::Quads(c) => c.len(),
        }
    }

    fn nodes_per_cell(&self) -> usize {
        match self {
            Cells::Hexahedra(_) => 8,
            Cells::Quads(_) => 4,
        }
    }

    fn vtk_type(&self) -> u8 {
        match self {
            Cells::Hexahedra(_) => VTK_HEXAHEDRON,
            Cells::Quads(_) => VTK_QUAD,
        }
    }

    fn cell(&self, i: usize) -> &[usize] {
        match self {
            Cells::Hexahedra(c) => &c[i],
            Cells::Quads(c) => &c[i],
        }
    }
}

/// Values of a field: one scalar or one 3-vector per point or cell.
#[derive(Clone, Copy, Debug)]
pub enum FieldValues<'a> {
    /// One value per entry.
    Scalar(&'a [f64]),
    /// One 3-vector per entry.
    Vector(&'a [Vec3]),
}

/// A named field of point or cell data (name it with its unit, e.g.
/// `"pressure_Pa"`).
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    /// Field name as ParaView shows it.
    pub name: &'a str,
    /// The values.
    pub values: FieldValues<'a>,
}

impl<'a> Field<'a> {
    /// A scalar field.
    pub fn scalar(name: &'a str, values: &'a [f64]) -> Self {
        Self {
            name,
            values: FieldValues::Scalar(values),
        }
    }

    /// A 3-vector field.
    pub fn vector(name: &'a str, values: &'a [Vec3]) -> Self {
        Self {
            name,
            values: FieldValues::Vector(values),
        }
    }

    fn len(&self) -> usize {
        match self.values {
            FieldValues::Scalar(v) => v.len(),
            FieldValues::Vector(v) => v.len(),
        }
    }
}

/// One frame: points, cells, point and cell data and an optional time.
#[derive(Clone, Copy, Debug)]
pub struct VtuFrame<'a> {
    /// Point coordinates (the current configuration for a Lagrangian mesh).
    pub points: &'a [Vec3],
    /// The cells.
    pub cells: Cells<'a>,
    /// Point data, one entry per point.
    pub point_data: &'a [Field<'a>],
    /// Cell data, one entry per cell.
    pub cell_data: &'a [Field<'a>],
    /// Simulated time in seconds, stored as the `TimeValue` field data.
    pub time_s: Option<f64>,
}

impl<'a> VtuFrame<'a> {
    /// A frame of hexahedra with no data.
    pub fn hexahedra(points: &'a [Vec3], cells: &'a [[usize; 8]]) -> Self {
        Self {
            points,
            cells: Cells::Hexahedra(cells),
            point_data: &[],
            cell_data: &[],
            time_s: None,
        }
    }

    /// A frame of quadrilaterals (a surface) with no data.
    pub fn quads(points: &'a [Vec3], cells: &'a [[usize; 4]]) -> Self {
        Self {
            points,
            cells: Cells::Quads(cells),
            point_data: &[],
            cell_data: &[],
            time_s: None,
        }
    }

    /// A frame of a compact surface with surface-node positions `points`
    /// (one per [`SurfaceMesh::nodes`] entry, e.g. from
    /// [`SurfaceMesh::gather`]).
    pub fn surface(points: &'a [Vec3], surface: &'a SurfaceMesh) -> Self {
        Self::quads(points, &surface.faces)
    }

    /// With point data.
    pub fn point_data(mut self, fields: &'a [Field<'a>]) -> Self {
        self.point_data = fields;
        self
    }

    /// With cell data.
    pub fn cell_data(mut self, fields: &'a [Field<'a>]) -> Self {
        self.cell_data = fields;
        self
    }

    /// With the simulated time in seconds.
    pub fn time(mut self, time_s: f64) -> Self {
        self.time_s = Some(time_s);
        self
    }

    /// Checks field lengths, names and cell indices.
    pub fn validate(&self) -> Result<(), VtkError> {
        let np = self.points.len();
        for c in 0..self.cells.len() {
            if let Some(&p) = self.cells.cell(c).iter().find(|&&p| p >= np) {
                return Err(VtkError::PointOutOfRange {
                    cell: c,
                    point: p,
                    n_points: np,
                });
            }
        }
        for (location, fields, expected) in [("point", self.point_data, np), ("cell", self.cell_data, self.cells.len())] {
            for f in fields {
                check_name(f.name)?;
                if f.len() != expected {
                    return Err(VtkError::FieldLength {
                        location,
                        name: f.name.to_string(),
                        len: f.len(),
                        expected,
                        per: location,
                    });
                }
            }
        }
        Ok(())
    }
}

fn check_name(name: &str) -> Result<(), VtkError> {
    if name.is_empty() || name.chars().any(|c| matches!(c, '"' | '<' | '>' | '&') || c.is_control()) {
        return Err(VtkError::BadName { name: name.to_string() });
    }
    Ok(())
}

/// Numbers in shortest round-trip exponent form.
struct Num(f64);

impl Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:e}", self.0)
    }
}

/// Writes `frame` as a `.vtu` file at `path` (via a temporary sibling and a
/// rename).
pub fn write_vtu(path: impl AsRef<Path>, frame: &VtuFrame<'_>) -> Result<(), VtkError> {
    frame.validate()?;
    write_atomically(path.as_ref(), |w| write_vtu_unchecked(w, frame))
}

/// Writes `frame` as `.vtu` XML to any writer (wrap files in a
/// `BufWriter`).
pub fn write_vtu_to(w: &mut impl Write, frame: &VtuFrame<'_>) -> Result<(), VtkError> {
    frame.validate()?;
    write_vtu_unchecked(w, frame).map_err(|error| VtkError::Io {
        file: "<writer>".into(),
        error,
    })
}

fn write_field(w: &mut impl Write, f: &Field<'_>, indent: &str) -> std::io::Result<()> {
    match f.values {
        FieldValues::Scalar(v) => {
            writeln!(w, "{indent}<DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">", f.name)?;
            for chunk in v.chunks(6) {
                write!(w, "{indent}  ")?;
                for (i, x) in chunk.iter().enumerate() {
                    if i > 0 {
                        w.write_all(b" ")?;
                    }
                    write!(w, "{}", Num(*x))?;
                }
                w.write_all(b"\n")?;
            }
        }
        FieldValues::Vector(v) => {
            writeln!(
                w,
                "{indent}<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">",
                f.name
            )?;
            for x in v {
                writeln!(w, "{indent}  {} {} {}", Num(x.x), Num(x.y), Num(x.z))?;
            }
        }
    }
    writeln!(w, "{indent}</DataArray>")
}

fn write_vtu_unchecked(w: &mut impl Write, frame: &VtuFrame<'_>) -> std::io::Result<()> {
    let nc = frame.cells.len();
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    if let Some(t) = frame.time_s {
        writeln!(w, "    <FieldData>")?;
        writeln!(
            w,
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
        )?;
        writeln!(w, "        {}", Num(t))?;
        writeln!(w, "      </DataArray>")?;
        writeln!(w, "    </FieldData>")?;
    }
    writeln!(w, "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{nc}\">", frame.points.len())?;
    for (tag, fields) in [("PointData", frame.point_data), ("CellData", frame.cell_data)] {
        if fields.is_empty() {
            continue;
        }
        writeln!(w, "      <{tag}>")?;
        for f in fields {
            write_field(w, f, "        ")?;
        }
        writeln!(w, "      </{tag}>")?;
    }
    writeln!(w, "      <Points>")?;
    writeln!(
        w,
        "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for p in frame.points {
        writeln!(w, "          {} {} {}", Num(p.x), Num(p.y), Num(p.z))?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    writeln!(w, "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">")?;
    for c in 0..nc {
        w.write_all(b"          ")?;
        for (i, p) in frame.cells.cell(c).iter().enumerate() {
            if i > 0 {
                w.write_all(b" ")?;
            }
            write!(w, "{p}")?;
        }
        w.write_all(b"\n")?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">")?;
    let k = frame.cells.nodes_per_cell();
    for start in (0..nc).step_by(12) {
        w.write_all(b"          ")?;
        for c in start..(start + 12).min(nc) {
            if c > start {
                w.write_all(b" ")?;
            }
            write!(w, "{}", (c + 1) * k)?;
        }
        w.write_all(b"\n")?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">")?;
    let t = frame.cells.vtk_type();
    for start in (0..nc).step_by(24) {
        w.write_all(b"          ")?;
        for c in start..(start + 24).min(nc) {
            if c > start {
                w.write_all(b" ")?;
            }
            write!(w, "{t}")?;
        }
        w.write_all(b"\n")?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Cells>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// Writes through a buffered temporary file next to `path`, then renames it
/// over `path`.
fn write_atomically(path: &Path, body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>) -> Result<(), VtkError> {
    let io = |error| VtkError::Io {
        file: path.display().to_string(),
        error,
    };
    let mut tmp_name = path.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    let file = File::create(&tmp).map_err(io)?;
    let mut w = BufWriter::with_capacity(1 << 16, file);
    body(&mut w).map_err(io)?;
    w.into_inner().map_err(|e| io(e.into_error()))?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// The conventional frame file name `<stem>_<index, 6 digits>.vtu`.
pub fn frame_file_name(stem: &str, index: usize) -> String {
    format!("{stem}_{index:06}.vtu")
}

/// A series of `.vtu` frames `DIR/<stem>_NNNNNN.vtu` listed in the
/// collection `DIR/<stem>.pvd`, which is rewritten after every frame (see
/// [`PvdWriter`]): the one way every run writes its ParaView output.
#[derive(Clone, Debug)]
pub struct VtkSeries {
    pvd: PvdWriter,
    stem: String,
}

impl VtkSeries {
    /// An empty series (the collection is written at once).
    pub fn create(dir: impl AsRef<Path>, stem: &str) -> Result<Self, VtkError> {
        Ok(Self {
            pvd: PvdWriter::create(dir.as_ref().join(format!("{stem}.pvd")))?,
            stem: stem.to_string(),
        })
    }

    /// Writes `frame` as the next file of the series and lists it at `time_s`.
    pub fn push(&mut self, time_s: f64, frame: &VtuFrame<'_>) -> Result<(), VtkError> {
        let name = frame_file_name(&self.stem, self.len());
        write_vtu(self.pvd.dir().join(&name), frame)?;
        self.pvd.push(time_s, &name)
    }

    /// Number of frames written.
    pub fn len(&self) -> usize {
        self.pvd.entries().len()
    }

    /// True before the first frame.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `.pvd` collection.
    pub fn pvd_path(&self) -> &Path {
        self.pvd.path()
    }
}

/// One entry of a `.pvd` collection.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Simulated time in seconds.
    pub time_s: f64,
    /// Part number (0 for a single part; e.g. 0 = volume, 1 = surface).
    pub part: u32,
    /// Frame file, relative to the `.pvd` file's directory, '/'-separated.
    pub file: String,
}

/// A ParaView `.pvd` collection that is rewritten (atomically) after every
/// entry, so a crashed run leaves a readable collection of every frame
/// completed so far.
#[derive(Clone, Debug)]
pub struct PvdWriter {
    path: PathBuf,
    dir: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdWriter {
    /// Starts an empty collection at `path` (written immediately; the parent
    /// directory is created if missing).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, VtkError> {
        let path = path.as_ref().to_path_buf();
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(&dir).map_err(|error| VtkError::Io {
                file: dir.display().to_string(),
                error,
            })?;
        }
        let w = Self {
            path,
            dir,
            entries: Vec::new(),
        };
        w.rewrite()?;
        Ok(w)
    }

    /// The `.pvd` file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The directory frame files are relative to (the `.pvd`'s directory).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Entries so far, in the order pushed.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// Appends a frame of part 0 at `time_s` (seconds) and rewrites the
    /// collection. `file` is relative to [`PvdWriter::dir`], or a path
    /// inside it.
    pub fn push(&mut self, time_s: f64, file: impl AsRef<Path>) -> Result<(), VtkError> {
        self.push_part(time_s, 0, file)
    }

    /// Appends a frame of `part` at `time_s` (seconds) and rewrites the
    /// collection.
    pub fn push_part(&mut self, time_s: f64, part: u32, file: impl AsRef<Path>) -> Result<(), VtkError> {
        let file = file.as_ref();
        let rel = if self.dir.as_os_str().is_empty() {
            file
        } else {
            file.strip_prefix(&self.dir).unwrap_or(file)
        };
        let file = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/");
        check_name(&file)?;
        self.entries.push(PvdEntry { time_s, part, file });
        self.rewrite()
    }

    fn rewrite(&self) -> Result<(), VtkError> {
        write_atomically(&self.path, |w| {
            writeln!(w, "<?xml version=\"1.0\"?>")?;
            writeln!(w, "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">")?;
            writeln!(w, "  <Collection>")?;
            for e in &self.entries {
                writeln!(
                    w,
                    "    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>",
                    Num(e.time_s),
                    e.part,
                    e.file
                )?;
            }
            writeln!(w, "  </Collection>")?;
            writeln!(w, "</VTKFile>")
        })
    }
}

/// Test helper: runs a Python script that needs `meshio`. Returns its stdout,
/// or `None` when meshio is not installed (reported as skipped; a failure
/// under `CI=true`). A failed read fails the test.
#[cfg(test)]
pub(crate) fn run_meshio(script: &str) -> Option<String> {
    test_support::python_check("independent VTK read (meshio)", &["meshio"], &["-c", script])
}

/// Test helper: a fresh scratch directory, removed when the guard drops.
#[cfg(test)]
pub(crate) fn scratch_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("fem-test-{tag}-"))
        .tempdir()
        .expect("create scratch dir")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators;

    /// Minimal XML check: balanced tags, returns (tag name, attributes text)
    /// for every start tag in order.
    fn xml_tags(s: &str) -> Vec<(String, String)> {
        let mut stack: Vec<String> = Vec::new();
        let mut out = Vec::new();
        let mut rest = s;
        while let Some(i) = rest.find('<') {
            let j = rest[i..].find('>').expect("unterminated tag") + i;
            let tag = &rest[i + 1..j];
            rest = &rest[j + 1..];
            if tag.starts_with('?') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
                continue;
            }
            let self_closing = tag.ends_with('/');
            let tag = tag.trim_end_matches('/');
            let (name, attrs) = tag.split_once(' ').unwrap_or((tag, ""));
            out.push((name.to_string(), attrs.to_string()));
            if !self_closing {
                stack.push(name.to_string());
            }
        }
        assert!(stack.is_empty(), "unclosed {stack:?}");
        out
    }

    fn attr<'a>(attrs: &'a str, key: &str) -> &'a str {
        let k = format!("{key}=\"");
        let i = attrs.find(&k).unwrap_or_else(|| panic!("no {key} in {attrs}")) + k.len();
        &attrs[i..i + attrs[i..].find('"').unwrap()]
    }

    /// The text between `<DataArray ... Name="name" ...>` and its end tag.
    fn array<'a>(s: &'a str, name: &str) -> Vec<&'a str> {
        let i = s.find(&format!("Name=\"{name}\"")).unwrap();
        let start = s[i..].find('>').unwrap() + i + 1;
        let end = s[start..].find("</DataArray>").unwrap() + start;
        s[start..end].split_whitespace().collect()
    }

    #[test]
    fn vtu_structure_round_trip() {
        let m = generators::box_mesh(1.0, 2.0, 3.0, 2, 1, 1);
        let p: Vec<f64> = (0..m.n_nodes()).map(|i| i as f64 * 1.25e-7 - 3.0).collect();
        let v: Vec<Vec3> = m.nodes.iter().map(|x| x * 0.1).collect();
        let j = vec![1.0, 0.5];
        let pf = [Field::scalar("pressure_Pa", &p), Field::vector("velocity_m_s", &v)];
        let cf = [Field::scalar("J", &j)];
        let frame = VtuFrame::hexahedra(&m.nodes, &m.elements)
            .point_data(&pf)
            .cell_data(&cf)
            .time(1.5e-12);
        let mut buf = Vec::new();
        write_vtu_to(&mut buf, &frame).unwrap();
        let s = String::from_utf8(buf).unwrap();
        let tags = xml_tags(&s);
        let piece = tags.iter().find(|t| t.0 == "Piece").unwrap();
        assert_eq!(attr(&piece.1, "NumberOfPoints"), "12");
        assert_eq!(attr(&piece.1, "NumberOfCells"), "2");
        let back: Vec<f64> = array(&s, "pressure_Pa").iter().map(|t| t.parse().unwrap()).collect();
        assert_eq!(back, p, "exact round trip of f64 values");
        assert_eq!(array(&s, "velocity_m_s").len(), 36);
        assert_eq!(array(&s, "connectivity").len(), 16);
        assert_eq!(array(&s, "offsets"), vec!["8", "16"]);
        assert_eq!(array(&s, "types"), vec!["12", "12"]);
        assert_eq!(array(&s, "TimeValue"), vec!["1.5e-12"]);
        let pts: Vec<f64> = array(&s, "Points").iter().map(|t| t.parse().unwrap()).collect();
        assert_eq!(pts[3..6], [0.5, 0.0, 0.0]);
    }

    #[test]
    fn bad_frames_are_rejected() {
        let m = generators::box_mesh(1.0, 1.0, 1.0, 1, 1, 1);
        let short = vec![0.0; 3];
        let f = [Field::scalar("p", &short)];
        let e = VtuFrame::hexahedra(&m.nodes, &m.elements).point_data(&f).validate().unwrap_err();
        assert!(e.to_string().contains("\"p\" has 3 values, expected 8"), "{e}");
        let bad = [[0, 1, 2, 9]];
        let e = VtuFrame::quads(&m.nodes, &bad).validate().unwrap_err();
        assert!(e.to_string().contains("point 9"), "{e}");
        let ok = vec![0.0; 8];
        let f = [Field::scalar("a<b", &ok)];
        assert!(VtuFrame::hexahedra(&m.nodes, &m.elements).point_data(&f).validate().is_err());
    }

    #[test]
    fn pvd_is_rewritten_after_each_frame() {
        let tmp = scratch_dir("pvd");
        let dir = tmp.path();
        let mut pvd = PvdWriter::create(dir.join("run.pvd")).unwrap();
        let empty = std::fs::read_to_string(pvd.path()).unwrap();
        assert_eq!(xml_tags(&empty).iter().filter(|t| t.0 == "DataSet").count(), 0);
        pvd.push(0.0, "a_000000.vtu").unwrap();
        pvd.push_part(2e-12, 1, dir.join("sub").join("b.vtu")).unwrap();
        let s = std::fs::read_to_string(pvd.path()).unwrap();
        let sets: Vec<_> = xml_tags(&s).into_iter().filter(|t| t.0 == "DataSet").collect();
        assert_eq!(sets.len(), 2);
        assert_eq!(attr(&sets[1].1, "file"), "sub/b.vtu");
        assert_eq!(attr(&sets[1].1, "timestep"), "2e-12");
        assert_eq!(attr(&sets[1].1, "part"), "1");
        assert!(!dir.join("run.pvd.tmp").exists());
    }

    #[test]
    fn meshio_reads_volume_and_surface_frames() {
        let tmp = scratch_dir("meshio");
        let dir = tmp.path();
        let m = generators::cube_sphere(5e-9, 2, 1);
        let p: Vec<f64> = m.nodes.iter().map(|x| 1e5 * x.norm() / 5e-9 + 0.1).collect();
        let v: Vec<Vec3> = m.nodes.iter().map(|x| x * 1e9).collect();
        let jac: Vec<f64> = (0..m.n_elements()).map(|e| e as f64 / 3.0).collect();
        let pf = [Field::scalar("pressure_Pa", &p), Field::vector("velocity_m_s", &v)];
        let cf = [Field::scalar("J", &jac)];
        let vol = dir.join("volume.vtu");
        write_vtu(
            &vol,
            &VtuFrame::hexahedra(&m.nodes, &m.elements)
                .point_data(&pf)
                .cell_data(&cf)
                .time(3e-12),
        )
        .unwrap();
        let s = SurfaceMesh::from_faces(&m.face_sets["surface"]);
        let xs = s.gather(&m.nodes);
        let area: Vec<f64> = crate::surface::face_geometries(&m.nodes, &m.face_sets["surface"])
            .iter()
            .map(|g| g.area)
            .collect();
        let sc = [Field::scalar("area_m2", &area)];
        let surf = dir.join("surface.vtu");
        write_vtu(&surf, &VtuFrame::surface(&xs, &s).cell_data(&sc)).unwrap();
        let mut pvd = PvdWriter::create(dir.join("run.pvd")).unwrap();
        pvd.push(3e-12, "volume.vtu").unwrap();
        let script = format!(
            r#"
import meshio, json, xml.etree.ElementTree as ET
v = meshio.read({vol:?})
s = meshio.read({surf:?})
root = ET.parse({pvd:?}).getroot()
print(json.dumps({{
  "points": len(v.points), "cells": sum(len(c.data) for c in v.cells), "type": v.cells[0].type,
  "p": [float(x) for x in v.point_data["pressure_Pa"]],
  "vel3": [float(x) for x in v.point_data["velocity_m_s"][3]],
  "J": [float(x) for x in v.cell_data["J"][0]],
  "conn0": [int(x) for x in v.cells[0].data[0]],
  "spoints": len(s.points), "scells": len(s.cells[0].data), "stype": s.cells[0].type,
  "area": [float(x) for x in s.cell_data["area_m2"][0]],
  "pvd": [d.get("file") for d in root.iter("DataSet")],
}}))
"#,
            vol = vol.display().to_string(),
            surf = surf.display().to_string(),
            pvd = pvd.path().display().to_string()
        );
        let Some(out) = run_meshio(&script) else { return };
        let get = |key: &str| -> &str {
            let k = format!("\"{key}\": ");
            let i = out.find(&k).unwrap() + k.len();
            let rest = &out[i..];
            let end = if rest.starts_with('[') {
                rest.find(']').unwrap() + 1
            } else {
                rest.find([',', '}']).unwrap()
            };
            &rest[..end]
        };
        let nums = |key: &str| -> Vec<f64> {
            get(key)
                .trim_matches(['[', ']'])
                .split(',')
                .filter(|t| !t.trim().is_empty())
                .map(|t| t.trim().parse().unwrap())
                .collect()
        };
        assert_eq!(get("points"), m.n_nodes().to_string());
        assert_eq!(get("cells"), m.n_elements().to_string());
        assert_eq!(get("type"), "\"hexahedron\"");
        assert_eq!(nums("p"), p, "point data read back exactly");
        assert_eq!(nums("vel3"), vec![v[3].x, v[3].y, v[3].z]);
        assert_eq!(nums("J"), jac);
        assert_eq!(nums("conn0"), m.elements[0].map(|n| n as f64).to_vec());
        assert_eq!(get("spoints"), s.nodes.len().to_string());
        assert_eq!(get("scells"), s.faces.len().to_string());
        assert_eq!(get("stype"), "\"quad\"");
        assert_eq!(nums("area"), area);
        assert_eq!(get("pvd"), "[\"volume.vtu\"]");
    }
}
