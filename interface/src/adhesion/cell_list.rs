//! A uniform grid over the partner faces' bounding-sphere centres, so a target
//! point only visits faces that can lie within the cutoff: the cost per target
//! depends on the cutoff and the mesh density, not on the size of the partner.

use fem::Vec3 as V3;

/// Uniform-grid neighbour index over points (the faces' bounding-sphere
/// centres), in compressed-row form: the points of cell `c` are
/// `ids[start[c]..start[c + 1]]`, in ascending index order.
#[derive(Clone, Debug)]
pub(crate) struct CellGrid {
    origin: V3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    ids: Vec<u32>,
}

impl CellGrid {
    /// Grid of cell size at least `cell` over `points`; the cell grows if the
    /// grid would exceed a few cells per point (a sparse, spread-out partner).
    pub(crate) fn new(points: &[V3], cell: f64) -> Self {
        let mut lo = V3::repeat(f64::INFINITY);
        let mut hi = V3::repeat(f64::NEG_INFINITY);
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = V3::zeros();
            hi = V3::zeros();
        }
        let max_cells = (4 * points.len()).max(64) as f64;
        let mut cell = cell;
        let dims_for = |cell: f64| {
            let mut d = [1usize; 3];
            for k in 0..3 {
                d[k] = ((hi[k] - lo[k]) / cell).floor() as usize + 1;
            }
            d
        };
        let mut dims = dims_for(cell);
        while (dims[0] as f64) * (dims[1] as f64) * (dims[2] as f64) > max_cells {
            cell *= 1.5;
            dims = dims_for(cell);
        }
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut grid = CellGrid {
            origin: lo,
            cell,
            dims,
            start: vec![0; n_cells + 1],
            ids: vec![0; points.len()],
        };
        // Counting sort by cell: ids within a cell stay in ascending order.
        let cells: Vec<usize> = points.iter().map(|p| grid.cell_of(*p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..n_cells {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.ids[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid
    }

    fn coord(&self, x: f64, k: usize) -> isize {
        ((x - self.origin[k]) / self.cell).floor() as isize
    }

    fn cell_of(&self, p: V3) -> usize {
        let mut idx = [0usize; 3];
        for k in 0..3 {
            idx[k] = self.coord(p[k], k).clamp(0, self.dims[k] as isize - 1) as usize;
        }
        (idx[2] * self.dims[1] + idx[1]) * self.dims[0] + idx[0]
    }

    /// Appends to `out` the ids of every point in the cells that overlap the
    /// axis-aligned cube of half-width `radius` about `x` (a superset of the
    /// points within `radius`), sorted ascending.
    pub(crate) fn candidates(&self, x: V3, radius: f64, out: &mut Vec<u32>) {
        self.candidates_unsorted(x, radius, out);
        out.sort_unstable();
    }

    /// [`Self::candidates`] in cell order (for queries whose result does not
    /// depend on the order in which they visit the points).
    pub(crate) fn candidates_unsorted(&self, x: V3, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            let a = self.coord(x[k] - radius, k);
            let b = self.coord(x[k] + radius, k);
            if b < 0 || a >= self.dims[k] as isize || x[k].is_nan() {
                return;
            }
            lo[k] = a.max(0) as usize;
            hi[k] = b.min(self.dims[k] as isize - 1) as usize;
        }
        for iz in lo[2]..=hi[2] {
            for iy in lo[1]..=hi[1] {
                let row = (iz * self.dims[1] + iy) * self.dims[0];
                let (a, b) = (self.start[row + lo[0]] as usize, self.start[row + hi[0] + 1] as usize);
                out.extend_from_slice(&self.ids[a..b]);
            }
        }
    }
}
