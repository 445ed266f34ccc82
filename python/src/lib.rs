//! # anteumbler (Python): the bench's library functions on numpy arrays
//!
//! The extension module `anteumbler._anteumbler`, re-exported by the `anteumbler` package.
//! Each function mirrors a command of the `anteumbler` binary with the same names, units
//! (SI, angles in radians unless a name ends in `_deg`) and one-line error messages, raised
//! as [`AnteumblerError`]:
//!
//! - [`PyScene`] (`Scene.load(path)`, `Scene.builtin("hall")`): triangles, materials;
//! - [`paths`] -> [`PyPaths`]: delays, complex coefficients, interactions, vertices and
//!   `H(freqs_hz)` (`anteumbler paths`);
//! - [`radiomap`] -> [`PyRadioMap`] (`anteumbler radiomap`);
//! - [`antenna`] -> [`PyAntenna`] with `field(theta, phi)` (`anteumbler antenna`);
//! - [`csi`] -> [`PyCapture`] `[packets, ntx, nrx, 30]` (`anteumbler csi`), [`read_dat`],
//!   [`write_dat`];
//! - [`estimate`] (`anteumbler estimate --plan`) and the pipeline stages on arrays:
//!   [`state_power_ratios`], [`fit_projection`], [`intersect_planes`];
//! - [`evaluate`], [`list_units`] and [`merge`] (`anteumbler evaluate [--shard K/N]`,
//!   `anteumbler merge`).
//!
//! Long work (tracing, CSI synthesis, evaluations) runs with the GIL released.
// PyO3's FFI glue lives in its own crates; the macros' expansions here pass the lint.
#![forbid(unsafe_code)]

use std::path::PathBuf;

use glam::DVec3;
use num_complex::Complex64;
use numpy::ndarray::{Array1, Array2, Array3, Array4, ArrayD};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArray4, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use estimator::csi::{CsiPacket, SUBCARRIERS};
use estimator::pipeline::{AntennaEstimate, AxisEstimate, PipelineError, PlaneResult};

create_exception!(
    anteumbler,
    AnteumblerError,
    PyException,
    "Any error of the bench: bad input (naming the file or field) or a failed computation; \
     the message is the one-line message the command line prints."
);

/// The error as the command line prints it: the chain of causes on one line.
fn py_err(e: impl Into<anyhow::Error>) -> PyErr {
    AnteumblerError::new_err(format!("{:#}", e.into()))
}

fn bad(msg: String) -> PyErr {
    AnteumblerError::new_err(msg)
}

/// A finite `[x, y, z]` position.
fn position(name: &str, v: [f64; 3]) -> PyResult<DVec3> {
    if v.iter().any(|c| !c.is_finite()) {
        return Err(bad(format!("{name}: {v:?} is not a finite position")));
    }
    Ok(DVec3::from_array(v))
}

/// `obj` as a float64 array (numbers, lists and arrays alike).
fn f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let np = py.import("numpy")?;
    np.call_method1("asarray", (obj, "float64"))?.extract()
}

// ---------------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------------

/// A loaded scene: triangles (world frame, metres) with a radio material each.
#[pyclass(name = "Scene", module = "anteumbler", frozen)]
pub struct PyScene {
    scene: rooms::Scene,
    name: String,
}

#[pymethods]
impl PyScene {
    /// Loads a glTF 2.0 (.gltf, .glb), OBJ or Sionna RT (.xml, Mitsuba 3 with PLY/OBJ meshes)
    /// scene file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let scene = py
            .allow_threads(|| rooms::load_scene(&path))
            .map_err(|e| py_err(anyhow::Error::from(e).context("cannot load the scene")))?;
        Ok(Self {
            scene,
            name: path.display().to_string(),
        })
    }

    /// One of the built-in scenes (`hall`, `office`).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let scene = rooms::builtin_scene(name)
            .map_err(|e| py_err(anyhow::Error::from(e).context("cannot load the scene")))?;
        Ok(Self {
            scene,
            name: name.to_string(),
        })
    }

    /// The file or built-in name it was loaded from.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Triangles, float32 `[n, 3, 3]` (triangle, vertex, xyz), metres.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let flat: Vec<f32> = self
            .scene
            .triangles
            .iter()
            .flat_map(|t| t.iter().flat_map(|v| v.to_array()))
            .collect();
        Array3::from_shape_vec((self.scene.triangles.len(), 3, 3), flat)
            .expect("3 x 3 floats per triangle")
            .into_pyarray(py)
    }

    /// Material index of each triangle, uint32 `[n]` (into `materials`).
    #[getter]
    fn triangle_material<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.scene.triangle_material.clone().into_pyarray(py)
    }

    /// Object index of each triangle, uint32 `[n]` (into `objects`).
    #[getter]
    fn triangle_object<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.scene.triangle_object.clone().into_pyarray(py)
    }

    /// Material names as written in the scene file.
    #[getter]
    fn materials(&self) -> Vec<String> {
        self.scene
            .materials
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }

    /// Each material's radio model (ITU type or explicit permittivity), as text.
    #[getter]
    fn material_kinds(&self) -> Vec<String> {
        self.scene
            .materials
            .iter()
            .map(|m| format!("{:?}", m.kind))
            .collect()
    }

    /// Slab thickness of each material, float64 `[m]`, metres.
    #[getter]
    fn material_thickness_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.scene
            .materials
            .iter()
            .map(|m| m.thickness_m)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Object (node) names.
    #[getter]
    fn objects(&self) -> Vec<String> {
        self.scene.objects.clone()
    }

    fn __len__(&self) -> usize {
        self.scene.triangles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}: {} triangles, {} materials)",
            self.name,
            self.scene.triangles.len(),
            self.scene.materials.len()
        )
    }
}

// ---------------------------------------------------------------------------------------
// Antennas
// ---------------------------------------------------------------------------------------

/// `(c_theta, c_phi)` arrays of [`PyAntenna::field`].
type FieldPair<'py> = (
    Bound<'py, PyArrayDyn<Complex64>>,
    Bound<'py, PyArrayDyn<Complex64>>,
);

/// An antenna pattern at one frequency, upright or tilted to the axis `e(alpha, beta)`.
#[pyclass(name = "Antenna", module = "anteumbler", frozen)]
pub struct PyAntenna {
    antenna: antennas::Antenna,
    name: String,
    freq_hz: f64,
}

