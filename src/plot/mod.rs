//! Figures (SVG always, PNG on request). Plotting code draws data; it computes nothing.
