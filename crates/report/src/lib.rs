//! Output files of blockfrac runs.
//!
//! This crate writes files; it knows nothing of the simulator's types. Callers hand it plain
//! arrays (points, cells, named fields).
//!
//! - [`write_vtu`]: a VTK XML UnstructuredGrid (`.vtu`) of tetrahedra or triangles with point
//!   and cell fields, for ParaView (and meshio, VisIt, PyVista).
//! - [`write_pvd`]: a ParaView collection (`.pvd`) that makes a time series of `.vtu` files.
//! - [`line_chart`], [`stacked_charts`]: PNG line charts (pressure and rate against time,
//!   XLOT picks as labelled markers), with an embedded font: no system fonts needed.
//! - [`record_plot`], [`sqrt_time_plot`], [`g_function_plot`]: the diagnostic plots of a
//!   leak-off test (the record with its cycles and picks; the decline against
//!   `sqrt(t - t_si)` and against the G-function, with closure), from plain data in SI units
//!   shown in a chosen [`DisplayUnit`].
//! - [`tornado_chart`]: a PNG tornado chart (an output's swing with each parameter).
//!
//! The legend and the labels of a chart never cover its data or its picks: see
//! [`place_legend`] and [`place_labels`].
//!
//! Every file is written atomically: to a temporary file in the same folder, then renamed,
//! so an interrupted run never leaves a half-written file that looks complete.
#![warn(missing_docs)]

mod atomic;
mod plot;
mod pvd;
mod vtu;

pub use atomic::write_atomically;
pub use plot::{
    fracture_plot, g_function_plot, label_candidates, line_chart, place_labels, place_legend,
    record_plot, sqrt_time_plot, stacked_charts, tornado_chart, Axes, Closure, Corner, DisplayUnit,
    FractureMap, FracturePatch, GFunctionPlot, LegendPlace, LineKind, Marker, Occupancy, PlotPick,
    PxRect, RecordPlot, Series, SeriesStyle, SqrtTimePlot, StraightLine, TornadoBar, YAxis,
    CLEARANCE, HEIGHT, INSET, MAX_HEADROOM, NEIGHBOURHOOD, PANEL_HEIGHT, WIDTH,
};
pub use pvd::write_pvd;
pub use vtu::{write_vtu, Cells, Field, FieldValues};

/// Errors of writing output files; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The data handed to a writer is inconsistent (e.g. a field of the wrong length).
    #[error("{path}: {reason}")]
    Invalid {
        /// The file that was to be written.
        path: String,
        /// What is wrong, naming the field or cell.
        reason: String,
    },
    /// The plotting library or the PNG encoder failed to draw or encode a chart.
    #[error("{path}: plot: {message}")]
    Plot {
        /// The file that was to be written.
        path: String,
        /// The library's message.
        message: String,
    },
    /// The VTK library failed to encode the data.
    #[error("{path}: VTK writer: {message}")]
    Vtk {
        /// The file that was to be written.
        path: String,
        /// The library's message.
        message: String,
    },
}