#[pymethods]
impl PyAntenna {
    /// Far-field components `(c_theta, c_phi)`, complex128 arrays of the broadcast shape of
    /// `theta_rad` and `phi_rad`, in the antenna's local frame (theta from its axis,
    /// `theta` in [0, pi]).
    fn field<'py>(
        &self,
        py: Python<'py>,
        theta_rad: &Bound<'py, PyAny>,
        phi_rad: &Bound<'py, PyAny>,
    ) -> PyResult<FieldPair<'py>> {
        let np = py.import("numpy")?;
        let pair = np.call_method1("broadcast_arrays", (theta_rad, phi_rad))?;
        let theta: PyReadonlyArrayDyn<f64> = f64_array(py, &pair.get_item(0)?)?;
        let phi: PyReadonlyArrayDyn<f64> = f64_array(py, &pair.get_item(1)?)?;
        let (theta, phi) = (theta.as_array(), phi.as_array());
        let mut ct = ArrayD::<Complex64>::zeros(theta.shape());
        let mut cp = ArrayD::<Complex64>::zeros(theta.shape());
        for (((t, p), a), b) in theta
            .iter()
            .zip(phi.iter())
            .zip(ct.iter_mut())
            .zip(cp.iter_mut())
        {
            if !(t.is_finite() && p.is_finite()) {
                return Err(bad(format!("field: non-finite angle (theta {t}, phi {p})")));
            }
            (*a, *b) = self.antenna.pattern.field_local(*t, *p);
        }
        Ok((ct.into_pyarray(py), cp.into_pyarray(py)))
    }

    /// The same pattern tilted to the axis `e(alpha, beta)` (degrees).
    fn tilted(&self, alpha_deg: f64, beta_deg: f64) -> PyResult<Self> {
        if !(0.0..=180.0).contains(&alpha_deg) || !beta_deg.is_finite() {
            return Err(bad(format!(
                "tilt: alpha {alpha_deg} deg is outside [0, 180]"
            )));
        }
        Ok(Self {
            antenna: self
                .antenna
                .clone()
                .with_tilt(alpha_deg.to_radians(), beta_deg.to_radians()),
            name: self.name.clone(),
            freq_hz: self.freq_hz,
        })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    #[getter]
    fn freq_hz(&self) -> f64 {
        self.freq_hz
    }

    fn __repr__(&self) -> String {
        format!("Antenna({:?}, freq_hz={})", self.name, self.freq_hz)
    }
}

/// A built-in antenna (`isotropic`, `short_dipole`, `half_wave_dipole`, ...) or a pattern
/// file, at `freq_hz`.
#[pyfunction]
#[pyo3(signature = (name, freq_hz = 5.19e9))]
fn antenna(name: &str, freq_hz: f64) -> PyResult<PyAntenna> {
    if !(freq_hz.is_finite() && freq_hz > 0.0) {
        return Err(bad(format!(
            "freq_hz: {freq_hz} is not a positive frequency"
        )));
    }
    let antenna = antennas::resolve(name, freq_hz).map_err(py_err)?;
    Ok(PyAntenna {
        antenna,
        name: name.to_string(),
        freq_hz,
    })
}

fn tilted_antenna(
    what: &str,
    name: &str,
    tilt_deg: (f64, f64),
    freq_hz: f64,
) -> PyResult<antennas::Antenna> {
    let (alpha_deg, beta_deg) = tilt_deg;
    if !(alpha_deg.is_finite() && beta_deg.is_finite()) {
        return Err(bad(format!(
            "{what}_tilt_deg: ({alpha_deg}, {beta_deg}) is not finite"
        )));
    }
    if !(0.0..=180.0).contains(&alpha_deg) {
        return Err(bad(format!(
            "{what}_tilt_deg: alpha {alpha_deg} deg is outside [0, 180]"
        )));
    }
    let ant = antennas::resolve(name, freq_hz)
        .map_err(|e| py_err(anyhow::Error::from(e).context(format!("{what}_antenna {name}"))))?;
    Ok(ant.with_tilt(alpha_deg.to_radians(), beta_deg.to_radians()))
}

// ---------------------------------------------------------------------------------------
// Paths
// ---------------------------------------------------------------------------------------

/// Interaction codes of `Paths.interaction_codes` (-1: no interaction at that depth).
const REFLECTION: i8 = 0;
const TRANSMISSION: i8 = 1;
const DIFFRACTION: i8 = 2;
const DIFFUSE: i8 = 3;

/// The exact paths of one link and the antennas they were weighted with.
#[pyclass(name = "Paths", module = "anteumbler", frozen)]
pub struct PyPaths {
    paths: rt::Paths,
    tx: antennas::Antenna,
    rx: antennas::Antenna,
    freq_hz: f64,
}

#[pymethods]
impl PyPaths {
    /// Propagation delays, float64 `[n]`, seconds.
    #[getter]
    fn delay_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.paths
            .paths
            .iter()
            .map(|p| p.delay_s)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Complex path coefficients with both antennas' patterns, complex128 `[n]` (as
    /// `anteumbler paths --json`'s `a_re`, `a_im`).
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        self.paths.coefficients(&self.tx, &self.rx).into_pyarray(py)
    }

    /// `10 log10 |a|^2` per path, float64 `[n]`, dB.
    #[getter]
    fn gain_db<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.paths
            .coefficients(&self.tx, &self.rx)
            .iter()
            .map(|a| 10.0 * a.norm_sqr().log10())
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Interaction names per path (`reflection`, `transmission`, `diffraction`, `diffuse`), from the
    /// transmitter; empty for the LoS.
    #[getter]
    fn interactions(&self) -> Vec<Vec<&'static str>> {
        self.paths
            .paths
            .iter()
            .map(|p| p.interactions.iter().map(|i| i.name()).collect())
            .collect()
    }

    /// Interaction codes, int8 `[n, depth]`: 0 reflection, 1 transmission, 2 diffraction,
    /// 3 diffuse, -1 past the path's last interaction.
    #[getter]
    fn interaction_codes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i8>> {
        let depth = self.depth();
        let mut out = Array2::<i8>::from_elem((self.paths.len(), depth), -1);
        for (i, p) in self.paths.paths.iter().enumerate() {
            for (j, k) in p.interactions.iter().enumerate() {
                out[[i, j]] = match k {
                    rt::Interaction::Reflection => REFLECTION,
                    rt::Interaction::Transmission => TRANSMISSION,
                    rt::Interaction::Diffraction => DIFFRACTION,
                    rt::Interaction::Diffuse => DIFFUSE,
                };
            }
        }
        out.into_pyarray(py)
    }

    /// Interaction points, float64 `[n, depth, 3]` (world frame, metres), NaN past the
    /// path's last interaction.
    #[getter]
    fn vertices_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let depth = self.depth();
        let mut out = Array3::<f64>::from_elem((self.paths.len(), depth, 3), f64::NAN);
        for (i, p) in self.paths.paths.iter().enumerate() {
            for (j, v) in p.vertices_m.iter().enumerate() {
                for (c, x) in v.to_array().into_iter().enumerate() {
                    out[[i, j, c]] = x;
                }
            }
        }
        out.into_pyarray(py)
    }

    /// Interactions per path, int64 `[n]`.
    #[getter]
    fn num_interactions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.paths
            .paths
            .iter()
            .map(|p| p.interactions.len() as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Scene material index of each vertex, int64 `[n, depth]`, -1 past the last one.
    #[getter]
    fn materials<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let depth = self.depth();
        let mut out = Array2::<i64>::from_elem((self.paths.len(), depth), -1);
        for (i, p) in self.paths.paths.iter().enumerate() {
            for (j, &m) in p.materials.iter().enumerate() {
                out[[i, j]] = i64::from(m);
            }
        }
        out.into_pyarray(py)
    }

    /// The trace frequency, Hz.
    #[getter]
    fn frequency_hz(&self) -> f64 {
        self.freq_hz
    }

    /// Incoherent path gain `10 log10 sum |a|^2`, dB.
    #[getter]
    fn path_gain_db(&self) -> f64 {
        self.paths.path_gain_db(&self.tx, &self.rx)
    }

    /// Coherent gain `10 log10 |sum a|^2` at the antennas' phase centres, dB.
    #[getter]
    fn coherent_gain_db(&self) -> f64 {
        self.paths.coherent_gain_db(&self.tx, &self.rx)
    }

    /// The channel frequency response `H(f) = sum_i a_i exp(-j 2 pi f tau_i)` at
    /// `freqs_hz`, complex128 of its shape.
    #[allow(non_snake_case)]
    fn H<'py>(
        &self,
        py: Python<'py>,
        freqs_hz: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<Complex64>>> {
        let f = f64_array(py, freqs_hz)?;
        let f = f.as_array();
        if let Some(bad_f) = f.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(bad(format!(
                "freqs_hz: {bad_f} is not a positive frequency"
            )));
        }
        let shape = f.shape().to_vec();
        let flat: Vec<f64> = f.iter().copied().collect();
        let h = py.allow_threads(|| self.paths.cfr(&self.tx, &self.rx, &flat));
        Ok(ArrayD::from_shape_vec(shape, h)
            .expect("one value per frequency")
            .into_pyarray(py))
    }

    fn __len__(&self) -> usize {
        self.paths.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Paths({} paths at {} Hz, path gain {:.2} dB)",
            self.paths.len(),
            self.freq_hz,
            self.path_gain_db()
        )
    }
}

