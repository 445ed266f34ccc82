//! `anteumbler paths`: trace one link in a scene and print its exact paths.
use std::path::PathBuf;
use std::time::Instant;

use antennas::Antenna;
use anyhow::{bail, Context as _};
use glam::DVec3;
use rt::{TraceParams, Tracer};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (.gltf, .glb, .obj, or a Sionna RT .xml: see `anteumbler scene --help`),
    /// or the name of a built-in scene (hall, office, floor).
    #[arg(long)]
    pub scene: PathBuf,
    /// Transmitter position X,Y,Z in metres.
    #[arg(long, allow_hyphen_values = true)]
    pub tx: String,
    /// Receiver position X,Y,Z in metres.
    #[arg(long, allow_hyphen_values = true)]
    pub rx: String,
    #[command(flatten)]
    pub link: LinkArgs,
    /// Order of the paths in the table and in `--json`: `delay` (the first to arrive
    /// first) or `gain` (the strongest first).
    #[arg(long, value_enum, default_value_t = SortBy::Delay)]
    pub sort: SortBy,
    /// Print one JSON document on stdout and nothing else.
    #[arg(long)]
    pub json: bool,
}

/// How `paths` orders its paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SortBy {
    Delay,
    Gain,
}

/// How one link is traced: frequency, depth, candidate search, antennas and mechanisms (the
/// flags `paths` and `view` share).
#[derive(Debug, clap::Args)]
pub struct LinkArgs {
    /// Carrier frequency in Hz.
    #[arg(long, default_value_t = rt::DEFAULT_FREQ_HZ, allow_hyphen_values = true)]
    pub freq_hz: f64,
    /// Most interactions (reflections, transmissions and diffractions) per path.
    #[arg(long, default_value_t = 3)]
    pub max_depth: u32,
    /// Find candidates with N rays from the transmitter (shooting and bouncing). Without it
    /// the search is automatic: the exhaustive image tree in rooms of few planes (the hall,
    /// the office), else 10^5 rays.
    #[arg(long)]
    pub samples: Option<usize>,
    /// Transmit antenna: a built-in name or a pattern file.
    #[arg(long, default_value = "half_wave_dipole")]
    pub tx_antenna: String,
    /// Transmit antenna tilt ALPHA,BETA in degrees (axis e(alpha, beta)).
    #[arg(long, default_value = "0,0", allow_hyphen_values = true)]
    pub tx_tilt: String,
    /// Receive antenna: a built-in name or a pattern file.
    #[arg(long, default_value = "half_wave_dipole")]
    pub rx_antenna: String,
    /// Receive antenna tilt ALPHA,BETA in degrees.
    #[arg(long, default_value = "0,0", allow_hyphen_values = true)]
    pub rx_tilt: String,
    /// Walls do not transmit (reflections only).
    #[arg(long)]
    pub no_transmission: bool,
    #[command(flatten)]
    pub mechanisms: super::Mechanisms,
}

#[derive(Debug, serde::Serialize)]
struct JsonPath {
    delay_s: f64,
    a_re: f64,
    a_im: f64,
    gain_db: f64,
    interactions: Vec<&'static str>,
    vertices: Vec<[f64; 3]>,
}

#[derive(Debug, serde::Serialize)]
struct Timings {
    load: f64,
    build: f64,
    solve: f64,
}

#[derive(Debug, serde::Serialize)]
struct Report {
    frequency_hz: f64,
    num_paths: usize,
    path_gain_db: f64,
    coherent_gain_db: f64,
    paths: Vec<JsonPath>,
    timings_s: Timings,
}

/// Parses `X,Y,Z` (or `A,B`): `N` finite numbers separated by commas.
fn parse_numbers<const N: usize>(flag: &str, text: &str) -> anyhow::Result<[f64; N]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!("{flag}: expected {N} comma-separated numbers, got '{text}'");
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .map_err(|_| anyhow::anyhow!("{flag}: '{p}' is not a number (in '{text}')"))?;
        if !v.is_finite() {
            bail!("{flag}: '{p}' is not a finite number (in '{text}')");
        }
        *o = v;
    }
    Ok(out)
}

fn antenna(
    flag: &str,
    name: &str,
    tilt_flag: &str,
    tilt: &str,
    freq_hz: f64,
) -> anyhow::Result<Antenna> {
    let [alpha_deg, beta_deg] = parse_numbers::<2>(tilt_flag, tilt)?;
    if !(0.0..=180.0).contains(&alpha_deg) {
        bail!("{tilt_flag}: alpha {alpha_deg} deg is outside [0, 180]");
    }
    let ant = antennas::resolve(name, freq_hz).with_context(|| format!("{flag} {name}"))?;
    Ok(ant.with_tilt(alpha_deg.to_radians(), beta_deg.to_radians()))
}

