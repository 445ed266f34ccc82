//! Trace parameters: presets and a checked builder.

use crate::RtError;

/// Deepest interaction chain the solver accepts (the ray tree grows as 2^depth with
/// transmission).
pub const MAX_DEPTH_LIMIT: u32 = 8;
/// The frequency of the paper's 5 GHz measurements, Hz.
pub const DEFAULT_FREQ_HZ: f64 = 5.19e9;

/// How the solver finds candidate chains (stage 1). Either way every candidate is validated
/// exactly by the image method, so both give the same paths once the rays are enough.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CandidateSearch {
    /// Shooting and bouncing `num_rays` rays from the transmitter (Fibonacci sphere).
    Rays,
    /// Every chain of planes up to `max_depth`, pre-filtered by the image method against the
    /// planes' bounding boxes: complete and independent of any ray count, but its cost grows
    /// as (2 x planes)^depth.
    ImageTree,
    /// [`CandidateSearch::ImageTree`] when its chain count is at most
    /// [`IMAGE_TREE_CHAIN_BUDGET`], otherwise [`CandidateSearch::Rays`].
    #[default]
    Auto,
}

/// Largest number of chains [`CandidateSearch::Auto`] enumerates exhaustively.
pub const IMAGE_TREE_CHAIN_BUDGET: f64 = 2_000_000.0;

/// Interactions of a diffuse path by default: the scattering and one specular interaction
/// before it ([`TraceParams::diffuse_depth`]).
pub const DEFAULT_DIFFUSE_DEPTH: u32 = 2;
/// Rays of `--diffuse` by default: the received diffuse power of a hall link is within
/// about 1 % of its converged value (`rt` tests).
pub const DEFAULT_DIFFUSE_RAYS: usize = 20_000;

/// Direction cell (unit-vector components quantised by it, about 14 deg) of
/// [`crate::Paths::with_diffuse_clustered`] where a channel is re-weighted for many antenna
/// states: in a concrete room it keeps the total channel within 1 % across 40 MHz (`rt`
/// tests) with a tenth of the diffuse paths.
pub const DIFFUSE_CLUSTER_CELL: f64 = 0.25;
/// Delay bin of the same clustering, s (phases within 0.2 rad at 20 MHz from the carrier).
pub const DIFFUSE_CLUSTER_DELAY_S: f64 = 3e-9;

/// Most edges one path may diffract at ([`TraceParams::max_edges`]).
pub const MAX_EDGES_LIMIT: u32 = 2;

/// What the path solver does: carrier frequency, interaction depth, number of launched rays,
/// whether walls transmit, how many edges a path may diffract at, how candidates are searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceParams {
    /// Carrier frequency, Hz: sets lambda in the path coefficients and the slab coefficients.
    pub freq_hz: f64,
    /// Most interactions (reflections + transmissions) per path, 0 = line of sight only.
    pub max_depth: u32,
    /// Rays launched from the transmitter (Fibonacci sphere) to find candidate chains, when
    /// the search uses rays.
    pub num_rays: usize,
    /// Follow transmissions through walls.
    pub transmission: bool,
    /// Candidate search (stage 1).
    pub search: CandidateSearch,
    /// Edge diffraction (UTD): most diffractions per path, 0 (off), 1 or 2; they count
    /// towards `max_depth` with the reflections and transmissions.
    pub max_edges: u32,
    /// Most interactions (diffractions included) of a diffracted path; `None`: `max_depth`.
    /// A diffraction followed by several reflections is weak and there are many of them:
    /// a smaller depth for diffracted paths keeps the specular depth at a fraction of the cost.
    pub diffraction_depth: Option<u32>,
    /// Diffuse scattering ([`crate::diffuse`]): rays launched to find the lit surface
    /// elements, 0 (off). With it, specular reflections are scaled by `sqrt(1 - S^2)`.
    pub diffuse_rays: usize,
    /// Most interactions of a diffuse path, the scattering one included (capped by
    /// `max_depth`).
    pub diffuse_depth: u32,
}

impl TraceParams {
    /// Reference quality: 5.19 GHz, depth 3, 10^6 rays (when rays are used), transmission on,
    /// automatic candidate search.
    pub const fn reference() -> TraceParams {
        TraceParams {
            freq_hz: DEFAULT_FREQ_HZ,
            max_depth: 3,
            num_rays: 1_000_000,
            transmission: true,
            search: CandidateSearch::Auto,
            max_edges: 0,
            diffraction_depth: None,
            diffuse_rays: 0,
            diffuse_depth: DEFAULT_DIFFUSE_DEPTH,
        }
    }