impl PyPaths {
    fn depth(&self) -> usize {
        self.paths
            .paths
            .iter()
            .map(|p| p.interactions.len())
            .max()
            .unwrap_or(0)
    }
}

/// Traces one link of `scene` and returns its exact paths (`anteumbler paths`, same options
/// and defaults): LoS, reflections, transmissions and, with `diffraction`, UTD edge
/// diffraction. `sort`: `"delay"` (the first to arrive first) or `"gain"` (the strongest
/// first), as the command's `--sort`.
#[pyfunction]
#[pyo3(signature = (
    scene, tx, rx, *, freq_hz = rt::DEFAULT_FREQ_HZ, max_depth = 3, samples = None,
    tx_antenna = "half_wave_dipole", tx_tilt_deg = (0.0, 0.0),
    rx_antenna = "half_wave_dipole", rx_tilt_deg = (0.0, 0.0),
    transmission = true, diffraction = false, max_edges = 2, diffraction_depth = None,
    diffuse = false, diffuse_rays = rt::DEFAULT_DIFFUSE_RAYS, sort = "delay"
), text_signature = "(scene, tx, rx, *, freq_hz=5.19e9, max_depth=3, samples=None, \
    tx_antenna='half_wave_dipole', tx_tilt_deg=(0.0, 0.0), rx_antenna='half_wave_dipole', \
    rx_tilt_deg=(0.0, 0.0), transmission=True, diffraction=False, max_edges=2, \
    diffraction_depth=None, diffuse=False, diffuse_rays=20000, sort='delay')")]
fn paths(
    py: Python<'_>,
    scene: &PyScene,
    tx: [f64; 3],
    rx: [f64; 3],
    freq_hz: f64,
    max_depth: u32,
    samples: Option<usize>,
    tx_antenna: &str,
    tx_tilt_deg: (f64, f64),
    rx_antenna: &str,
    rx_tilt_deg: (f64, f64),
    transmission: bool,
    diffraction: bool,
    max_edges: u32,
    diffraction_depth: Option<u32>,
    diffuse: bool,
    diffuse_rays: usize,
    sort: &str,
) -> PyResult<PyPaths> {
    if !matches!(sort, "delay" | "gain") {
        return Err(bad(format!("sort: `{sort}` (expected delay or gain)")));
    }
    let tx_m = position("tx", tx)?;
    let rx_m = position("rx", rx)?;
    let params = trace_params(
        rt::TraceParams::builder()
            .freq_hz(freq_hz)
            .max_depth(max_depth)
            .transmission(transmission),
        samples.map(|n| (n, true)),
        diffraction,
        max_edges,
        diffraction_depth,
        diffuse.then_some(diffuse_rays),
    )?;
    let tx_ant = tilted_antenna("tx", tx_antenna, tx_tilt_deg, freq_hz)?;
    let rx_ant = tilted_antenna("rx", rx_antenna, rx_tilt_deg, freq_hz)?;
    let mut paths = py
        .allow_threads(|| -> anyhow::Result<rt::Paths> {
            let tracer = rt::Tracer::new(&scene.scene)?;
            Ok(tracer.trace(tx_m, rx_m, &params)?)
        })
        .map_err(py_err)?;
    // Stable sorts: ties keep the tracer's order, as the command's table.
    if sort == "gain" {
        let a = paths.coefficients(&tx_ant, &rx_ant);
        let mut keyed: Vec<(f64, rt::Path)> = a
            .iter()
            .map(|c| c.norm_sqr())
            .zip(std::mem::take(&mut paths.paths))
            .collect();
        keyed.sort_by(|x, y| y.0.total_cmp(&x.0));
        paths.paths = keyed.into_iter().map(|(_, p)| p).collect();
    } else {
        paths.paths.sort_by(|x, y| x.delay_s.total_cmp(&y.delay_s));
    }
    Ok(PyPaths {
        paths,
        tx: tx_ant,
        rx: rx_ant,
        freq_hz: params.freq_hz,
    })
}

