//! Plots (plotters, SVG and PNG). Text is drawn with DejaVu Sans embedded in the binary
//! (`assets/DejaVuSans.ttf`, Bitstream Vera licence), so plots render on a machine
//! without system fonts.

mod bars;
pub mod compare;
mod draw;
mod files;
mod panels;
pub mod style;
pub use panels::{
    campaign_plots, difference_panels, fit_panels, overlay_polynomial_panels, polynomial_panels,
};
mod bands;
mod figures;
mod measured;
mod network;
mod plan;
pub use bands::{band_panels, measure_label, uncertainty_plots};
pub use bars::{bar_chart, Bar};
pub use draw::{
    histories, maneuver_plots, outline, panels_plot, steady_circle, track_outlines, DrawError,
    History, Panel, PlotError, Series, Style, FONT,
};
pub use measured::{measured_plots, parity_plot, validation_plots, ParityPoint};
pub use plan::plan_plots;
pub use {figures::maneuver_figures, network::network_plot};
