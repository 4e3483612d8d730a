//! Output of a standalone run: VTK frames with a `.pvd` collection
//! ([`fem::vtk::VtkSeries`]), a CSV time series ([`run_output::CsvSeries`],
//! flushed per row) and `summary.json`. Every file is complete after each
//! write, so a run stopped by a guard leaves readable output behind.

use crate::diagnostics::Diagnostics;
use crate::error::LiquidError;
use crate::solver::LiquidSolver;
use fem::vtk::{Field, VtkSeries, VtuFrame};

/// Column names of the CSV time series, units in the names.
pub const CSV_COLUMNS: [&str; 16] = [
    "t_s",
    "step",
    "semi_axis_1_m",
    "semi_axis_2_m",
    "semi_axis_3_m",
    "axial_deformation_m",
    "center_pressure_pa",
    "mean_pressure_pa",
    "kinetic_energy_j",
    "stored_energy_j",
    "surface_energy_j",
    "total_energy_j",
    "volume_m3",
    "surface_area_m2",
    "equivalent_radius_m",
    "centroid_z_m",
];

/// One CSV row of [`CSV_COLUMNS`]; `axial_deformation_m` comes from the
/// caller (it needs the perturbation axis).
pub fn csv_row(d: &Diagnostics, axial_deformation_m: f64) -> [f64; 16] {
    [
        d.time_s,
        d.step as f64,
        d.semi_axes_m[0],
        d.semi_axes_m[1],
        d.semi_axes_m[2],
        axial_deformation_m,
        d.center_pressure_pa,
        d.mean_pressure_pa,
        d.kinetic_energy_j,
        d.stored_energy_j,
        d.surface_energy_j,
        d.total_energy_j(),
        d.volume_m3,
        d.surface_area_m2,
        d.equivalent_radius_m(),
        d.centroid_m.z,
    ]
}

/// Writes the solver's current state as the next frame of `series`. Point
/// data: `velocity_m_per_s` (at the frame's time), `surface_force_n`; cell
/// data: `pressure_pa`, `J`. Without the guards, so the state a guard
/// stopped at can be written too.
pub fn write_frame(series: &mut VtkSeries, solver: &mut LiquidSolver) -> Result<(), LiquidError> {
    let t = solver.time_s();
    let e = solver.evaluate_unchecked();
    let velocity = e.velocities_at_time();
    let pressure = e.element_pressures();
    let j = e.element_j();
    let points = [
        Field::vector("velocity_m_per_s", &velocity),
        Field::vector("surface_force_n", e.surface_forces()),
    ];
    let cells = [Field::scalar("pressure_pa", &pressure), Field::scalar("J", &j)];
    let frame = VtuFrame::hexahedra(e.positions(), &e.mesh().elements)
        .point_data(&points)
        .cell_data(&cells)
        .time(t);
    series.push(t, &frame)?;
    Ok(())
}