pub fn load_scene(path: &std::path::Path) -> anyhow::Result<rooms::Scene> {
    let builtin = path.extension().is_none()
        && !path.exists()
        && rooms::BUILTIN_SCENES
            .iter()
            .any(|(n, _, _)| Some(*n) == path.to_str());
    if builtin {
        rooms::builtin_scene(path.to_str().unwrap_or_default())
    } else {
        rooms::load_scene(path)
    }
    .context("cannot load the scene")
}

fn warn_outside(what: &str, p: DVec3, bounds: (DVec3, DVec3)) {
    let (lo, hi) = bounds;
    if p.cmplt(lo).any() || p.cmpgt(hi).any() {
        eprintln!(
            "warning: {what} ({}, {}, {}) is outside the scene bounds [{:.3}, {:.3}, {:.3}]..[{:.3}, {:.3}, {:.3}]",
            p.x, p.y, p.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
        );
    }
}

/// One traced link: the parameters, the antennas and the exact paths.
pub struct Traced {
    pub params: TraceParams,
    pub search: rt::CandidateSearch,
    pub tx_ant: Antenna,
    pub rx_ant: Antenna,
    pub paths: rt::Paths,
    /// Seconds to build the tracer and to find the paths.
    pub build_s: f64,
    pub solve_s: f64,
}

/// `X,Y,Z` of `--tx` / `--rx`.
pub fn parse_point(flag: &str, text: &str) -> anyhow::Result<DVec3> {
    Ok(DVec3::from_array(parse_numbers::<3>(flag, text)?))
}

impl LinkArgs {
    /// The trace parameters and antennas these flags ask for, checked before any tracing.
    fn setup(&self) -> anyhow::Result<(TraceParams, Antenna, Antenna)> {
        let mut builder = self.mechanisms.apply(
            TraceParams::builder()
                .freq_hz(self.freq_hz)
                .max_depth(self.max_depth)
                .transmission(!self.no_transmission),
        );
        if let Some(n) = self.samples {
            builder = builder.num_rays(n).search(rt::CandidateSearch::Rays);
        }
        let params = builder.build()?;
        let tx_ant = antenna(
            "--tx-antenna",
            &self.tx_antenna,
            "--tx-tilt",
            &self.tx_tilt,
            self.freq_hz,
        )?;
        let rx_ant = antenna(
            "--rx-antenna",
            &self.rx_antenna,
            "--rx-tilt",
            &self.rx_tilt,
            self.freq_hz,
        )?;
        Ok((params, tx_ant, rx_ant))
    }