    /// Fast: 5.19 GHz, depth 3, 10^5 rays (when rays are used), transmission on, automatic
    /// candidate search (the `paths` command default).
    pub const fn fast() -> TraceParams {
        TraceParams {
            freq_hz: DEFAULT_FREQ_HZ,
            max_depth: 3,
            num_rays: 100_000,
            transmission: true,
            search: CandidateSearch::Auto,
            max_edges: 0,
            diffraction_depth: None,
            diffuse_rays: 0,
            diffuse_depth: DEFAULT_DIFFUSE_DEPTH,
        }
    }

    /// A builder starting from [`TraceParams::fast`].
    pub fn builder() -> TraceParamsBuilder {
        TraceParamsBuilder {
            params: TraceParams::fast(),
        }
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), RtError> {
        if !(self.freq_hz.is_finite() && self.freq_hz > 0.0) {
            return Err(RtError::InvalidParam {
                field: "freq_hz",
                message: format!("{} Hz is not a positive finite frequency", self.freq_hz),
            });
        }
        if self.max_depth > MAX_DEPTH_LIMIT {
            return Err(RtError::InvalidParam {
                field: "max_depth",
                message: format!("{} exceeds the limit {MAX_DEPTH_LIMIT}", self.max_depth),
            });
        }
        if self.max_edges > MAX_EDGES_LIMIT {
            return Err(RtError::InvalidParam {
                field: "max_edges",
                message: format!("{} exceeds the limit {MAX_EDGES_LIMIT}", self.max_edges),
            });
        }
        if self.diffuse_rays > u32::MAX as usize {
            return Err(RtError::InvalidParam {
                field: "diffuse_rays",
                message: format!("{} is not in 0..=2^32-1", self.diffuse_rays),
            });
        }
        if self.diffuse_depth == 0 || self.diffuse_depth > MAX_DEPTH_LIMIT {
            return Err(RtError::InvalidParam {
                field: "diffuse_depth",
                message: format!("{} is not in 1..={MAX_DEPTH_LIMIT}", self.diffuse_depth),
            });
        }
        if self.num_rays == 0 || self.num_rays > u32::MAX as usize {
            return Err(RtError::InvalidParam {
                field: "num_rays",
                message: format!("{} is not in 1..=2^32-1", self.num_rays),
            });
        }
        Ok(())
    }
}

impl TraceParams {
    /// The interaction budget of a diffuse path: `diffuse_depth` capped by `max_depth`.
    pub fn diffuse_path_depth(&self) -> u32 {
        self.diffuse_depth.min(self.max_depth)
    }

    /// The interaction budget of a diffracted path: `diffraction_depth` capped by `max_depth`.
    pub fn diffracted_depth(&self) -> u32 {
        self.diffraction_depth
            .map_or(self.max_depth, |d| d.min(self.max_depth))
    }
}

impl Default for TraceParams {
    fn default() -> Self {
        TraceParams::fast()
    }
}

/// Checked builder for [`TraceParams`]; [`TraceParamsBuilder::build`] validates.
#[derive(Debug, Clone, Copy)]
pub struct TraceParamsBuilder {
    params: TraceParams,
}

impl TraceParamsBuilder {
    pub fn freq_hz(mut self, freq_hz: f64) -> Self {
        self.params.freq_hz = freq_hz;
        self
    }
    pub fn max_depth(mut self, max_depth: u32) -> Self {
        self.params.max_depth = max_depth;
        self
    }
    pub fn num_rays(mut self, num_rays: usize) -> Self {
        self.params.num_rays = num_rays;
        self
    }
    pub fn transmission(mut self, on: bool) -> Self {
        self.params.transmission = on;
        self
    }
    /// At most `depth` interactions on a diffracted path (capped by `max_depth`).
    pub fn diffraction_depth(mut self, depth: u32) -> Self {
        self.params.diffraction_depth = Some(depth);
        self
    }
    /// Edge diffraction with at most `max_edges` edges per path (0 turns it off).
    pub fn max_edges(mut self, max_edges: u32) -> Self {
        self.params.max_edges = max_edges;
        self
    }
    /// Diffuse scattering from `rays` rays (0 turns it off).
    pub fn diffuse_rays(mut self, rays: usize) -> Self {
        self.params.diffuse_rays = rays;
        self
    }
    /// At most `depth` interactions on a diffuse path, the scattering one included.
    pub fn diffuse_depth(mut self, depth: u32) -> Self {
        self.params.diffuse_depth = depth;
        self
    }
    pub fn search(mut self, search: CandidateSearch) -> Self {
        self.params.search = search;
        self
    }
    pub fn build(self) -> Result<TraceParams, RtError> {
        self.params.validate()?;
        Ok(self.params)
    }
}
