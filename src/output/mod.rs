//! Files a user opens outside the simulator: CSV time series (probes, energies, forces) and
//! VTK particle snapshots (`.vtp` + `.pvd`) for ParaView, PNG line charts. All values are SI units.

pub mod csv;
pub mod plot;
pub mod vtk;