/// Trace parameters from the keyword options shared by `paths`, `radiomap` and `csi`
/// (the command line's `Mechanisms`). `rays`: (count, force the ray search);
/// `diffuse_rays`: diffuse scattering's rays, `None` without it.
fn trace_params(
    builder: rt::TraceParamsBuilder,
    rays: Option<(usize, bool)>,
    diffraction: bool,
    max_edges: u32,
    diffraction_depth: Option<u32>,
    diffuse_rays: Option<usize>,
) -> PyResult<rt::TraceParams> {
    if diffraction && !(1..=2).contains(&max_edges) {
        return Err(bad(format!("max_edges: {max_edges} (expected 1 or 2)")));
    }
    if diffuse_rays == Some(0) {
        return Err(bad("diffuse_rays: must be at least 1".into()));
    }
    let mut b = builder
        .max_edges(if diffraction { max_edges } else { 0 })
        .diffuse_rays(diffuse_rays.unwrap_or(0));
    if let Some(d) = diffraction_depth {
        b = b.diffraction_depth(d);
    }
    if let Some((n, force)) = rays {
        b = b.num_rays(n);
        if force {
            b = b.search(rt::CandidateSearch::Rays);
        }
    }
    b.build().map_err(py_err)
}

// ---------------------------------------------------------------------------------------
// Radio maps
// ---------------------------------------------------------------------------------------

/// Received power over a horizontal grid.
#[pyclass(name = "RadioMap", module = "anteumbler", frozen)]
pub struct PyRadioMap {
    grid: estimator::experiments::RadioMapGrid,
}

#[pymethods]
impl PyRadioMap {
    /// Cell centres along x, float64 `[nx]`, metres.
    #[getter]
    fn x_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.grid.x_m.clone().into_pyarray(py)
    }

    /// Cell centres along y, float64 `[ny]`, metres.
    #[getter]
    fn y_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.grid.y_m.clone().into_pyarray(py)
    }

    /// Received power, float64 `[ny, nx]` (`power_dbm[iy, ix]`), dBm; NaN on surfaces and
    /// inside closed obstacles.
    #[getter]
    fn power_dbm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_vec(
            (self.grid.y_m.len(), self.grid.x_m.len()),
            self.grid.power_dbm.clone(),
        )
        .expect("one value per cell")
        .into_pyarray(py)
    }

    /// The transmitting antenna's element centre, float64 `[3]`, metres.
    #[getter]
    fn tx_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.grid.tx_m.to_array().to_vec()).into_pyarray(py)
    }

    #[getter]
    fn height_m(&self) -> f64 {
        self.grid.height_m
    }

    #[getter]
    fn freq_hz(&self) -> f64 {
        self.grid.freq_hz
    }
}

/// The received power from antenna `antenna` (from 1) of AP `ap` of `scenario` (built-in
/// name or scenario TOML) over `cell_m` cells at `height_m` (default: the AP's height), as
/// `anteumbler radiomap` draws it.
#[pyfunction]
#[pyo3(signature = (
    scenario, ap, *, antenna = 1, band = "5g40", height_m = None, cell_m = 0.25,
    diffraction = false, max_edges = 2, diffraction_depth = None, diffuse = false,
    diffuse_rays = rt::DEFAULT_DIFFUSE_RAYS, coupling = true
))]
fn radiomap(
    py: Python<'_>,
    scenario: &str,
    ap: &str,
    antenna: usize,
    band: &str,
    height_m: Option<f64>,
    cell_m: f64,
    diffraction: bool,
    max_edges: u32,
    diffraction_depth: Option<u32>,
    diffuse: bool,
    diffuse_rays: usize,
    coupling: bool,
) -> PyResult<PyRadioMap> {
    if antenna == 0 {
        return Err(bad("antenna: counts from 1".into()));
    }
    let scenario = rooms::scenario::Scenario::from_arg(scenario).map_err(py_err)?;
    let height = match height_m {
        Some(h) => h,
        None => scenario
            .ap_by_id(ap)
            .map(|a| a.position_m[2])
            .ok_or_else(|| {
                let ids: Vec<&str> = scenario.ap.iter().map(|a| a.id.as_str()).collect();
                bad(format!(
                    "AP {ap} is not in scenario {} (APs: {})",
                    scenario.name,
                    ids.join(", ")
                ))
            })?,
    };
    let trace = trace_params(
        rt::TraceParams::builder().max_depth(estimator::experiments::EVAL_MAX_DEPTH),
        Some((estimator::experiments::FULL_RAYS, false)),
        diffraction,
        max_edges,
        diffraction_depth,
        diffuse.then_some(diffuse_rays),
    )?;
    // As `anteumbler radiomap --no-coupling`: `coupling = False` gives the AP's antennas
    // their isolated patterns.
    let mut hw = estimator::hardware::HardwareConfig::paper();
    hw.coupling.enabled = coupling;
    let grid = py
        .allow_threads(|| -> anyhow::Result<_> {
            let bench = estimator::experiments::Bench::new(scenario, trace)?;
            Ok(estimator::experiments::radio_map_grid(
                &bench,
                &hw,
                band,
                ap,
                antenna - 1,
                height,
                cell_m,
            )?)
        })
        .map_err(py_err)?;
    Ok(PyRadioMap { grid })
}

// ---------------------------------------------------------------------------------------
// CSI captures
// ---------------------------------------------------------------------------------------

/// CSI packets as arrays: `csi` complex128 `[packets, ntx, nrx, 30]` and the per-packet
/// fields of the Linux 802.11n CSI Tool's records. A capture from [`csi`] also knows its
/// motor states (`states_rad`, `packets_per_state`).
#[pyclass(name = "Capture", module = "anteumbler", frozen)]
pub struct PyCapture {
    packets: Vec<CsiPacket>,
    states_rad: Option<Vec<f64>>,
    packets_per_state: Option<usize>,
}

