//! The camera in the loop (`[image] render = true`): every iteration the
//! world is rendered into a grey image seen through the true camera, and a
//! tracker measures what the features need on it.
//!
//! * `[tracker] kind = "dots"`: each point of a `points` target that a
//!   feature uses is drawn as a disc of radius `dot_radius` in the plane
//!   through the point parallel to the target's `(X, Y)` plane; one
//!   [`MultiDotTracker`] follows the dots, seeded at the first frame on the
//!   exact projections of the points (as a user clicks the dots). The
//!   measured centres of gravity (pixels) replace the projected points,
//!   and go through the intrinsics the controller believes like any pixel.
//! * `[tracker] kind = "moments"`: the polygon target is drawn filled and
//!   the grey-level weighted region moments of the whole image
//!   (`w = (I − background)/(foreground − background)`, the pixel's
//!   coverage for an anti-aliased image) are converted to normalised
//!   coordinates and replace the moments of the projected polygon.
//!
//! The desired features are measured the same way, on a frame rendered at
//! the desired pose (a taught image), so that a converged run has its
//! tracked features equal to the taught ones whatever the tracker's bias
//! (the centre of gravity of a disc's image is not the projection of the
//! disc's centre under perspective).
//!
//! A dot the tracker loses (left its window, touches the border, merged,
//! changed area) or a region that touches the image border ends the run
//! with `Outcome::TrackLost`.

use super::world::{Cameras, Geometry};
use crate::{
    SimError,
    scenario::{FeatureKind, ImageSpec, Scenario, TrackerKind},
};
use nalgebra::{Point2, Point3};
use vservo_core::{Pose, camera::PinholeCamera};
use vservo_image::{
    GrayImage,
    moments::RegionMoments,
    render::{RenderSettings, Renderer, Shape},
    tracker::{DotParams, MultiDotTracker, Polarity},
};

/// What the image gave the features of one view (current or desired).
#[derive(Debug, Clone, Default)]
pub struct ImageMeasurements {
    /// `dots[target][point]`: the measured centre (pixels) of the dot of
    /// each point; empty for a target without dots.
    pub dots: Vec<Vec<(f64, f64)>>,
    /// The region moments (normalised coordinates) of the target
    /// `moments.0`.
    pub moments: Option<(usize, RegionMoments)>,
}

/// Why a frame could not be measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Lost {
    /// In words: which dot or the region, and why.
    pub reason: String,
}

/// A tracked dot: its target, the point's index in the target, the point.
#[derive(Debug, Clone, Copy)]
struct DotSource {
    target: usize,
    index: usize,
    point: Point3<f64>,
}

#[derive(Debug, Clone)]
enum Measurer {
    Dots { sources: Vec<DotSource>, params: DotParams, tracker: Option<MultiDotTracker>, disc: [Shape; 1] },
    Moments { target: usize, shapes: Vec<Shape>, pixels: RegionMoments },
}

/// Renderer, frame and tracker of a camera-in-the-loop run.
#[derive(Debug, Clone)]
pub struct CameraLoop {
    spec: ImageSpec,
    renderer: Renderer,
    frame: GrayImage,
    measurer: Measurer,
    /// The intrinsics the controller believes (pixels ↔ metres).
    camera: PinholeCamera,
    iteration: usize,
    /// The current view's measurements (after [`measure`](Self::measure)).
    pub current: ImageMeasurements,
    /// The desired view's measurements (taught frame).
    pub desired: ImageMeasurements,
}

