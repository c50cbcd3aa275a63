//! `vservo calibrate camera` and `vservo calibrate hand-eye`: the
//! calibrations of `vservo_vision` (see `docs/calibration.md`) on CSV files.

use std::path::{Path, PathBuf};

#[path = "calibrate_report.rs"]
mod report;
#[path = "calibrate_study.rs"]
mod study;

use report::{ReportView, write_report};

use anyhow::{Context, Result, bail};
use clap::{Subcommand, ValueEnum};
use vservo::nalgebra::{Point2, Vector3};
use vservo::vision::calibration::{CalibrationOptions, DistortionModel, PlanarView, calibrate_camera};
use vservo::vision::hand_eye::{HandEyeMethod, HandEyeOptions, HandEyeSetup, hand_eye};
use vservo::{Pose, ThetaU};

/// The two calibrations.
#[derive(Debug, Subcommand)]
pub enum CalibrateCommand {
    /// Intrinsics from views of a planar grid: grey images (PNG/PGM) with --grid, or one CSV per view with --points (header X,Y,u,v; metres, pixels); writes OUT/camera.toml.
    Camera {
        /// Images of the grid (PNG or PGM, 8-bit grey or colour), one view each.
        #[arg(value_name = "IMAGES")]
        images: Vec<PathBuf>,
        /// The grid in the images: chessboard:COLSxROWS:SQUARE_M (inner corners, square side in metres) or circles:COLSxROWS:SPACING_M.
        #[arg(long, value_name = "SPEC")]
        grid: Option<String>,
        /// Folder of the per-view CSV files (*.csv, read in name order), instead of images.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["images", "grid"])]
        points: Option<PathBuf>,
        /// Output folder for camera.toml (default: the current folder).
        #[arg(long, value_name = "DIR", default_value = ".")]
        out: PathBuf,
        /// Image width, pixels, for CSV views (images give their own).
        #[arg(long, default_value_t = 640)]
        width: u32,
        /// Image height, pixels, for CSV views.
        #[arg(long, default_value_t = 480)]
        height: u32,
        /// Distortion model: none, kud (the seed's radial model, usable in scenarios) or brown (k1, k2, p1, p2; written to [brown], not usable in scenarios).
        #[arg(long, value_enum, default_value_t = Distortion::Kud)]
        distortion: Distortion,
    },
    /// Hand-eye transform from flange and target poses (one CSV row per station); prints JSON.
    HandEye {
        /// CSV with header b_tx,b_ty,b_tz,b_tux,b_tuy,b_tuz,c_tx,c_ty,c_tz,c_tux,c_tuy,c_tuz (b_m_e then c_m_o; metres, radians).
        #[arg(long, value_name = "POSES.csv")]
        poses: PathBuf,
        /// Camera on the flange (X = e_m_c) or fixed (X = e_m_o).
        #[arg(long, value_enum)]
        setup: Setup,
        /// Rotation solver.
        #[arg(long, value_enum, default_value_t = Method::ParkMartin)]
        method: Method,
    },
    /// The "calibrate then servo" study: render chessboard views, calibrate, then servo a UR5e by IBVS and PBVS with the true camera, the calibrated one, and the calibrated one with a hand-eye error.
    Study {
        /// Also write the rendered calibration images (view-K.png) and study.csv into this folder.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Image noise of the rendered views, grey levels (contrast 190).
        #[arg(long, default_value_t = 1.0)]
        noise: f64,
        /// Blur of the rendered views (Gaussian σ), pixels.
        #[arg(long, default_value_t = 0.7)]
        blur: f64,
        /// Hand-eye error of the third run: rotation (degrees) and translation (mm).
        #[arg(long, value_name = "DEG,MM", default_value = "1,5")]
        hand_eye_error: String,
        /// Seed of the image noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// `--distortion`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Distortion {
    /// No distortion.
    None,
    /// u = u0 + px·x·(1 + kud·r²): the scenario [camera] model.
    Kud,
    /// Brown–Conrady k1, k2 (radial), p1, p2 (tangential).
    Brown,
}

/// `--setup`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Setup {
    /// Camera on the flange.
    EyeInHand,
    /// Camera fixed, target on the flange.
    EyeToHand,
}

