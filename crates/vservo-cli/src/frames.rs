//! The frames of a camera-in-the-loop run: `--frames every=N` (PNG files)
//! and the report's first/last frames and animation.

use std::path::Path;

use anyhow::{Context, Result, bail};
use vservo::image::{GrayImage, Rgb, RgbImage, animation};
use vservo::report::CameraFrames;
use vservo::sim::runner::{Frame, MAX_FRAMES, Simulation};

/// Most frames in the report's animation (taken evenly from the kept ones).
const ANIMATION_FRAMES: usize = 60;

/// Parses `every=N` (N ≥ 1).
pub fn parse_every(s: &str) -> Result<usize> {
    let n = s
        .strip_prefix("every=")
        .with_context(|| format!("--frames takes every=N (keep every N-th frame), got `{s}`"))?;
    match n.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => bail!("--frames every=N needs an integer N ≥ 1, got `{n}`"),
    }
}

/// How often a run keeps a frame: every `every` iterations when asked,
/// else often enough for the report's animation; 0 without the camera in
/// the loop.
pub fn period(sim: &Simulation, every: Option<usize>) -> Result<usize> {
    let rendered = sim.camera_loop().is_some();
    let max = sim.scenario().max_iterations;
    match every {
        Some(_) if !rendered => bail!(
            "--frames: `{}` does not render frames (add [image] render = true and a [tracker])",
            sim.scenario().name
        ),
        Some(n) if max / n > MAX_FRAMES => bail!(
            "--frames every={n} would keep up to {} frames of `{}` (at most {MAX_FRAMES}): use N ≥ {}",
            max / n,
            sim.scenario().name,
            max.div_ceil(MAX_FRAMES)
        ),
        Some(n) => Ok(n),
        None if rendered => Ok(max.div_ceil(ANIMATION_FRAMES).max(1)),
        None => Ok(0),
    }
}

/// Writes every frame as `DIR/frame_IIIIII.png` (IIIIII: the iteration).
pub fn write_frames(dir: &Path, frames: &[Frame]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for f in frames {
        let path = dir.join(format!("frame_{:06}.png", f.iteration));
        f.image.save(&path).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

const TRACKED: Rgb = [0, 200, 0];
const DESIRED: Rgb = [230, 0, 0];

/// The frame with the tracked marks (green) and the taught ones (red).
fn overlay(frame: &Frame, desired: &[[f64; 2]]) -> Result<Vec<u8>> {
    let mut rgb = RgbImage::from_gray(&frame.image);
    for [u, v] in desired {
        rgb.draw_cross(*u, *v, 7, DESIRED);
    }
    for [u, v] in &frame.marks {
        rgb.draw_cross(*u, *v, 5, TRACKED);
    }
    let mut png = Vec::new();
    rgb.encode_into(vservo::image::FileFormat::Png, &mut png)?;
    Ok(png)
}

/// The report's view of the frames: first and last with overlays, and an
/// APNG of at most [`ANIMATION_FRAMES`] frames, halved when wider than
/// 400 px; `None` without frames.
pub fn camera_frames(sim: &Simulation, frames: &[Frame]) -> Result<Option<CameraFrames>> {
    let (Some(first), Some(last), Some(cl)) = (frames.first(), frames.last(), sim.camera_loop()) else {
        return Ok(None);
    };
    let desired = cl.desired_marks();
    let step = frames.len().div_ceil(ANIMATION_FRAMES).max(1);
    let mut picked: Vec<&Frame> = frames.iter().step_by(step).collect();
    if picked.last().map(|f| f.iteration) != Some(last.iteration) {
        picked.push(last);
    }
    let factor = if first.image.width() > 400 { 2 } else { 1 };
    let small: Vec<GrayImage> =
        picked.iter().map(|f| animation::downsample(&f.image, factor)).collect::<Result<_, _>>()?;
    let period = picked.get(1).map_or(1, |f| f.iteration - picked[0].iteration).max(1);
    let delay_ms = (sim.scenario().dt * period as f64 * 1000.0).clamp(20.0, 500.0) as u16;
    let animation_png = animation::encode_apng(&small, delay_ms)?;
    Ok(Some(CameraFrames {
        first_png: overlay(first, &desired)?,
        first_iteration: first.iteration,
        last_png: overlay(last, &desired)?,
        last_iteration: last.iteration,
        frame_size: (first.image.width(), first.image.height()),
        animation_png,
        animation_size: (small[0].width(), small[0].height()),
        animation_frames: small.len(),
        legend: "Green: what the tracker measured; red: the taught (desired) features.".into(),
    }))
}
