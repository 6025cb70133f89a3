//! # recontour-photo
//!
//! Site photographs: what the store records about a photo (format, size, EXIF) and the checks
//! that refuse what must not be imported ([`probe`], [`decode`]); the homography between a plane
//! and a photo from clicked points ([`homography`]); the true-scale top view and the overlay of a
//! run's contours on it and on the original photo ([`overlay`]); and the measured against the
//! reconstructed crush profile ([`crush`]).
//!
//! Decoding is the `image` crate's, EXIF the `kamadak-exif` crate's, warping and drawing
//! imageproc's. Nothing here touches the disk or the case store: callers pass bytes and get
//! images and records back.

pub mod crush;
pub mod decode;
pub mod homography;
pub mod overlay;
pub mod png;
pub mod probe;
pub mod synthetic;

pub use decode::{Photo, decode, thumbnail_png};
pub use probe::{Limits, PhotoError, PhotoInfo, probe};
