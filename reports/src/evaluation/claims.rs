//! The paper's claims as data, and how our numbers are judged against them.
//!
//! A [`Claim`] pairs a sentence with a [`Test`] over named numbers ([`Num`]). Judging a
//! claim ([`Claim::judge`]) says whether it holds; a number the run did not produce (absent,
//! NaN or infinite) is a [`MissingNumber`] error naming it, never a silent NaN comparison
//! that reads as "does not hold". [`judge_all`] turns a section's claims into its
//! [`Agreement`] and verdict sentence.
use crate::Agreement;

/// One number a claim compares: what it is and its value in this run (`None`: not produced).
#[derive(Debug, Clone, PartialEq)]
pub struct Num {
    /// What the number is, e.g. "median E_angle error at 5g40".
    pub name: String,
    /// Its value; never NaN or infinite (those become `None`).
    pub value: Option<f64>,
}

impl Num {
    /// A number from an optional value; a non-finite value counts as missing.
    pub fn new(name: impl Into<String>, value: Option<f64>) -> Self {
        Num {
            name: name.into(),
            value: value.filter(|v| v.is_finite()),
        }
    }

    /// The value, or the [`MissingNumber`] error naming it.
    pub fn get(&self) -> Result<f64, MissingNumber> {
        self.value.ok_or_else(|| MissingNumber {
            name: self.name.clone(),
        })
    }
}

/// A claim could not be judged: the run did not produce one of its numbers.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no {name} in this run")]
pub struct MissingNumber {
    /// The [`Num::name`] of the missing number.
    pub name: String,
}

/// How our numbers are judged.
#[derive(Debug, Clone, PartialEq)]
pub enum Test {
    /// `value < bound` (the paper's "< 6°").
    Below { value: Num, bound: f64 },
    /// `value <= bound`.
    AtMost { value: Num, bound: f64 },
    /// `value > bound`.
    Above { value: Num, bound: f64 },
    /// `lhs < rhs` (e.g. "5 GHz better than 2.4 GHz": error at 5 GHz < error at 2.4 GHz).
    Less { lhs: Num, rhs: Num },
    /// `lhs <= rhs`.
    LessOrEqual { lhs: Num, rhs: Num },
    /// `|a - b| < tolerance`.
    Close { a: Num, b: Num, tolerance: f64 },
    /// `value` within a factor `factor` of `paper` either way ("about 10 mm").
    WithinFactor { value: Num, paper: f64, factor: f64 },
    /// A categorical result: `ours` (e.g. the worst environment) is `expected`.
    Is {
        what: String,
        ours: Option<String>,
        expected: String,
    },
    /// Every test holds.
    All(Vec<Test>),
}

impl Test {
    /// Whether the test holds; an error when a number it needs is missing.
    pub fn holds(&self) -> Result<bool, MissingNumber> {
        Ok(match self {
            Test::Below { value, bound } => value.get()? < *bound,
            Test::AtMost { value, bound } => value.get()? <= *bound,
            Test::Above { value, bound } => value.get()? > *bound,
            Test::Less { lhs, rhs } => lhs.get()? < rhs.get()?,
            Test::LessOrEqual { lhs, rhs } => lhs.get()? <= rhs.get()?,
            Test::Close { a, b, tolerance } => (a.get()? - b.get()?).abs() < *tolerance,
            Test::WithinFactor {
                value,
                paper,
                factor,
            } => (paper / factor..=paper * factor).contains(&value.get()?),
            Test::Is {
                what,
                ours,
                expected,
            } => {
                ours.as_deref()
                    .ok_or_else(|| MissingNumber { name: what.clone() })?
                    == expected
            }
            Test::All(tests) => {
                let mut all = true;
                for t in tests {
                    all &= t.holds()?;
                }
                all
            }
        })
    }
}

/// One of the paper's claims as this run states it: the sentence (with our numbers) and its
/// test.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// What is claimed, with our numbers, e.g. "5 GHz better than 2.4 GHz (median 1.2° vs 2.0°)".
    pub statement: String,
    /// How it is judged.
    pub test: Test,
}

impl Claim {
    /// A claim with its sentence and test.
    pub fn new(statement: impl Into<String>, test: Test) -> Self {
        Claim {
            statement: statement.into(),
            test,
        }
    }

    /// Whether the claim holds for our numbers (error: a number is missing).
    pub fn judge(&self) -> Result<bool, MissingNumber> {
        self.test.holds()
    }
}