    /// Traces `tx_m` -> `rx_m` in `scene` (warnings on stderr for points outside the scene
    /// and for a link with no paths).
    pub fn trace(&self, scene: &rooms::Scene, tx_m: DVec3, rx_m: DVec3) -> anyhow::Result<Traced> {
        let (params, tx_ant, rx_ant) = self.setup()?;
        let t1 = Instant::now();
        let tracer = Tracer::new(scene)?;
        let build_s = t1.elapsed().as_secs_f64();
        tracer.check_point("--tx", tx_m)?;
        tracer.check_point("--rx", rx_m)?;
        if !scene.is_empty() {
            warn_outside("tx", tx_m, tracer.geometry().bounds_m);
            warn_outside("rx", rx_m, tracer.geometry().bounds_m);
        }
        let t2 = Instant::now();
        let search = tracer.resolved_search(&params)?;
        let paths = tracer.trace(tx_m, rx_m, &params)?;
        let solve_s = t2.elapsed().as_secs_f64();
        if paths.is_empty() {
            eprintln!(
                "warning: no paths from tx to rx (is one of them inside a closed object or a wall?)"
            );
        }
        Ok(Traced {
            params,
            search,
            tx_ant,
            rx_ant,
            paths,
            build_s,
            solve_s,
        })
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let tx_m = parse_point("--tx", &args.tx)?;
    let rx_m = parse_point("--rx", &args.rx)?;
    // Bad flags fail before the scene is read.
    args.link.setup()?;
    let t0 = Instant::now();
    let scene = load_scene(&args.scene)?;
    let load = t0.elapsed().as_secs_f64();
    let Traced {
        params,
        search,
        tx_ant,
        rx_ant,
        paths,
        build_s: build,
        solve_s: solve,
    } = args.link.trace(&scene, tx_m, rx_m)?;

    let a = paths.coefficients(&tx_ant, &rx_ant);
    // The table's order; ties (equal delays or gains) keep the tracer's order.
    let mut order: Vec<usize> = (0..paths.len()).collect();
    match args.sort {
        SortBy::Delay => {
            order.sort_by(|&i, &j| paths.paths[i].delay_s.total_cmp(&paths.paths[j].delay_s))
        }
        SortBy::Gain => order.sort_by(|&i, &j| a[j].norm_sqr().total_cmp(&a[i].norm_sqr())),
    }
    let path_gain_db = paths.path_gain_db(&tx_ant, &rx_ant);
    // At the antennas' phase centres (AP antennas pivot at their base): rt owns that.
    let coherent_gain_db = paths.coherent_gain_db(&tx_ant, &rx_ant);
    let report = Report {
        frequency_hz: params.freq_hz,
        num_paths: paths.len(),
        path_gain_db,
        coherent_gain_db,
        paths: order
            .iter()
            .map(|&i| (&paths.paths[i], &a[i]))
            .map(|(p, a)| JsonPath {
                delay_s: p.delay_s,
                a_re: a.re,
                a_im: a.im,
                gain_db: 10.0 * a.norm_sqr().log10(),
                interactions: p.interactions.iter().map(|i| i.name()).collect(),
                vertices: p.vertices_m.iter().map(|v| v.to_array()).collect(),
            })
            .collect(),
        timings_s: Timings { load, build, solve },
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    outln!("scene             {}", args.scene.display());
    outln!(
        "tx                ({}, {}, {}) m  {} tilt {}",
        tx_m.x,
        tx_m.y,
        tx_m.z,
        args.link.tx_antenna,
        args.link.tx_tilt
    );
    outln!(
        "rx                ({}, {}, {}) m  {} tilt {}",
        rx_m.x,
        rx_m.y,
        rx_m.z,
        args.link.rx_antenna,
        args.link.rx_tilt
    );
    outln!("frequency_hz      {}", params.freq_hz);
    let search_text = match search {
        rt::CandidateSearch::Rays => format!("{} rays", params.num_rays),
        _ => "image tree".to_string(),
    };
    outln!(
        "max_depth         {}  candidates {}  transmission {}  diffraction {}  diffuse {}",
        params.max_depth,
        search_text,
        params.transmission,
        match params.max_edges {
            0 => "off".to_string(),
            n => format!("up to {n} edges"),
        },
        match params.diffuse_rays {
            0 => "off".to_string(),
            n => format!("{n} rays, depth {}", params.diffuse_path_depth()),
        }
    );
    outln!("num_paths         {}", report.num_paths);
    outln!("path_gain_db      {path_gain_db:.3}");
    outln!("coherent_gain_db  {coherent_gain_db:.3}");
    outln!("timings_s         load {load:.4}  build {build:.4}  solve {solve:.4}");
    outln!();
    outln!(
        "{:>4} {:>11} {:>9} {:>9}  {:<10} materials / vertices (m)",
        "#",
        "delay_ns",
        "gain_db",
        "phase_deg",
        "chain"
    );
    for (i, (p, jp)) in order
        .iter()
        .map(|&i| &paths.paths[i])
        .zip(&report.paths)
        .enumerate()
    {
        let chain: String = if p.interactions.is_empty() {
            "LoS".to_string()
        } else {
            p.interactions
                .iter()
                .map(|k| match k {
                    rt::Interaction::Reflection => 'R',
                    rt::Interaction::Transmission => 'T',
                    rt::Interaction::Diffraction => 'D',
                    rt::Interaction::Diffuse => 'S',
                })
                .collect()
        };
        let verts: Vec<String> = p
            .vertices_m
            .iter()
            .zip(&p.materials)
            .map(|(v, &m)| {
                format!(
                    "{}@({:.3}, {:.3}, {:.3})",
                    scene.materials[m as usize].name, v.x, v.y, v.z
                )
            })
            .collect();
        outln!(
            "{:>4} {:>11.4} {:>9.3} {:>9.2}  {:<10} {}",
            i,
            p.delay_s * 1e9,
            jp.gain_db,
            jp.a_im.atan2(jp.a_re).to_degrees(),
            chain,
            verts.join("  ")
        );
    }
    Ok(())
}