#[pymethods]
impl PyCapture {
    /// A capture from arrays (e.g. recorded elsewhere): `csi` complex `[packets, ntx, nrx,
    /// 30]`; the other fields per packet (defaults: zeros, `noise_dbm` -127 "not recorded",
    /// `antenna_sel` the identity permutation).
    #[new]
    #[pyo3(signature = (
        csi, *, timestamp_low = None, bfee_count = None, rssi = None, noise_dbm = None,
        agc = None, antenna_sel = None, fake_rate_n_flags = None, states_rad = None,
        packets_per_state = None
    ))]
    fn new(
        py: Python<'_>,
        csi: &Bound<'_, PyAny>,
        timestamp_low: Option<Vec<u32>>,
        bfee_count: Option<Vec<u16>>,
        rssi: Option<Vec<[u8; 3]>>,
        noise_dbm: Option<Vec<i8>>,
        agc: Option<Vec<u8>>,
        antenna_sel: Option<Vec<u8>>,
        fake_rate_n_flags: Option<Vec<u16>>,
        states_rad: Option<Vec<f64>>,
        packets_per_state: Option<usize>,
    ) -> PyResult<Self> {
        let np = py.import("numpy")?;
        let arr: PyReadonlyArrayDyn<Complex64> =
            np.call_method1("asarray", (csi, "complex128"))?.extract()?;
        let a = arr.as_array();
        let shape = a.shape().to_vec();
        if shape.len() != 4
            || shape[3] != SUBCARRIERS
            || !(1..=3).contains(&shape[1])
            || !(1..=3).contains(&shape[2])
        {
            return Err(bad(format!(
                "csi: shape {shape:?}, expected [packets, ntx (1-3), nrx (1-3), {SUBCARRIERS}]"
            )));
        }
        let n = shape[0];
        let check = |name: &str, len: Option<usize>| -> PyResult<()> {
            match len {
                Some(l) if l != n => Err(bad(format!("{name}: {l} values for {n} packets"))),
                _ => Ok(()),
            }
        };
        check("timestamp_low", timestamp_low.as_ref().map(Vec::len))?;
        check("bfee_count", bfee_count.as_ref().map(Vec::len))?;
        check("rssi", rssi.as_ref().map(Vec::len))?;
        check("noise_dbm", noise_dbm.as_ref().map(Vec::len))?;
        check("agc", agc.as_ref().map(Vec::len))?;
        check("antenna_sel", antenna_sel.as_ref().map(Vec::len))?;
        check(
            "fake_rate_n_flags",
            fake_rate_n_flags.as_ref().map(Vec::len),
        )?;
        if let Some(v) = a.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(bad(format!("csi: non-finite value {v}")));
        }
        let flat: Vec<Complex64> = a.iter().copied().collect();
        let per = shape[1] * shape[2] * SUBCARRIERS;
        let packets = (0..n)
            .map(|i| CsiPacket {
                timestamp_low: timestamp_low.as_ref().map_or(0, |v| v[i]),
                bfee_count: bfee_count.as_ref().map_or(0, |v| v[i]),
                n_rx: shape[2] as u8,
                n_tx: shape[1] as u8,
                rssi: rssi.as_ref().map_or([0; 3], |v| v[i]),
                noise_dbm: noise_dbm.as_ref().map_or(-127, |v| v[i]),
                agc: agc.as_ref().map_or(0, |v| v[i]),
                // perm = (0, 1, 2): chain i on antenna i.
                antenna_sel: antenna_sel.as_ref().map_or(0b10_01_00, |v| v[i]),
                fake_rate_n_flags: fake_rate_n_flags.as_ref().map_or(0, |v| v[i]),
                csi: flat[i * per..(i + 1) * per].to_vec(),
            })
            .collect();
        Ok(Self {
            packets,
            states_rad,
            packets_per_state,
        })
    }

    /// CSI, complex128 `[packets, ntx, nrx, 30]` (the NIC's raw values).
    #[getter]
    fn csi<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray4<Complex64>>> {
        let Some(first) = self.packets.first() else {
            return Ok(Array4::<Complex64>::zeros((0, 1, 1, SUBCARRIERS)).into_pyarray(py));
        };
        let (ntx, nrx) = (first.n_tx as usize, first.n_rx as usize);
        if let Some(i) = self
            .packets
            .iter()
            .position(|p| p.n_tx as usize != ntx || p.n_rx as usize != nrx)
        {
            return Err(bad(format!(
                "csi: packet {i} has {} x {} chains, packet 0 {ntx} x {nrx}: no common array",
                self.packets[i].n_tx, self.packets[i].n_rx
            )));
        }
        let flat: Vec<Complex64> = self
            .packets
            .iter()
            .flat_map(|p| p.csi.iter().copied())
            .collect();
        Ok(
            Array4::from_shape_vec((self.packets.len(), ntx, nrx, SUBCARRIERS), flat)
                .expect("ntx x nrx x 30 values per packet")
                .into_pyarray(py),
        )
    }

    /// uint32 `[packets]`: low 32 bits of the NIC's 1 MHz clock.
    #[getter]
    fn timestamp_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.packets
            .iter()
            .map(|p| p.timestamp_low)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// uint16 `[packets]`.
    #[getter]
    fn bfee_count<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u16>> {
        self.packets
            .iter()
            .map(|p| p.bfee_count)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// uint8 `[packets, 3]`: per-chain RSSI, dB above the AGC reference (0: no reading).
    #[getter]
    fn rssi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let flat: Vec<u8> = self.packets.iter().flat_map(|p| p.rssi).collect();
        Array2::from_shape_vec((self.packets.len(), 3), flat)
            .expect("3 values per packet")
            .into_pyarray(py)
    }

    /// int8 `[packets]`: noise floor, dBm (-127: not recorded).
    #[getter]
    fn noise_dbm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        self.packets
            .iter()
            .map(|p| p.noise_dbm)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// uint8 `[packets]`.
    #[getter]
    fn agc<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        self.packets
            .iter()
            .map(|p| p.agc)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// uint8 `[packets]`: the raw `antenna_sel` byte.
    #[getter]
    fn antenna_sel<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        self.packets
            .iter()
            .map(|p| p.antenna_sel)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// uint16 `[packets]`.
    #[getter]
    fn fake_rate_n_flags<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u16>> {
        self.packets
            .iter()
            .map(|p| p.fake_rate_n_flags)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Nominal motor angle of each state, float64 `[states]`, radians (`None` when unknown,
    /// e.g. read from a .dat file).
    #[getter]
    fn states_rad<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.states_rad.clone().map(|s| s.into_pyarray(py))
    }

    /// Packets per motor state (`None` when unknown).
    #[getter]
    fn packets_per_state(&self) -> Option<usize> {
        self.packets_per_state
    }

    fn __len__(&self) -> usize {
        self.packets.len()
    }

    fn __repr__(&self) -> String {
        let (ntx, nrx) = self.packets.first().map_or((0, 0), |p| (p.n_tx, p.n_rx));
        format!(
            "Capture({} packets, {ntx} x {nrx} chains)",
            self.packets.len()
        )
    }
}

