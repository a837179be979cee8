//! The locating pipeline: detection, mesh, iris, seed refinement, feature points.

use glam::Vec2;
use image::RgbImage;

use super::canonical::{CanonicalFace, Pose};
use super::detect::{Detection, FaceDetector};
use super::feature_map::{Source, FEATURE_MAP};
use super::geometry::{head_angles, Rect};
use super::iris::{IrisModel, Irises};
use super::mesh::{FaceMesh, MeshLandmarks, MIN_PRESENCE};
use super::model::ModelPaths;
use super::points::FeaturePoints;
use super::seed::{self, FaceRegions, SeedResult};
use super::EstimateError;
use crate::fap::tables::fp;

/// How feature points are located.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Face Mesh + iris landmarks through [`FEATURE_MAP`].
    Mesh,
    /// The seed paper's image processing alone (regions from the detector's keypoints).
    Seed,
    /// Face Mesh, with each seed contour point replacing the mesh point where both agree
    /// within [`EstimatorOptions::hybrid_tolerance`].
    Hybrid,
}

impl Method {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Mesh => "mesh",
            Method::Seed => "seed",
            Method::Hybrid => "hybrid",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "mesh" => Ok(Method::Mesh),
            "seed" => Ok(Method::Seed),
            "hybrid" => Ok(Method::Hybrid),
            _ => Err(format!("unknown method '{s}' (mesh, seed, hybrid)")),
        }
    }
}

/// Options of the [`Estimator`].
#[derive(Clone, Debug)]
pub struct EstimatorOptions {
    /// Locating method. The default is [`Method::Mesh`], the best measured on the dlib faces
    /// (`BENCHMARKS.md`, "Estimation").
    pub method: Method,
    /// Face Mesh passes (default [`super::mesh::DEFAULT_MESH_PASSES`]; 2 = MediaPipe's
    /// re-centred second pass).
    pub mesh_passes: usize,
    /// Run the iris model for the pupils (else pupils are the eye-contour centres).
    pub iris: bool,
    /// Hybrid: seed points further than this fraction of the inter-ocular distance from the
    /// mesh point are rejected.
    pub hybrid_tolerance: f32,
    /// Replacement model files.
    pub models: ModelPaths,
}

impl Default for EstimatorOptions {
    fn default() -> Self {
        EstimatorOptions {
            method: Method::Mesh,
            mesh_passes: super::mesh::DEFAULT_MESH_PASSES,
            iris: true,
            hybrid_tolerance: 0.06,
            models: ModelPaths::default(),
        }
    }
}

/// What was found in one photo.
#[derive(Clone, Debug)]
pub struct Located {
    /// Feature points in image pixels.
    pub points: FeaturePoints,
    /// The chosen detection.
    pub detection: Option<Detection>,
    /// Number of faces the detector found.
    pub faces: usize,
    /// Face Mesh landmarks (mesh and hybrid).
    pub mesh: Option<MeshLandmarks>,
    /// Irises.
    pub irises: Option<Irises>,
    /// Head pose fitted to the canonical face.
    pub pose: Option<Pose>,
    /// Head pitch, yaw, roll (radians, FAP 48-50 directions).
    pub head: Option<[f32; 3]>,
    /// Seed regions and contours (seed and hybrid).
    pub seed: Option<SeedResult>,
    /// Notes for the user.
    pub messages: Vec<String>,
}

/// The loaded models and options; cheap to share between threads.
#[derive(Clone, Debug)]
pub struct Estimator {
    detector: FaceDetector,
    mesh: FaceMesh,
    iris: IrisModel,
    canonical: CanonicalFace,
    /// Options.
    pub options: EstimatorOptions,
}

impl Estimator {
    /// Load the models.
    pub fn new(options: EstimatorOptions) -> Result<Self, EstimateError> {
        let mut mesh = FaceMesh::new(&options.models)?;
        mesh.passes = options.mesh_passes.clamp(1, 4);
        Ok(Estimator {
            detector: FaceDetector::new(&options.models)?,
            mesh,
            iris: IrisModel::new(&options.models)?,
            canonical: CanonicalFace::builtin()?,
            options,
        })
    }

    /// The canonical face.
    pub fn canonical(&self) -> &CanonicalFace {
        &self.canonical
    }

    /// Detect faces; with several, keep the largest and say so.
    pub fn detect(
        &self,
        img: &RgbImage,
        region: Option<Rect>,
    ) -> Result<(Detection, usize, Vec<String>), EstimateError> {
        let dets = self.detector.detect(img, region)?;
        let n = dets.len();
        let best = dets
            .into_iter()
            .max_by(|a, b| a.rect.area().total_cmp(&b.rect.area()))
            .ok_or(EstimateError::NoFace { region })?;
        let mut messages = Vec::new();
        if n > 1 {
            let r = best.rect;
            messages.push(format!(
                "{n} faces found; using the largest ({:.0}x{:.0} px at {:.0},{:.0})",
                r.width(),
                r.height(),
                r.x0,
                r.y0
            ));
        }
        Ok((best, n, messages))
    }

    /// Locate the feature points of the largest face in `region` (whole image if `None`).
    pub fn locate(&self, img: &RgbImage, region: Option<Rect>) -> Result<Located, EstimateError> {
        let (det, faces, messages) = self.detect(img, region)?;
        self.locate_detection(img, det, faces, messages)
    }