/// `--method`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Method {
    /// Tsai & Lenz 1989.
    TsaiLenz,
    /// Park & Martin 1994.
    ParkMartin,
}

/// Runs one calibration command.
pub fn calibrate(cmd: &CalibrateCommand) -> Result<()> {
    match cmd {
        CalibrateCommand::Camera { images, grid, points, out, width, height, distortion } => {
            let model = match distortion {
                Distortion::None => DistortionModel::None,
                Distortion::Kud => DistortionModel::Kud,
                Distortion::Brown => DistortionModel::Brown,
            };
            let opts = CalibrationOptions { distortion: model, ..CalibrationOptions::default() };
            match (points, grid) {
                (Some(dir), None) if images.is_empty() => {
                    let (names, views) = csv_views(dir)?;
                    let inputs =
                        names.into_iter().zip(views.iter()).map(|(name, view)| ReportView { name, view, image: None });
                    camera(&views, inputs.collect(), dir, out, (*width, *height), &opts)
                }
                (None, Some(spec)) if !images.is_empty() => {
                    let (found, (w, h)) = image_views(images, &GridSpec::parse(spec)?)?;
                    let views: Vec<PlanarView> = found.iter().map(|f| f.1.clone()).collect();
                    let inputs = found.into_iter().zip(&views).map(|((name, _, image), view)| ReportView {
                        name,
                        view,
                        image: Some(image),
                    });
                    camera(&views, inputs.collect(), Path::new("the images"), out, (w, h), &opts)
                }
                _ => bail!("give either IMAGES... with --grid chessboard:COLSxROWS:SQUARE_M, or --points DIR"),
            }
        }
        CalibrateCommand::HandEye { poses, setup, method } => hand_eye_command(poses, *setup, *method),
        CalibrateCommand::Study { out, noise, blur, hand_eye_error, seed } => {
            study::study(out.as_deref(), *noise, *blur, hand_eye_error, *seed)
        }
    }
}

/// Rows of numbers of a CSV file whose header must be `header`.
fn read_csv(path: &Path, header: &[&str]) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let first = lines.next().with_context(|| format!("{}: empty file", path.display()))?;
    let got: Vec<&str> = first.split(',').map(str::trim).collect();
    if got != header {
        bail!("{}: header must be `{}`, found `{}`", path.display(), header.join(","), first.trim());
    }
    lines
        .enumerate()
        .map(|(k, line)| {
            let row: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("{}: line {}: not a number", path.display(), k + 2))?;
            if row.len() != header.len() {
                bail!("{}: line {}: {} values, expected {}", path.display(), k + 2, row.len(), header.len());
            }
            Ok(row)
        })
        .collect()
}