/// Simulates one plane's scan of AP `ap` (every motor state) as `anteumbler csi` does, and
/// returns its packets; with `out`, also writes them as a CSI Tool `.dat` file. `offset_m`
/// displaces the robot by (dx, dy, dz) m in its own frame (x towards the AP, y left, z up),
/// as `--offset-m`: one of a plane's nearby positions.
#[pyfunction]
#[pyo3(signature = (
    scenario, ap, plane_deg, *, band = "5g40", distance_m = None, seed = 0, hardware = None,
    max_depth = 3, samples = 100_000, people = true, diffraction = false, max_edges = 2,
    diffraction_depth = None, diffuse = false, diffuse_rays = rt::DEFAULT_DIFFUSE_RAYS,
    offset_m = None, out = None, coupling = true
))]
fn csi(
    py: Python<'_>,
    scenario: &str,
    ap: &str,
    plane_deg: f64,
    band: &str,
    distance_m: Option<f64>,
    seed: u64,
    hardware: Option<PathBuf>,
    max_depth: u32,
    samples: usize,
    people: bool,
    diffraction: bool,
    max_edges: u32,
    diffraction_depth: Option<u32>,
    diffuse: bool,
    diffuse_rays: usize,
    offset_m: Option<[f64; 3]>,
    out: Option<PathBuf>,
    coupling: bool,
) -> PyResult<PyCapture> {
    use estimator::platform::{scan_item, simulate_plane_scan, PlaneScanRequest};
    let offset_m = position("offset_m", offset_m.unwrap_or([0.0; 3]))?;
    let scenario = rooms::scenario::Scenario::from_arg(scenario).map_err(py_err)?;
    let mut hw = match &hardware {
        Some(p) => estimator::hardware::HardwareConfig::load(p).map_err(py_err)?,
        None => estimator::hardware::HardwareConfig::paper(),
    };
    // As `anteumbler csi --no-coupling`: `coupling = False` gives the isolated patterns.
    if !coupling {
        hw.coupling.enabled = false;
    }
    let trace = trace_params(
        rt::TraceParams::builder().max_depth(max_depth),
        Some((samples, false)),
        diffraction,
        max_edges,
        diffraction_depth,
        diffuse.then_some(diffuse_rays),
    )?;
    let scan = py
        .allow_threads(|| -> anyhow::Result<_> {
            let req = PlaneScanRequest {
                scenario: &scenario,
                ap_id: ap,
                hw: &hw,
                band,
                plane_azimuth_rad: plane_deg.to_radians(),
                distance_m,
                trace,
                seed,
                experiment: 0,
                item: scan_item(ap, plane_deg.to_radians(), distance_m.unwrap_or(0.0)),
                people,
                offset_m,
            };
            let result = simulate_plane_scan(&req)?;
            if let Some(path) = &out {
                use anyhow::Context as _;
                estimator::dat::write_dat(path, &result.scan.packets)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            Ok(result.scan)
        })
        .map_err(py_err)?;
    Ok(PyCapture {
        packets: scan.packets,
        states_rad: Some(scan.motor_angles_rad),
        packets_per_state: Some(scan.packets_per_state),
    })
}

/// Reads a Linux 802.11n CSI Tool log (`.dat`).
#[pyfunction]
fn read_dat(py: Python<'_>, path: PathBuf) -> PyResult<PyCapture> {
    let packets = py
        .allow_threads(|| estimator::dat::read_dat(&path))
        .map_err(py_err)?;
    Ok(PyCapture {
        packets,
        states_rad: None,
        packets_per_state: None,
    })
}

/// Writes `capture` as a Linux 802.11n CSI Tool log (`.dat`; CSI is stored as signed
/// 8-bit integers, as the NIC reports it), atomically.
#[pyfunction]
fn write_dat(py: Python<'_>, path: PathBuf, capture: &PyCapture) -> PyResult<()> {
    py.allow_threads(|| estimator::dat::write_dat(&path, &capture.packets))
        .map_err(py_err)
}

// ---------------------------------------------------------------------------------------
// The pipeline
// ---------------------------------------------------------------------------------------

fn axis_dict<'py>(
    py: Python<'py>,
    e: &Result<AxisEstimate, PipelineError>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match e {
        Ok(e) => {
            d.set_item("alpha_deg", e.alpha_rad.to_degrees())?;
            d.set_item("beta_deg", e.beta_rad.to_degrees())?;
            d.set_item("axis", vec![e.axis.x, e.axis.y, e.axis.z].into_pyarray(py))?;
            d.set_item("conditioning", e.conditioning)?;
        }
        Err(e) => d.set_item("error", e.to_string())?,
    }
    Ok(d)
}

fn plane_dict<'py>(py: Python<'py>, p: &PlaneResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("azimuth_deg", p.plane_azimuth_rad.to_degrees())?;
    d.set_item("nlos", p.is_nlos())?;
    d.set_item("rho_db", p.nlos.as_ref().map(|c| c.rho_db))?;
    d.set_item(
        "projection_deg",
        p.fit.map(|f| f.projection_rad.to_degrees()),
    )?;
    d.set_item(
        "subcarrier_projection_deg",
        p.subcarrier_projection_rad.map(f64::to_degrees),
    )?;
    d.set_item("contrast", p.fit.map(|f| f.contrast))?;
    d.set_item(
        "argmax_projection_deg",
        p.argmax_projection_rad.map(f64::to_degrees),
    )?;
    d.set_item("ratios", p.ratios.clone().into_pyarray(py))?;
    Ok(d)
}

fn antenna_dict<'py>(py: Python<'py>, a: &AntennaEstimate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tx", a.tx)?;
    let (alpha, beta) = match &a.fitted {
        Ok(e) => (
            Some(e.alpha_rad.to_degrees()),
            Some(e.beta_rad.to_degrees()),
        ),
        Err(_) => (None, None),
    };
    d.set_item("alpha_deg", alpha)?;
    d.set_item("beta_deg", beta)?;
    d.set_item("nlos", a.nlos)?;
    d.set_item("sigma_deg", a.fitted_sd_rad.map(f64::to_degrees))?;
    d.set_item("planes_used", a.planes_used)?;
    d.set_item("fitted", axis_dict(py, &a.fitted)?)?;
    d.set_item("paper_argmax", axis_dict(py, &a.argmax)?)?;
    let planes = PyList::empty(py);
    for p in &a.planes {
        planes.append(plane_dict(py, p)?)?;
    }
    d.set_item("planes", planes)?;
    d.set_item("plane_of", a.plane_of.clone())?;
    Ok(d)
}

/// Estimates the AP antennas' orientations from the `.dat` captures a plan (TOML) names,
/// as `anteumbler estimate --plan` does: one dict per AP antenna (`alpha_deg`, `beta_deg`,
/// `fitted`, `paper_argmax`, `planes`, ...).
#[pyfunction]
fn estimate(py: Python<'_>, plan: PathBuf) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let estimates = py
        .allow_threads(|| -> anyhow::Result<_> {
            use anyhow::Context as _;
            let loaded = estimator::plan::LoadedPlan::load(&plan)?;
            loaded
                .estimate_with(|p| estimator::dat::read_dat(p))
                .with_context(|| format!("estimate --plan {}", plan.display()))
        })
        .map_err(py_err)?;
    estimates.iter().map(|a| antenna_dict(py, a)).collect()
}

