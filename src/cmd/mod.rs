//! One module per subcommand.
pub mod antenna;
pub mod audit;
pub mod boxcmd;
pub mod csi;
pub mod estimate;
pub mod evaluate;
pub mod merge;
pub mod nec;
pub mod paths;
pub mod radiomap;
pub mod scene;
pub mod view;

/// The propagation mechanisms beyond specular reflection and slab transmission, shared by
/// `paths`, `radiomap` and `csi`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct Mechanisms {
    /// Add edge diffraction (UTD: wedges between non-coplanar faces, free edges of open sheets).
    #[arg(long)]
    pub diffraction: bool,
    /// With --diffraction: most edges per path (1 or 2; two reach straight behind a thick
    /// obstacle such as a pillar).
    #[arg(long, default_value_t = 2, requires = "diffraction", value_parser = clap::value_parser!(u32).range(1..=2))]
    pub max_edges: u32,
    /// With --diffraction: most interactions of a diffracted path, diffractions included
    /// (default: --max-depth).
    #[arg(long, requires = "diffraction")]
    pub diffraction_depth: Option<u32>,
    /// Add diffuse scattering (effective roughness: each surface element the transmitter's
    /// rays light scatters S^2 |Gamma|^2 of its power towards the receiver; specular
    /// reflections keep sqrt(1 - S^2); S and the lobe per material).
    #[arg(long)]
    pub diffuse: bool,
    /// With --diffuse: rays that find the lit surface elements (each one a diffuse path).
    #[arg(long, default_value_t = rt::DEFAULT_DIFFUSE_RAYS as u64, requires = "diffuse", value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub diffuse_rays: u64,
    /// With --diffuse: most interactions of a diffuse path, the scattering one included.
    #[arg(long, default_value_t = rt::DEFAULT_DIFFUSE_DEPTH, requires = "diffuse", value_parser = clap::value_parser!(u32).range(1..=8))]
    pub diffuse_depth: u32,
}

impl Mechanisms {
    /// These mechanisms set on `builder`.
    pub fn apply(&self, builder: rt::TraceParamsBuilder) -> rt::TraceParamsBuilder {
        let b = builder
            .max_edges(self.max_edges())
            .diffuse_rays(if self.diffuse {
                self.diffuse_rays as usize
            } else {
                0
            })
            .diffuse_depth(self.diffuse_depth);
        match self.diffraction_depth {
            Some(d) => b.diffraction_depth(d),
            None => b,
        }
    }

    /// `rt::TraceParams::max_edges`: 0 without --diffraction.
    pub fn max_edges(&self) -> u32 {
        if self.diffraction {
            self.max_edges
        } else {
            0
        }
    }
}

/// The figure flags of every command that draws figures (`evaluate`, `merge`, `radiomap`,
/// `antenna --plot`, `box --plot`).
#[derive(Debug, Clone, clap::Args)]
pub struct FigureArgs {
    /// Figure file formats, comma-separated: png, svg, pdf (e.g. `png,svg,pdf`). Each figure
    /// is written once per format listed, as FILE.png, FILE.svg, FILE.pdf: the same drawing,
    /// SVG and PDF as vectors, the PDF with its font embedded. Default: png, or for a command
    /// that writes one file the format its name ends in (`--out map.pdf`).
    #[arg(long, value_name = "png,svg,pdf")]
    pub figure_format: Option<String>,
    /// Figure layout size: `page` (IEEE page width, 7.16 in: the PNGs' 1200 px canvas) or
    /// `column` (one IEEE column, 3.5 in: a narrower canvas, same font sizes).
    #[arg(long, value_name = "column|page", default_value = "page")]
    pub figure_size: String,
}

impl FigureArgs {
    /// The options these flags ask for; without `--figure-format`, the format `file` names by
    /// its extension (PNG for any other).
    pub fn options(
        &self,
        file: Option<&std::path::Path>,
    ) -> anyhow::Result<reports::FigureOptions> {
        let implied = file
            .and_then(|f| f.extension())
            .and_then(|e| e.to_str())
            .filter(|e| reports::FigureFormat::parse(e).is_ok())
            .unwrap_or("png");
        let formats = self.figure_format.as_deref().unwrap_or(implied);
        Ok(reports::FigureOptions::parse(formats, &self.figure_size)?)
    }

    /// The options and the target of a command that writes one figure `file`.
    pub fn target(&self, file: &std::path::Path) -> anyhow::Result<reports::FigureTarget> {
        Ok(reports::FigureTarget::new(file, self.options(Some(file))?))
    }
}

/// The files a figure target wrote, for a "wrote ..." line.
pub fn figure_files(target: &reports::FigureTarget) -> String {
    target
        .files()
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Progress bars on stderr (hidden when stderr is not a terminal).
#[derive(Default)]
pub struct Bars {
    bar: std::sync::Mutex<Option<indicatif::ProgressBar>>,
}

impl estimator::experiments::Progress for Bars {
    fn start(&self, _id: &str, title: &str, total: u64) {
        let pb = indicatif::ProgressBar::new(total);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg:<24} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        pb.set_message(title.to_string());
        if let Ok(mut b) = self.bar.lock() {
            *b = Some(pb);
        }
    }
    fn inc(&self, n: u64) {
        if let Ok(b) = self.bar.lock() {
            if let Some(pb) = b.as_ref() {
                pb.inc(n);
            }
        }
    }
    fn finish(&self) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(pb) = b.take() {
                pb.finish_and_clear();
            }
        }
    }
}
