//! R6: the environments of the paper's Fig. different_environment, from the scenarios' AP
//! conditions: LoS (weak multipath), strong reflectors, clutter, a concrete pillar and a
//! wooden board in the LoS (static NLoS), and people walking through the LoS (dynamic NLoS).
use rooms::scenario::{Ap, Condition, Person};

use super::orientation3d::two_plane_trials;
use super::{experiment_number, Bench, Cell, Context, ExperimentOutput};
use crate::error::EstimatorError;

/// An environment of R6: name, and whether an AP of a scenario belongs to it.
struct Environment {
    name: &'static str,
    member: fn(&Bench, &Ap) -> bool,
    /// Let the people who cross the AP walk during the scans.
    people_walk: bool,
}

fn crossed(b: &Bench, a: &Ap) -> bool {
    b.scenario.person.iter().any(|p| p.crosses_ap == a.id)
}

const ENVIRONMENTS: [Environment; 6] = [
    Environment {
        name: "los",
        member: |b, a| a.condition == Condition::Los && !crossed(b, a),
        people_walk: false,
    },
    Environment {
        name: "reflectors",
        member: |_, a| a.condition == Condition::Reflectors,
        people_walk: false,
    },
    Environment {
        name: "clutter",
        member: |_, a| a.condition == Condition::Clutter,
        people_walk: false,
    },
    Environment {
        name: "pillar",
        member: |_, a| a.condition == Condition::Pillar,
        people_walk: false,
    },
    Environment {
        name: "board",
        member: |_, a| a.condition == Condition::Board,
        people_walk: false,
    },
    Environment {
        name: "people_moving",
        member: crossed,
        people_walk: true,
    },
];

/// R6: per environment, every antenna of every member AP, two planes closest to 90 deg apart
/// (NLoS-flagged planes replaced by the next position while one is left).
pub fn r6(ctx: &Context<'_>) -> Result<ExperimentOutput, EstimatorError> {
    let exp = experiment_number("R6");
    let members: Vec<Vec<(&Bench, &Ap)>> = ENVIRONMENTS
        .iter()
        .map(|env| super::aps_where(ctx, env.member))
        .collect();
    let total: usize = members.iter().map(|m| m.len() * ctx.repeats).sum();
    ctx.progress.start("R6", "R6 environments", total as u64);
    let mut cells = Vec::new();
    let mut c = 0;
    for (env, aps) in ENVIRONMENTS.iter().zip(&members) {
        let ids: Vec<String> = aps
            .iter()
            .map(|(b, a)| format!("{}:{}", b.scenario.name, a.id))
            .collect();
        // Filled with the trials first; its parameters and measures are set at the end.
        let mut cell = Cell::default();
        let mut trials = 0usize;
        for (bench, ap) in aps {
            let people: Vec<Person> = if env.people_walk {
                bench
                    .scenario
                    .person
                    .iter()
                    .filter(|p| p.crosses_ap == ap.id)
                    .cloned()
                    .collect()
            } else {
                Vec::new()
            };
            for t in two_plane_trials(ctx, bench, ap, exp, c, &people, None)? {
                trials += 1;
                cell.absorb(&t);
            }
            c += 1;
        }
        cell.params = super::EnvironmentCell {
            environment: env.name.to_string(),
            aps: ids.join(" "),
            nlos_trial_fraction: if trials == 0 {
                0.0
            } else {
                cell.nlos_trials as f64 / trials as f64
            },
        }
        .into();
        cells.push(cell);
    }
    ctx.progress.finish();
    Ok(ExperimentOutput {
        setup: format!(
            "Per environment (AP condition in the scenarios; `people_moving`: the APs the \
             scenarios' people walk across, walking during the scans), all antennas of each AP, \
             two planes closest to 90 deg apart at the AP's distance nearest 4.5 m, 5g40; \
             NLoS-flagged planes are replaced by the AP's next plane while one is left, else \
             used (trial counted as NLoS); {} repeats.",
            ctx.repeats
        ),
        cells,
        ..ExperimentOutput::default()
    })
}