/// The file names and views of a folder of CSV files.
fn csv_views(points: &Path) -> Result<(Vec<String>, Vec<PlanarView>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(points)
        .with_context(|| format!("cannot read folder {}", points.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    let names = files.iter().map(|f| f.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned()));
    let views = files
        .iter()
        .map(|f| {
            let rows = read_csv(f, &["X", "Y", "u", "v"])?;
            Ok(PlanarView {
                object: rows.iter().map(|r| Point2::new(r[0], r[1])).collect(),
                pixels: rows.iter().map(|r| Point2::new(r[2], r[3])).collect(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((names.collect(), views))
}

/// A grid given on the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
enum GridSpec {
    /// Inner corners and square side (m).
    Chessboard { cols: u32, rows: u32, square: f64 },
    /// Circles and centre spacing (m).
    Circles { cols: u32, rows: u32, spacing: f64 },
}

impl GridSpec {
    /// `chessboard:COLSxROWS:SIZE_M` or `circles:COLSxROWS:SPACING_M`.
    fn parse(spec: &str) -> Result<Self> {
        let bad = || {
            anyhow::anyhow!(
                "bad --grid `{spec}`: expected chessboard:COLSxROWS:SQUARE_M or circles:COLSxROWS:SPACING_M, e.g. chessboard:8x5:0.03"
            )
        };
        let parts: Vec<&str> = spec.split(':').collect();
        let [kind, size, pitch] = parts.as_slice() else { return Err(bad()) };
        let (cols, rows) = size.split_once('x').ok_or_else(bad)?;
        let (cols, rows): (u32, u32) = (cols.parse().map_err(|_| bad())?, rows.parse().map_err(|_| bad())?);
        let pitch: f64 = pitch.parse().map_err(|_| bad())?;
        if !(pitch.is_finite() && pitch > 0.0) || cols < 2 || rows < 2 {
            return Err(bad());
        }
        match *kind {
            "chessboard" => Ok(GridSpec::Chessboard { cols, rows, square: pitch }),
            "circles" => Ok(GridSpec::Circles { cols, rows, spacing: pitch }),
            _ => Err(bad()),
        }
    }
}

/// A view found in an image: the image's file name, the view, the image.
type ImageView = (String, PlanarView, vservo::image::GrayImage);

/// The views of grid images, and the image size. An image whose grid is
/// not found (partly outside, missing) is reported and left out.
fn image_views(images: &[PathBuf], grid: &GridSpec) -> Result<(Vec<ImageView>, (u32, u32))> {
    use vservo::image::GrayImage;
    use vservo::image::grid::{ChessboardParams, CircleGridParams, detect_chessboard, detect_circle_grid};
    let mut views = Vec::new();
    let mut size = None;
    for path in images {
        let img = GrayImage::load(path).with_context(|| format!("cannot read the image {}", path.display()))?;
        let dims = (img.width(), img.height());
        if *size.get_or_insert(dims) != dims {
            bail!(
                "{}: {}x{} px, but the first image is {}x{}",
                path.display(),
                dims.0,
                dims.1,
                size.map_or(0, |s| s.0),
                size.map_or(0, |s| s.1)
            );
        }
        let found = match *grid {
            GridSpec::Chessboard { cols, rows, square } => {
                detect_chessboard(&img, &ChessboardParams::new(cols, rows)).map(|d| (d.object_points(square), d))
            }
            GridSpec::Circles { cols, rows, spacing } => {
                detect_circle_grid(&img, &CircleGridParams::new(cols, rows)).map(|d| (d.object_points(spacing), d))
            }
        };
        match found {
            Ok((object, det)) => {
                let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                views.push((name, PlanarView { object, pixels: det.corners }, img));
            }
            Err(e) => eprintln!("warning: {}: no grid used: {e}", path.display()),
        }
    }
    let size = size.context("no image given")?;
    Ok((views, size))
}

/// Calibrates from `views` and writes `out/camera.toml` and the report
/// (`report.html`, `views.csv`, `residuals-K.png`).
fn camera(
    views: &[PlanarView],
    inputs: Vec<ReportView<'_>>,
    from: &Path,
    out: &Path,
    (width, height): (u32, u32),
    opts: &CalibrationOptions,
) -> Result<()> {
    let c = calibrate_camera(views, width, height, opts)
        .with_context(|| format!("calibration from {} views in {}", views.len(), from.display()))?;
    let cam = c.camera;
    let s = c.std_dev;
    let mut toml = format!(
        "# vservo calibrate camera: {} views, RMS {:.4} px, outlier views {:?}\n\
         # standard deviations: px {:.3e}, py {:.3e}, u0 {:.3e}, v0 {:.3e}, kud {:.3e}\n\
         [camera]\npx = {:?}\npy = {:?}\nu0 = {:?}\nv0 = {:?}\nwidth = {width}\nheight = {height}\nkud = {:?}\nkdu = {:?}\n",
        views.len(),
        c.rms,
        c.outliers,
        s.px,
        s.py,
        s.u0,
        s.v0,
        s.kud,
        cam.px,
        cam.py,
        cam.u0,
        cam.v0,
        cam.kud,
        cam.kdu
    );
    let brown_note = "scenarios use the kud model only: [camera] above leaves the Brown distortion out (kud = kdu = 0)";
    if let (Some(b), Some(sb)) = (c.brown, c.std_dev.brown) {
        toml.push_str(&format!(
            "\n# Brown–Conrady distortion (undistorted → distorted normalised coordinates):\n\
             # x_d = x(1 + k1 r² + k2 r⁴) + 2 p1 x y + p2 (r² + 2x²), y_d = y(1 + k1 r² + k2 r⁴) + p1 (r² + 2y²) + 2 p2 x y\n\
             # {brown_note}\n\
             # standard deviations: k1 {:.3e}, k2 {:.3e}, p1 {:.3e}, p2 {:.3e}\n\
             [brown_distortion]\nk1 = {:?}\nk2 = {:?}\np1 = {:?}\np2 = {:?}\n",
            sb.k1, sb.k2, sb.p1, sb.p2, b.k1, b.k2, b.p1, b.p2
        ));
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let file = out.join("camera.toml");
    std::fs::write(&file, toml).with_context(|| format!("cannot write {}", file.display()))?;
    write_report(out, &inputs, &c, width, height)?;
    println!("{} (RMS {:.4} px over {} views)", file.display(), c.rms, views.len());
    for (k, (v, rms)) in inputs.iter().zip(&c.view_rms).enumerate() {
        let flag = if c.outliers.contains(&k) { "  outlier" } else { "" };
        println!("  view {k} ({}): RMS {rms:.4} px{flag}", v.name);
    }
    println!(
        "  px {:.3} ± {:.2e}, py {:.3} ± {:.2e}, u0 {:.3} ± {:.2e}, v0 {:.3} ± {:.2e}, kud {:.5} ± {:.2e}",
        cam.px, s.px, cam.py, s.py, cam.u0, s.u0, cam.v0, s.v0, cam.kud, s.kud
    );
    if let Some(b) = c.brown {
        println!(
            "  brown k1 {:.6}, k2 {:.6}, p1 {:.3e}, p2 {:.3e} ([brown_distortion]; {brown_note})",
            b.k1, b.k2, b.p1, b.p2
        );
    }
    println!("{} (residuals magnified {}x)", out.join("report.html").display(), report::MAGNIFY);
    Ok(())
}

fn pose_json(p: &Pose) -> String {
    let t = p.translation;
    let tu = p.theta_u().0;
    format!("{{\"t\": [{:?}, {:?}, {:?}], \"tu\": [{:?}, {:?}, {:?}]}}", t.x, t.y, t.z, tu.x, tu.y, tu.z)
}

fn hand_eye_command(poses: &Path, setup: Setup, method: Method) -> Result<()> {
    let header = ["b_tx", "b_ty", "b_tz", "b_tux", "b_tuy", "b_tuz", "c_tx", "c_ty", "c_tz", "c_tux", "c_tuy", "c_tuz"];
    let rows = read_csv(poses, &header)?;
    let pose = |r: &[f64]| Pose::new(Vector3::new(r[0], r[1], r[2]), ThetaU::new(r[3], r[4], r[5]));
    let b_m_e: Vec<Pose> = rows.iter().map(|r| pose(&r[..6])).collect();
    let c_m_o: Vec<Pose> = rows.iter().map(|r| pose(&r[6..])).collect();
    let (setup, names) = match setup {
        Setup::EyeInHand => (HandEyeSetup::EyeInHand, ("e_m_c", "b_m_o")),
        Setup::EyeToHand => (HandEyeSetup::EyeToHand, ("e_m_o", "b_m_c")),
    };
    let method = match method {
        Method::TsaiLenz => HandEyeMethod::TsaiLenz,
        Method::ParkMartin => HandEyeMethod::ParkMartin,
    };
    let h = hand_eye(&b_m_e, &c_m_o, setup, &HandEyeOptions { method, ..HandEyeOptions::default() })
        .with_context(|| format!("hand-eye calibration from {}", poses.display()))?;
    println!(
        "{{\"{}\": {}, \"{}\": {}, \"rotation_rms_rad\": {:?}, \"translation_rms_m\": {:?}, \"motions\": {}}}",
        names.0,
        pose_json(&h.x),
        names.1,
        pose_json(&h.z),
        h.rotation_rms,
        h.translation_rms,
        h.motions
    );
    Ok(())
}