/// The agreement and verdict sentence of a section's claims: `holds: ...; does not hold:
/// ...; cannot be judged (no X in this run): ...`. All claims hold: [`Agreement::Agrees`];
/// none holds: [`Agreement::Differs`]; no claim could be judged (or there are none):
/// [`Agreement::NotComparable`]; otherwise [`Agreement::Partly`].
pub fn judge_all(claims: &[Claim]) -> (Agreement, String) {
    let verdicts: Vec<Result<bool, MissingNumber>> = claims.iter().map(Claim::judge).collect();
    let held = verdicts.iter().filter(|v| matches!(v, Ok(true))).count();
    let judged = verdicts.iter().filter(|v| v.is_ok()).count();
    let agreement = if judged == 0 {
        Agreement::NotComparable
    } else if held == claims.len() {
        Agreement::Agrees
    } else if held == 0 {
        Agreement::Differs
    } else {
        Agreement::Partly
    };
    let text: Vec<String> = claims
        .iter()
        .zip(&verdicts)
        .map(|(c, v)| match v {
            Ok(true) => format!("holds: {}", c.statement),
            Ok(false) => format!("does not hold: {}", c.statement),
            Err(e) => format!("cannot be judged ({e}): {}", c.statement),
        })
        .collect();
    (agreement, text.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n(v: f64) -> Num {
        Num::new("x", Some(v))
    }

    #[test]
    fn a_claim_that_holds() {
        let c = Claim::new(
            "median < 6°",
            Test::Below {
                value: n(5.9),
                bound: 6.0,
            },
        );
        assert_eq!(c.judge(), Ok(true));
        let (a, v) = judge_all(&[c]);
        assert_eq!(a, Agreement::Agrees);
        assert_eq!(v, "holds: median < 6°");
    }

    #[test]
    fn a_claim_that_does_not_hold() {
        let c = Claim::new(
            "median < 6°",
            Test::Below {
                value: n(6.0),
                bound: 6.0,
            },
        );
        assert_eq!(c.judge(), Ok(false));
        let (a, v) = judge_all(&[c]);
        assert_eq!(a, Agreement::Differs);
        assert_eq!(v, "does not hold: median < 6°");
    }

    #[test]
    fn a_missing_number_is_an_error_not_nan() {
        for value in [None, Some(f64::NAN), Some(f64::INFINITY)] {
            let t = Test::Less {
                lhs: Num::new("median at 5g40", value),
                rhs: n(1.0),
            };
            assert_eq!(
                t.holds(),
                Err(MissingNumber {
                    name: "median at 5g40".into()
                })
            );
        }
        let t = Test::Is {
            what: "worst environment".into(),
            ours: None,
            expected: "people_moving".into(),
        };
        assert!(t.holds().is_err());
        // Missing numbers inside All are errors too, not "false".
        let all = Test::All(vec![
            Test::AtMost {
                value: n(1.0),
                bound: 3.0,
            },
            Test::AtMost {
                value: Num::new("A at 90°", None),
                bound: 4.0,
            },
        ]);
        assert!(all.holds().is_err());
    }

    #[test]
    fn agreement_counts_only_judged_claims_as_held() {
        let held = Claim::new(
            "a",
            Test::Above {
                value: n(2.0),
                bound: 1.0,
            },
        );
        let failed = Claim::new(
            "b",
            Test::Above {
                value: n(0.0),
                bound: 1.0,
            },
        );
        let missing = Claim::new(
            "c",
            Test::Above {
                value: Num::new("c", None),
                bound: 1.0,
            },
        );
        assert_eq!(
            judge_all(&[held.clone(), failed.clone()]).0,
            Agreement::Partly
        );
        assert_eq!(
            judge_all(&[held.clone(), missing.clone()]).0,
            Agreement::Partly
        );
        assert_eq!(judge_all(&[failed, missing.clone()]).0, Agreement::Differs);
        assert_eq!(
            judge_all(std::slice::from_ref(&missing)).0,
            Agreement::NotComparable
        );
        assert_eq!(judge_all(&[]).0, Agreement::NotComparable);
        assert_eq!(
            judge_all(&[missing]).1,
            "cannot be judged (no c in this run): c"
        );
    }

    #[test]
    fn tests_at_their_edges() {
        let within = |v: f64| Test::WithinFactor {
            value: n(v),
            paper: 10.0,
            factor: 2.0,
        };
        assert_eq!(within(5.0).holds(), Ok(true));
        assert_eq!(within(20.0).holds(), Ok(true));
        assert_eq!(within(4.99).holds(), Ok(false));
        assert_eq!(within(20.01).holds(), Ok(false));
        let close = Test::Close {
            a: n(8281.4),
            b: n(8281.0),
            tolerance: 0.5,
        };
        assert_eq!(close.holds(), Ok(true));
        let le = Test::LessOrEqual {
            lhs: n(1.0),
            rhs: n(1.0),
        };
        assert_eq!(le.holds(), Ok(true));
        let lt = Test::Less {
            lhs: n(1.0),
            rhs: n(1.0),
        };
        assert_eq!(lt.holds(), Ok(false));
        let is = Test::Is {
            what: "worst".into(),
            ours: Some("pillar".into()),
            expected: "people_moving".into(),
        };
        assert_eq!(is.holds(), Ok(false));
    }
}
