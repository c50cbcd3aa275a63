//! # vservo-image
//!
//! Images for vservo: 8-bit grey images and PNG/PGM files ([`GrayImage`],
//! [`RgbImage`] for display), a renderer of planar targets seen through
//! the pinhole camera of `vservo-core` ([`render`]), a dot/blob tracker
//! ([`tracker`]), image moments of regions that feed the moment
//! features of `vservo-core` ([`moments`]) and chessboard corner detection
//! for calibration ([`grid`]).
//!
//! ## Pixel convention (every item of this crate)
//!
//! The pixel of row `i`, column `j` is the unit square **centred** on the
//! continuous pixel coordinates `(u, v) = (j, i)`: it covers
//! `[j − ½, j + ½) × [i − ½, i + ½)`. `u` grows to the right along a row,
//! `v` downwards; the image spans `[−½, W − ½) × [−½, H − ½)`. This is the
//! convention of ViSP and OpenCV (a centre of gravity of a single pixel
//! `(j, i)` is `(j, i)`), and the one `PinholeCamera::meter_to_pixel`
//! results are read in: the principal point `(u0, v0)` is a position in
//! these coordinates, and the one of `vservo_core::camera::ImageSize`
//! (`contains`, `pixel_at`).
//!
//! Buffers are row-major: pixel `(j, i)` is at index `i · width + j`.
//!
//! ## Example: render a dot, track it, feed a moment feature
//!
//! ```
//! use nalgebra::Point2;
//! use vservo_core::{Pose, camera::PinholeCamera, feature::Moments};
//! use vservo_image::{GrayImage, moments::fill_core_moments};
//! use vservo_image::render::{RenderSettings, Renderer, Shape};
//! use vservo_image::tracker::{DotParams, DotTracker, Polarity};
//!
//! let cam = PinholeCamera::new(600.0, 600.0, 320.0, 240.0)?;
//! let c_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.5], [20.0, 0.0, 0.0]);
//! let dot = [Shape::Disc { center: Point2::new(0.0, 0.0), radius: 0.01, grey: 30.0 }];
//! let mut img = GrayImage::new(640, 480)?;
//! let mut renderer = Renderer::new(RenderSettings::default(), 1)?;
//! renderer.render(&dot, &cam, &c_m_o, &mut img)?;
//!
//! let tracker = DotTracker::new(&img, (320.0, 240.0), DotParams::default()).expect("a dot");
//! let m = tracker.last();
//! assert!((m.u - 320.0).abs() < 0.5 && (m.v - 240.0).abs() < 0.5);
//!
//! // the same region as vservo-core moments, in normalised coordinates
//! let mut moments = Moments::new(3)?;
//! let mut scratch = Vec::new();
//! fill_core_moments(&img, None, 130, Polarity::Dark, &cam, &mut moments, &mut scratch)?;
//! let (xg, _) = moments.center();
//! assert!((cam.meter_to_pixel(xg, 0.0).0 - m.u).abs() < 0.05);
//! # Ok::<(), vservo_image::ImageError>(())
//! ```

pub mod animation;
mod error;
pub mod grid;
mod image;
pub mod moments;
pub mod render;
pub mod rng;
pub mod tracker;

pub use crate::image::{FileFormat, GrayImage, GrayView, Rect, Rgb, RgbImage};
pub use error::{ImageError, Result};