/// Stage 1 on a capture: the mean power ratio `|H_rotating|^2 / |H_fixed|^2` of AP antenna
/// `tx` per motor state (chains 0-based), float64 `[states]`; `packets_per_state` defaults
/// to the capture's.
#[pyfunction]
#[pyo3(signature = (capture, tx, *, rotating_rx = 0, fixed_rx = 1, packets_per_state = None))]
fn state_power_ratios<'py>(
    py: Python<'py>,
    capture: &PyCapture,
    tx: usize,
    rotating_rx: usize,
    fixed_rx: usize,
    packets_per_state: Option<usize>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let pps = packets_per_state
        .or(capture.packets_per_state)
        .ok_or_else(|| bad("packets_per_state: not known for this capture, give it".into()))?;
    let chains = estimator::pipeline::filter::Chains {
        tx,
        rotating_rx,
        fixed_rx,
    };
    let r = py
        .allow_threads(|| {
            estimator::pipeline::filter::state_power_ratios(&capture.packets, chains, pps)
        })
        .map_err(py_err)?;
    Ok(r.into_pyarray(py))
}

/// Stage 2: fits `c0 + c1 cos 2a + c2 sin 2a` to `power` over the motor states
/// `states_rad` (radians); returns `projection_rad` (in [-pi/2, pi/2)), `c0`, `c1`, `c2`,
/// `contrast`, `residual_rel`, `projection_sd_rad`.
#[pyfunction]
fn fit_projection<'py>(
    py: Python<'py>,
    states_rad: Vec<f64>,
    power: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let f = estimator::pipeline::projection::fit_projection(&states_rad, &power).map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("projection_rad", f.projection_rad)?;
    d.set_item("c0", f.c0)?;
    d.set_item("c1", f.c1)?;
    d.set_item("c2", f.c2)?;
    d.set_item("contrast", f.contrast)?;
    d.set_item("residual_rel", f.residual_rel)?;
    d.set_item("projection_sd_rad", f.projection_sd_rad)?;
    Ok(d)
}

/// Stage 3: the antenna axis from the projection angles `projection_rad` seen in vertical
/// planes at azimuths `plane_azimuth_rad` (weighted least squares; `weight` defaults to
/// ones); returns `axis` (unit, canonical sign), `alpha_rad`, `beta_rad`, `conditioning`.
#[pyfunction]
#[pyo3(signature = (plane_azimuth_rad, projection_rad, weight = None))]
fn intersect_planes<'py>(
    py: Python<'py>,
    plane_azimuth_rad: Vec<f64>,
    projection_rad: Vec<f64>,
    weight: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    use estimator::pipeline::orientation::PlaneObservation;
    let n = plane_azimuth_rad.len();
    if projection_rad.len() != n || weight.as_ref().is_some_and(|w| w.len() != n) {
        return Err(bad(format!(
            "intersect_planes: {n} plane azimuths, {} projections{}",
            projection_rad.len(),
            weight
                .as_ref()
                .map_or(String::new(), |w| format!(", {} weights", w.len()))
        )));
    }
    let obs: Vec<PlaneObservation> = (0..n)
        .map(|i| PlaneObservation {
            plane_azimuth_rad: plane_azimuth_rad[i],
            projection_rad: projection_rad[i],
            weight: weight.as_ref().map_or(1.0, |w| w[i]),
        })
        .collect();
    let e = estimator::pipeline::orientation::intersect_planes(&obs).map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("axis", vec![e.axis.x, e.axis.y, e.axis.z].into_pyarray(py))?;
    d.set_item("alpha_rad", e.alpha_rad)?;
    d.set_item("beta_rad", e.beta_rad)?;
    d.set_item("conditioning", e.conditioning)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// Evaluations
// ---------------------------------------------------------------------------------------

fn settings(
    scenario: &str,
    hardware: Option<PathBuf>,
    seed: u64,
    quick: bool,
    repeats: Option<usize>,
    packets_per_state: Option<usize>,
    max_edges: u32,
    only: Vec<String>,
    side_by_side: Option<Vec<String>>,
    box_study: bool,
    coupling: bool,
) -> PyResult<reports::sweep::Settings> {
    if max_edges > 2 {
        return Err(bad(format!("max_edges: {max_edges} (expected 0, 1 or 2)")));
    }
    let defaults = reports::sweep::Settings::default();
    Ok(reports::sweep::Settings {
        scenario: scenario.to_string(),
        hardware,
        seed,
        quick,
        repeats,
        packets_per_state,
        max_edges,
        only,
        side_by_side: side_by_side.unwrap_or(defaults.side_by_side),
        box_study,
        coupling,
        ..defaults
    })
}

/// The work units of an evaluation with these settings (`R1`, ...,
/// `R4-without-diffraction`, the shielding box study's `R3-box-traced-2g20`, ...; none of
/// those with `box_study = False`), in report order: `len()` is the most shards worth running
/// (`anteumbler evaluate --list-cells`).
#[pyfunction]
#[pyo3(signature = (
    *, scenario = "all", hardware = None, seed = 1, quick = false, repeats = None,
    packets_per_state = None, max_edges = 2, only = Vec::new(), side_by_side = None,
    box_study = true, coupling = true
))]
fn list_units(
    scenario: &str,
    hardware: Option<PathBuf>,
    seed: u64,
    quick: bool,
    repeats: Option<usize>,
    packets_per_state: Option<usize>,
    max_edges: u32,
    only: Vec<String>,
    side_by_side: Option<Vec<String>>,
    box_study: bool,
    coupling: bool,
) -> PyResult<Vec<String>> {
    let s = settings(
        scenario,
        hardware,
        seed,
        quick,
        repeats,
        packets_per_state,
        max_edges,
        only,
        side_by_side,
        box_study,
        coupling,
    )?;
    let sweep = reports::sweep::Sweep::new(s).map_err(py_err)?;
    Ok(sweep.units().iter().map(|u| u.key()).collect())
}

/// Runs the paper's experiments as `anteumbler evaluate` does and writes `out`: the report
/// (`results.json`, `report.md`, `report.html`, figures, CSV), or with `shard = (k, n)`
/// (1 <= k <= n) the shard folder of the k-th of n slices for [`merge`]. A killed run
/// restarted with the same `out` goes on where it stopped. `figure_format` ("png,svg,pdf")
/// and `figure_size` ("column" or "page") are `--figure-format` and `--figure-size`.
/// Returns the unit keys this call covered.
#[pyfunction]
#[pyo3(signature = (
    out, *, shard = None, scenario = "all", hardware = None, seed = 1, quick = false,
    repeats = None, packets_per_state = None, max_edges = 2, only = Vec::new(),
    side_by_side = None, box_study = true, coupling = true, figure_format = "png",
    figure_size = "page"
))]
fn evaluate(
    py: Python<'_>,
    out: PathBuf,
    shard: Option<(usize, usize)>,
    scenario: &str,
    hardware: Option<PathBuf>,
    seed: u64,
    quick: bool,
    repeats: Option<usize>,
    packets_per_state: Option<usize>,
    max_edges: u32,
    only: Vec<String>,
    side_by_side: Option<Vec<String>>,
    box_study: bool,
    coupling: bool,
    figure_format: &str,
    figure_size: &str,
) -> PyResult<Vec<String>> {
    let figures = reports::FigureOptions::parse(figure_format, figure_size).map_err(py_err)?;
    let s = settings(
        scenario,
        hardware,
        seed,
        quick,
        repeats,
        packets_per_state,
        max_edges,
        only,
        side_by_side,
        box_study,
        coupling,
    )?;
    let shard = shard
        .map(|(k, n)| reports::sweep::Shard::parse(&format!("{k}/{n}")))
        .transpose()
        .map_err(py_err)?;
    py.allow_threads(|| -> anyhow::Result<Vec<String>> {
        let mut sweep = reports::sweep::Sweep::new(s)?;
        sweep.set_figure_options(figures);
        let mut keys = Vec::new();
        sweep.evaluate(
            &out,
            shard,
            &estimator::experiments::NoProgress,
            &mut |u, _, _| keys.push(u.key()),
            None,
        )?;
        Ok(keys)
    })
    .map_err(py_err)
}

