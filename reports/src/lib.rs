//! # reports: figures, heatmaps, radio maps and the evaluation report
#![forbid(unsafe_code)]
