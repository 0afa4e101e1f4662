//! What plots are made of, independent of whether this build can draw them.

/// One curve: a label and (z*, n*, T*) samples.
#[cfg_attr(not(feature = "plot"), allow(dead_code))]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// (z*, n*, T*).
    pub points: Vec<(f64, f64, f64)>,
}