impl CameraLoop {
    /// The camera loop of a validated scenario with `[image]` (`None`
    /// without), with the desired frame rendered and measured.
    ///
    /// Errors: [`SimError::Image`] (renderer settings),
    /// [`SimError::DesiredFrame`] when a dot or the region cannot be
    /// measured in the desired frame.
    pub fn new(
        scenario: &Scenario,
        geometry: &[Geometry],
        cams: &Cameras,
        desired_c_m_o: &[Pose],
    ) -> Result<Option<Self>, SimError> {
        let (Some(spec), Some(tracker)) = (scenario.image, scenario.tracker) else {
            return Ok(None);
        };
        let settings = RenderSettings {
            supersampling: spec.supersampling,
            background: spec.background,
            blur_sigma: spec.blur_sigma,
            gain: spec.gain,
            offset: spec.offset,
            noise_sigma: spec.noise_sigma,
        };
        let renderer = Renderer::new(settings, scenario.noise.seed)?;
        let size = cams.image.ok_or(SimError::InvalidParameter {
            what: "image",
            reason: "a rendered frame needs a finite image (width and height in pixels)",
        })?;
        let frame = GrayImage::new(size.width, size.height)?;
        let empty = ImageMeasurements { dots: vec![Vec::new(); geometry.len()], moments: None };
        let measurer = match tracker.kind {
            TrackerKind::Dots => {
                let mut used = vec![false; geometry.len()];
                for f in &scenario.features {
                    used[f.target] = true;
                }
                let sources = geometry
                    .iter()
                    .enumerate()
                    .filter(|(t, _)| used[*t])
                    .filter_map(|(t, g)| match g {
                        Geometry::Points(p) => Some((t, p)),
                        _ => None,
                    })
                    .flat_map(|(target, points)| {
                        points.iter().enumerate().map(move |(index, p)| DotSource { target, index, point: *p })
                    })
                    .collect();
                let params = DotParams {
                    polarity: Some(polarity(&spec)),
                    max_area_ratio: tracker.max_area_ratio.unwrap_or(DotParams::default().max_area_ratio),
                    support_margin: 2 + (3.0 * spec.blur_sigma).ceil() as u32,
                    ..DotParams::default()
                };
                let disc = [Shape::Disc { center: Point2::origin(), radius: spec.dot_radius, grey: spec.foreground }];
                Measurer::Dots { sources, params, tracker: None, disc }
            }
            TrackerKind::Moments => {
                let f = scenario.features.iter().find(|f| f.kind() == FeatureKind::Moments);
                let target = f.map_or(0, |f| f.target);
                let Geometry::Polygon(polygon) = &geometry[target] else {
                    return Err(SimError::InvalidParameter {
                        what: "tracker",
                        reason: "the moments tracker needs a polygon target",
                    });
                };
                // The polygon in its own plane: the target frame when the
                // polygon lies in Z = 0 (validation checks planarity).
                let shapes = vec![Shape::Polygon {
                    vertices: polygon.vertices().iter().map(|p| Point2::new(p.x, p.y)).collect(),
                    grey: spec.foreground,
                }];
                let order = scenario
                    .features
                    .iter()
                    .filter_map(|f| match f.family {
                        crate::scenario::FeatureFamily::Moments { invariants } => {
                            Some(invariants.choice().required_order())
                        }
                        _ => None,
                    })
                    .max()
                    .unwrap_or(3);
                Measurer::Moments { target, shapes, pixels: RegionMoments::new(order)? }
            }
        };
        let mut cl = Self {
            spec,
            renderer,
            frame,
            measurer,
            camera: cams.estimated,
            iteration: 0,
            current: empty.clone(),
            desired: empty,
        };
        // The taught frame: trackers started on the exact projections.
        let mut desired = ImageMeasurements::default();
        cl.render(desired_c_m_o, cams)?;
        match &mut cl.measurer {
            Measurer::Dots { sources, params, .. } => {
                let seeds = seeds(sources, desired_c_m_o, cams)?;
                let t = MultiDotTracker::new(&cl.frame, &seeds, *params)
                    .map_err(|(k, e)| SimError::DesiredFrame { reason: format!("dot {k} ({e})") })?;
                desired.dots = vec![Vec::new(); geometry.len()];
                for (k, s) in sources.iter().enumerate() {
                    let m = t.last(k).copied().unwrap_or_default();
                    desired.dots[s.target].push((m.u, m.v));
                }
            }
            Measurer::Moments { .. } => {
                cl.measure_moments(cams).map_err(|l| SimError::DesiredFrame { reason: l.reason })?;
                desired.moments = cl.current.moments.take();
            }
        }
        cl.desired = desired;
        Ok(Some(cl))
    }

    /// The last rendered frame.
    pub fn frame(&self) -> &GrayImage {
        &self.frame
    }

    /// The iteration the last frame was rendered at.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// What the tracker measured on the last frame, in pixels: the dots'
    /// centres (in the order of the targets' points), or the region's
    /// centre of gravity.
    pub fn marks(&self) -> Vec<[f64; 2]> {
        self.marks_of(&self.current)
    }

    /// [`marks`](Self::marks) of the taught frame.
    pub fn desired_marks(&self) -> Vec<[f64; 2]> {
        self.marks_of(&self.desired)
    }

    fn marks_of(&self, m: &ImageMeasurements) -> Vec<[f64; 2]> {
        match self.measurer {
            Measurer::Dots { .. } => m.dots.iter().flatten().map(|&(u, v)| [u, v]).collect(),
            Measurer::Moments { .. } => {
                let c = &self.camera;
                let centre = m.moments.as_ref().and_then(|(_, r)| r.center());
                centre.map(|(x, y)| [c.u0 + c.px * x, c.v0 + c.py * y]).into_iter().collect()
            }
        }
    }

    /// The pixel centres of the tracked dots of the current view, in the
    /// order of the tracked points of target `t` (empty without dots).
    pub fn dots_of(&self, t: usize) -> &[(f64, f64)] {
        self.current.dots.get(t).map_or(&[], Vec::as_slice)
    }

