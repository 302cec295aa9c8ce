//! The error type of offscreen rendering.

use std::path::PathBuf;

/// Why an image could not be produced or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The requested image size cannot be allocated (each side must be in
    /// `1..=`[`MAX_SIDE`](super::MAX_SIDE)).
    #[error("cannot draw a {width}x{height} image: each side must be between 1 and {max} pixels", max = super::MAX_SIDE)]
    Size {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// The PNG encoder failed.
    #[error("encoding PNG: {0}")]
    Encode(String),
    /// Writing the PNG file failed.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file that could not be written.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
}