    /// Locate the feature points from one Face Mesh pass on a given ROI, without detection
    /// (the video tracker: the ROI comes from the previous frame's landmarks,
    /// [`super::mesh::roi_from_landmarks`]). Mesh points only (no seed refinement, whatever
    /// the method). `NoFace` when the mesh's face presence is below [`MIN_PRESENCE`].
    pub fn locate_roi(&self, img: &RgbImage, roi: super::geometry::Roi, iris: bool) -> Result<Located, EstimateError> {
        let mesh = self.mesh.run_roi(img, roi)?;
        if mesh.presence < MIN_PRESENCE {
            return Err(EstimateError::NoFace { region: None });
        }
        let irises = if iris && self.options.iris { Some(self.iris.run(img, &mesh)?) } else { None };
        let pose = self.canonical.fit_pose(&mesh);
        Ok(Located {
            points: mesh_points(&mesh, irises.as_ref()),
            detection: None,
            faces: 1,
            mesh: Some(mesh),
            irises,
            pose,
            head: pose.map(|p| head_angles(&p.rotation)),
            seed: None,
            messages: Vec::new(),
        })
    }

    /// The iris model (the video tracker runs it only where the eyes changed).
    pub fn iris_model(&self) -> &IrisModel {
        &self.iris
    }

    /// `located` with these irises: its points again from its mesh and the irises' centres
    /// and eye contours (the video tracker's irises carried over from an earlier frame).
    pub fn with_irises(&self, mut located: Located, irises: Irises) -> Located {
        if let Some(mesh) = &located.mesh {
            located.points = mesh_points(mesh, Some(&irises));
            located.irises = Some(irises);
        }
        located
    }

    /// Locate the feature points of a given detection.
    pub fn locate_detection(
        &self,
        img: &RgbImage,
        det: Detection,
        faces: usize,
        mut messages: Vec<String>,
    ) -> Result<Located, EstimateError> {
        let method = self.options.method;
        let mut out = Located {
            points: FeaturePoints::default(),
            detection: Some(det.clone()),
            faces,
            mesh: None,
            irises: None,
            pose: None,
            head: None,
            seed: None,
            messages: Vec::new(),
        };
        if method == Method::Seed {
            let regions = FaceRegions::from_detection(&det);
            let s = seed::locate_regions(img, &regions);
            out.points = s.points.clone();
            out.seed = Some(s);
            out.messages = messages;
            return Ok(out);
        }
        let mesh = self.mesh.run(img, &det)?;
        if mesh.presence < MIN_PRESENCE {
            return Err(EstimateError::NoFace { region: Some(det.rect) });
        }
        let irises = if self.options.iris { Some(self.iris.run(img, &mesh)?) } else { None };
        out.points = mesh_points(&mesh, irises.as_ref());
        out.pose = self.canonical.fit_pose(&mesh);
        out.head = out.pose.map(|p| head_angles(&p.rotation));
        if method == Method::Hybrid {
            let regions = FaceRegions::from_mesh(&mesh);
            let s = seed::locate_regions(img, &regions);
            let iod = match (out.points.get(crate::fap::tables::fp(3, 5)), out.points.get(crate::fap::tables::fp(3, 6)))
            {
                (Some(a), Some(b)) => a.distance(b),
                _ => 0.0,
            };
            let tol = iod * self.options.hybrid_tolerance;
            let mut refined = 0;
            for (id, p) in s.points.iter() {
                if let Some(q) = out.points.get(id) {
                    if p.distance(q) <= tol {
                        out.points.set(id, p);
                        refined += 1;
                    }
                }
            }
            messages.push(format!("hybrid: {refined} of {} seed points refined the mesh", s.points.len()));
            out.seed = Some(s);
        }
        out.mesh = Some(mesh);
        out.irises = irises;
        out.messages = messages;
        Ok(out)
    }
}

/// Feature points from Face Mesh landmarks and irises through [`FEATURE_MAP`].
pub fn mesh_points(mesh: &MeshLandmarks, irises: Option<&Irises>) -> FeaturePoints {
    let mut out = FeaturePoints::default();
    for e in FEATURE_MAP {
        let (idx, iris) = match e.source {
            Source::Mesh(i) => (i, None),
            Source::Iris(k, i) => (i, irises.and_then(|ir| ir.get(k).copied().flatten())),
        };
        if let Some(ir) = iris {
            out.set(e.point, Vec2::from(ir.center));
            continue;
        }
        let pts: Option<Vec<Vec2>> = idx.iter().map(|&k| mesh.xy(usize::from(k))).collect();
        if let Some(pts) = pts.filter(|p| !p.is_empty()) {
            out.set(e.point, pts.iter().copied().sum::<Vec2>() / pts.len() as f32);
        }
    }
    // The iris model's eye contour follows the lids; Face Mesh's lid landmarks barely move
    // with them (`docs/synthesis-eval.md`).
    if let Some(irises) = irises {
        for (iris, (upper, lower)) in irises.iter().zip([(fp(3, 1), fp(3, 3)), (fp(3, 2), fp(3, 4))]) {
            if let Some(eye) = iris.and_then(|i| i.eye) {
                out.set(upper, Vec2::from(eye.upper));
                out.set(lower, Vec2::from(eye.lower));
            }
        }
    }
    out
}
