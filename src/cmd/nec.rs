//! `anteumbler nec DECK.nec [--json] [--pattern-out FILE.csv]`: the thin-wire method of
//! moments on a NEC-2 card deck.
use std::path::PathBuf;

use anyhow::Context;
use num_complex::Complex64;

use antennas::mom::nec::{parse_deck, NecDeck};
use antennas::mom::Solution;
use antennas::FieldPattern;

/// Grid of `--pattern-out` (2 deg in theta, poles included; 5 deg in phi), as the shipped
/// AP tables.
const TABLE_N_THETA: usize = 91;
const TABLE_N_PHI: usize = 72;

/// Solve a NEC-2 deck with the bench's thin-wire method of moments.
///
/// Reads free-format cards CM CE GW GS GM GE LD (types 0 series RLC, 1 parallel RLC, 4 R+jX,
/// 5 wire conductivity) EX (type 0: voltage source) FR RP XQ EN; any other card (ground,
/// transmission lines, tapered wires...) is a one-line error with its line number. Every
/// frequency is solved with all the deck's sources at once, and every RP direction gets the
/// power gain (against the input power, losses included) and the far field normalised so that
/// |e_theta|^2 + |e_phi|^2 is the linear gain, its phase referred to the origin.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The NEC-2 deck (free format: fields separated by spaces or commas).
    pub deck: PathBuf,
    /// Print one JSON document on stdout and nothing else:
    /// {"frequencies": [{"freq_hz", "sources": [{"tag", "segment", "z_ohm": [re, im]}],
    /// "pattern": [{"theta_deg", "phi_deg", "gain_dbi", "e_theta", "e_phi"}]}]}.
    #[arg(long)]
    pub json: bool,
    /// Write the far field at the deck's first frequency as a pattern table (CSV, 2 x 5 deg
    /// grid) that `--tx-antenna FILE` / `--rx-antenna FILE` and `antenna FILE` read.
    #[arg(long, value_name = "FILE.csv")]
    pub pattern_out: Option<PathBuf>,
}

/// What one frequency gives.
struct FreqResult {
    freq_hz: f64,
    solution: Solution,
    /// (theta, phi, gain dBi, e_theta, e_phi) per RP direction, in the deck's order.
    pattern: Vec<(f64, f64, f64, Complex64, Complex64)>,
}

fn solve(deck: &NecDeck) -> anyhow::Result<Vec<FreqResult>> {
    if deck.sources.is_empty() {
        anyhow::bail!("the deck has no EX card: nothing drives the structure");
    }
    let directions: Vec<(f64, f64)> = deck.patterns.iter().flat_map(|r| r.directions()).collect();
    deck.frequencies_hz
        .iter()
        .map(|&f| {
            let solution = deck
                .model
                .solve(f, &deck.sources)
                .with_context(|| format!("solving at {:.6} MHz", f * 1e-6))?;
            // One quadrature for every direction (gain-normalised, phase at the origin).
            let field = solution.pattern(glam::DVec3::ZERO, "deck");
            let pattern = directions
                .iter()
                .map(|&(th, ph)| {
                    let (et, ep) = field.field_local(th.to_radians(), ph.to_radians());
                    let g = et.norm_sqr() + ep.norm_sqr();
                    let gain_dbi = if g > 0.0 { 10.0 * g.log10() } else { -999.99 };
                    (th, ph, gain_dbi, et, ep)
                })
                .collect();
            Ok(FreqResult {
                freq_hz: f,
                solution,
                pattern,
            })
        })
        .collect()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.deck)
        .with_context(|| format!("{}: cannot read the deck", args.deck.display()))?;
    let deck = parse_deck(&text, &args.deck)?;
    let results = solve(&deck)?;
    if let Some(path) = &args.pattern_out {
        let first = results
            .first()
            .context("the deck has no frequency to write a pattern at")?;
        let name = args
            .deck
            .file_stem()
            .map_or("nec".to_string(), |s| s.to_string_lossy().into_owned());
        let pattern = first.solution.pattern(glam::DVec3::ZERO, &name);
        let table =
            antennas::PatternTable::sample(&pattern, TABLE_N_THETA, TABLE_N_PHI)?.with_name(&name);
        table.write_csv(path)?;
    }
    if args.json {
        let doc = serde_json::json!({
            "frequencies": results.iter().map(|r| serde_json::json!({
                "freq_hz": r.freq_hz,
                "sources": r.solution.sources().iter().map(|s| {
                    let z = s.impedance_ohm();
                    serde_json::json!({"tag": s.at.tag, "segment": s.at.segment, "z_ohm": [z.re, z.im]})
                }).collect::<Vec<_>>(),
                "efficiency": r.solution.efficiency(),
                "input_power_w": r.solution.input_power_w(),
                "pattern": r.pattern.iter().map(|(th, ph, g, et, ep)| serde_json::json!({
                    "theta_deg": th, "phi_deg": ph, "gain_dbi": g,
                    "e_theta": [et.re, et.im], "e_phi": [ep.re, ep.im],
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    for c in &deck.comments {
        if !c.trim().is_empty() {
            outln!("# {}", c.trim());
        }
    }
    let segments: usize = deck.model.wires.iter().map(|w| w.segments).sum();
    outln!(
        "{} wires, {} segments, {} source(s), {} frequency(ies), {} pattern direction(s)",
        deck.model.wires.len(),
        segments,
        deck.sources.len(),
        results.len(),
        results.first().map_or(0, |r| r.pattern.len())
    );
    for r in &results {
        outln!();
        outln!("frequency {:.6} MHz", r.freq_hz * 1e-6);
        for s in r.solution.sources() {
            let z = s.impedance_ohm();
            outln!(
                "  source tag {} segment {}: Z = {:.3} {} j{:.3} ohm, I = {:.6e} A",
                s.at.tag,
                s.at.segment,
                z.re,
                if z.im < 0.0 { '-' } else { '+' },
                z.im.abs(),
                s.current.norm()
            );
        }
        outln!(
            "  input power {:.6e} W, radiated {:.6e} W, efficiency {:.2} %",
            r.solution.input_power_w(),
            r.solution.radiated_power_w(),
            100.0 * r.solution.efficiency()
        );
        if !r.pattern.is_empty() {
            outln!("  theta_deg  phi_deg  gain_dbi   |e_theta|   |e_phi|");
            for (th, ph, g, et, ep) in &r.pattern {
                outln!(
                    "  {th:9.2} {ph:8.2} {g:9.3} {:11.5} {:9.5}",
                    et.norm(),
                    ep.norm()
                );
            }
        }
    }
    Ok(())
}