    /// Renders the world seen from `c_m_o` (every target's pose in the
    /// camera frame) and measures it into [`current`](Self::current).
    ///
    /// `Ok(Err(lost))` when the tracker lost a dot or the region.
    pub fn measure(&mut self, k: usize, c_m_o: &[Pose], cams: &Cameras) -> Result<Result<(), Lost>, SimError> {
        self.iteration = k;
        self.render(c_m_o, cams)?;
        if matches!(self.measurer, Measurer::Moments { .. }) {
            return Ok(self.measure_moments(cams));
        }
        let Measurer::Dots { sources, params, tracker, .. } = &mut self.measurer else {
            return Ok(Ok(()));
        };
        if tracker.is_none() {
            let seeds = seeds(sources, c_m_o, cams)?;
            match MultiDotTracker::new(&self.frame, &seeds, *params) {
                Ok(t) => *tracker = Some(t),
                Err((k, e)) => {
                    return Ok(Err(Lost { reason: format!("dot {k} cannot be found in the first frame: {e}") }));
                }
            }
            for d in &mut self.current.dots {
                d.clear();
            }
            let t = tracker.as_ref().map(|t| (0..t.len()).map(|k| t.last(k).copied().unwrap_or_default()));
            for (s, m) in sources.iter().zip(t.into_iter().flatten()) {
                self.current.dots[s.target].push((m.u, m.v));
            }
            return Ok(Ok(()));
        }
        let Some(t) = tracker.as_mut() else { return Ok(Ok(())) };
        let results = t.track(&self.frame);
        for d in &mut self.current.dots {
            d.clear();
        }
        for (k, (s, r)) in sources.iter().zip(results).enumerate() {
            match r {
                Ok(m) => self.current.dots[s.target].push((m.u, m.v)),
                Err(e) => {
                    return Ok(Err(Lost {
                        reason: format!("dot {k} (target {}, point {}) is lost: {e}", s.target, s.index),
                    }));
                }
            }
        }
        Ok(Ok(()))
    }

    fn render(&mut self, c_m_o: &[Pose], cams: &Cameras) -> Result<(), SimError> {
        self.renderer.begin(self.frame.width(), self.frame.height());
        match &self.measurer {
            Measurer::Dots { sources, disc, .. } => {
                for s in sources {
                    let c_m_dot = c_m_o[s.target] * Pose::from_translation(s.point.coords);
                    self.renderer.draw_layer(disc, &cams.truth, &c_m_dot)?;
                }
            }
            Measurer::Moments { target, shapes, .. } => {
                self.renderer.draw_layer(shapes, &cams.truth, &c_m_o[*target])?;
            }
        }
        self.renderer.finish(&mut self.frame)?;
        Ok(())
    }

    /// Grey-level moments of the whole frame into `current.moments`.
    fn measure_moments(&mut self, cams: &Cameras) -> Result<(), Lost> {
        let Measurer::Moments { target, pixels, .. } = &mut self.measurer else {
            return Ok(());
        };
        let (g, o) = (self.spec.gain, self.spec.offset);
        let (bg, fg) = (g * self.spec.background + o, g * self.spec.foreground + o);
        if touches_border(&self.frame, bg, fg) {
            return Err(Lost { reason: "the region touches the image border".into() });
        }
        let c = &cams.estimated;
        pixels.compute_grey(&self.frame, None, bg, fg, (c.u0, c.v0)).map_err(|e| Lost { reason: e.to_string() })?;
        if pixels.m(0, 0).is_none_or(|a| a < 4.0) {
            return Err(Lost { reason: "the region is not seen (area below 4 pixels)".into() });
        }
        let mut normalized = match self.current.moments.take() {
            Some((_, m)) if m.order() == pixels.order() => m,
            _ => RegionMoments::new(pixels.order()).map_err(|e| Lost { reason: e.to_string() })?,
        };
        pixels.to_normalized(c, &mut normalized).map_err(|e| Lost { reason: e.to_string() })?;
        self.current.moments = Some((*target, normalized));
        Ok(())
    }
}

/// Dark dots on a light background, or the converse.
fn polarity(spec: &ImageSpec) -> Polarity {
    if spec.foreground < spec.background { Polarity::Dark } else { Polarity::Light }
}

/// The exact projections of the dots' centres (tracker seeds).
fn seeds(sources: &[DotSource], c_m_o: &[Pose], cams: &Cameras) -> Result<Vec<(f64, f64)>, SimError> {
    sources.iter().map(|s| Ok(cams.project(&c_m_o[s.target].transform_point(&s.point))?)).collect()
}

/// Whether a pixel of the border rows or columns is more than half covered
/// by the region (it would be cut by the image edge).
fn touches_border(img: &GrayImage, bg: f64, fg: f64) -> bool {
    let (w, h) = (img.width(), img.height());
    let covered = |g: u8| (f64::from(g) - bg) / (fg - bg) > 0.5;
    img.row(0).iter().chain(img.row(h - 1)).any(|&g| covered(g))
        || (0..h).any(|i| covered(img.row(i)[0]) || covered(img.row(i)[(w - 1) as usize]))
}