/// Merges the shard folders of one evaluation into the report of an unsharded run in
/// `out` (`anteumbler merge`); refuses missing or duplicated units and shards of other
/// settings or code versions. `figure_format` and `figure_size` as for [`evaluate`].
#[pyfunction]
#[pyo3(signature = (dirs, out, *, figure_format = "png", figure_size = "page"))]
fn merge(
    py: Python<'_>,
    dirs: Vec<PathBuf>,
    out: PathBuf,
    figure_format: &str,
    figure_size: &str,
) -> PyResult<()> {
    let figures = reports::FigureOptions::parse(figure_format, figure_size).map_err(py_err)?;
    py.allow_threads(|| {
        if dirs
            .first()
            .is_some_and(|d| reports::audit_sweep::is_audit_shard(d))
        {
            reports::audit_sweep::merge_audit(&dirs, &out, figures).map(|_| ())
        } else {
            reports::sweep::merge_with(&dirs, &out, None, figures).map(|_| ())
        }
    })
    .map_err(py_err)
}

/// Audits a whole building as `anteumbler audit` does and writes `out` (`audit.md`,
/// `audit.json`, `route.png`, `csv/`, `view.html`), or with `shard = (k, n)` the shard folder
/// of the k-th of n slices of the APs for [`merge`]. The building is `scenario` (a built-in
/// name such as "floor", or a scenario TOML) or `scene` with `aps` (an `[[ap]]` TOML). A
/// killed run restarted with the same `out` goes on where it stopped. Returns `audit.json`
/// as a dict (`None` for a shard).
#[pyfunction]
#[pyo3(signature = (
    out, *, scenario = None, scene = None, aps = None, shard = None, hardware = None, seed = 1,
    quick = false, max_edges = None, coupling = true, flag_deg = 10.0, positions = 1,
    speed_m_s = None, start = None, figure_format = "png", figure_size = "page"
))]
fn audit(
    py: Python<'_>,
    out: PathBuf,
    scenario: Option<String>,
    scene: Option<PathBuf>,
    aps: Option<PathBuf>,
    shard: Option<(usize, usize)>,
    hardware: Option<PathBuf>,
    seed: u64,
    quick: bool,
    max_edges: Option<u32>,
    coupling: bool,
    flag_deg: f64,
    positions: usize,
    speed_m_s: Option<f64>,
    start: Option<(f64, f64)>,
    figure_format: &str,
    figure_size: &str,
) -> PyResult<Option<PyObject>> {
    if max_edges.is_some_and(|e| e > 2) {
        return Err(bad(format!(
            "max_edges: {max_edges:?} (expected 0, 1 or 2)"
        )));
    }
    let figures = reports::FigureOptions::parse(figure_format, figure_size).map_err(py_err)?;
    let shard = shard
        .map(|(k, n)| reports::sweep::Shard::parse(&format!("{k}/{n}")))
        .transpose()
        .map_err(py_err)?;
    let mut config = estimator::audit::AuditConfig {
        flag_deg,
        positions_per_plane: positions,
        ..Default::default()
    };
    if let Some(v) = speed_m_s {
        config.speed_m_s = v;
    }
    let scenario = match (&scenario, &scene) {
        (None, None) => Some("floor".to_string()),
        _ => scenario,
    };
    let settings = reports::audit_sweep::AuditSettings {
        scenario,
        scene,
        aps,
        hardware,
        seed,
        quick,
        max_edges,
        coupling,
        config,
        start_m: start.map(|(x, y)| [x, y]),
    };
    let run = py
        .allow_threads(|| -> anyhow::Result<reports::audit_sweep::AuditRun> {
            let mut a = reports::audit_sweep::Audit::new(settings)?;
            a.set_figure_options(figures);
            Ok(a.run(
                &out,
                shard,
                &estimator::experiments::NoProgress,
                &mut |_, _| {},
            )?)
        })
        .map_err(py_err)?;
    match run {
        reports::audit_sweep::AuditRun::Shard(_) => Ok(None),
        reports::audit_sweep::AuditRun::Report(outcome) => {
            let text = serde_json::to_string(&outcome).map_err(|e| bad(e.to_string()))?;
            let json = py.import("json")?;
            Ok(Some(json.call_method1("loads", (text,))?.unbind()))
        }
    }
}

/// The version of the code (crate version + git commit) that shard folders record.
#[pyfunction]
fn code_version() -> &'static str {
    reports::sweep::CODE_VERSION
}

/// The bench's library functions on numpy arrays (re-exported by `anteumbler`).
#[pymodule]
fn _anteumbler(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AnteumblerError", m.py().get_type::<AnteumblerError>())?;
    m.add_class::<PyScene>()?;
    m.add_class::<PyPaths>()?;
    m.add_class::<PyAntenna>()?;
    m.add_class::<PyRadioMap>()?;
    m.add_class::<PyCapture>()?;
    m.add_function(wrap_pyfunction!(paths, m)?)?;
    m.add_function(wrap_pyfunction!(antenna, m)?)?;
    m.add_function(wrap_pyfunction!(radiomap, m)?)?;
    m.add_function(wrap_pyfunction!(csi, m)?)?;
    m.add_function(wrap_pyfunction!(read_dat, m)?)?;
    m.add_function(wrap_pyfunction!(write_dat, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(state_power_ratios, m)?)?;
    m.add_function(wrap_pyfunction!(fit_projection, m)?)?;
    m.add_function(wrap_pyfunction!(intersect_planes, m)?)?;
    m.add_function(wrap_pyfunction!(list_units, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(audit, m)?)?;
    m.add_function(wrap_pyfunction!(code_version, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
