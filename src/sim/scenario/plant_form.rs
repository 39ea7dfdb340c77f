//! The forms of `[plant]`: an expression (`transfer`), coefficient vectors (`num`/`den`),
//! zeros–poles–gain (`zeros`/`poles`/`gain`), state space (`a`/`b`/`c`/`d`) or a built-in
//! model (`model`), exactly one per plant, the delay always in `delay`.

use super::{ComplexSpec, PlantSpec, delay_free};
use crate::error::{Error, Result};
use crate::lti::Plant;

/// Which forms are present: (their keys for messages, the key path named in errors).
fn given(p: &PlantSpec) -> Vec<(&'static str, &'static str)> {
    [
        ("`transfer`", "plant.transfer", p.transfer.is_some()),
        ("`model`", "plant.model", p.model.is_some()),
        (
            "`num`/`den`",
            "plant.num",
            p.num.is_some() || p.den.is_some(),
        ),
        (
            "`zeros`/`poles`/`gain`",
            "plant.poles",
            p.zeros.is_some() || p.poles.is_some() || p.gain.is_some(),
        ),
        (
            "`a`/`b`/`c`/`d`",
            "plant.a",
            p.a.is_some() || p.b.is_some() || p.c.is_some() || p.d.is_some(),
        ),
    ]
    .into_iter()
    .filter(|g| g.2)
    .map(|g| (g.0, g.1))
    .collect()
}

/// Exactly one form, with all of its required keys.
///
/// # Errors
/// [`Error::Scenario`]: no form (key `plant`), two forms (key `plant`, naming both), a form
/// missing a key (that key), an unknown `model`, a nonzero `d`.
pub(super) fn check(p: &PlantSpec) -> Result<()> {
    let forms = given(p);
    match forms.len() {
        0 => {
            return Err(Error::scenario(
                "plant",
                "no plant form: give `transfer`, `num`/`den`, `zeros`/`poles`/`gain`, \
                 `a`/`b`/`c` or `model` (docs/scenario.md)",
            ));
        }
        1 => {}
        _ => {
            let names: Vec<&str> = forms.iter().map(|f| f.0).collect();
            return Err(Error::scenario(
                "plant",
                format!(
                    "conflicting plant forms {}: give exactly one",
                    names.join(" and ")
                ),
            ));
        }
    }
    let need = |present: bool, key: &str, why: &str| -> Result<()> {
        if present {
            Ok(())
        } else {
            Err(Error::scenario(key, format!("missing: {why}")))
        }
    };
    match forms[0].1 {
        "plant.num" => {
            need(p.num.is_some(), "plant.num", "`den` needs `num`")?;
            need(p.den.is_some(), "plant.den", "`num` needs `den`")?;
        }
        "plant.poles" => {
            need(
                p.poles.is_some(),
                "plant.poles",
                "the zeros–poles–gain form needs `poles`",
            )?;
            need(
                p.gain.is_some(),
                "plant.gain",
                "the zeros–poles–gain form needs `gain`",
            )?;
        }
        "plant.a" => {
            for (present, key) in [
                (p.a.is_some(), "plant.a"),
                (p.b.is_some(), "plant.b"),
                (p.c.is_some(), "plant.c"),
            ] {
                need(present, key, "the state-space form needs `a`, `b` and `c`")?;
            }
            if let Some(d) = p.d
                && d != 0.0
            {
                return Err(Error::scenario(
                    "plant.d",
                    format!(
                        "must be 0, got {d}: a feedthrough with a delay gives a neutral delay \
                         equation, which is not supported"
                    ),
                ));
            }
        }
        "plant.model" => {
            if let Some(m) = &p.model
                && m != "cstr"
            {
                return Err(Error::scenario(
                    "plant.model",
                    format!("unknown model `{m}`; known: \"cstr\""),
                ));
            }
        }
        _ => {}
    }
    Ok(())
}

/// The delay-free G(s) of a linear plant (`None` for `model`), errors at the key they
/// concern.
///
/// # Errors
/// [`Error::Scenario`] naming the key: an unparsable expression, coefficients, zeros, poles
/// or matrices that [`Plant::from_coeffs`], [`Plant::from_zpk`] or
/// [`Plant::from_state_space`] reject.
pub(super) fn linear(p: &PlantSpec) -> Result<Option<Plant>> {
    if let Some(t) = &p.transfer {
        return delay_free(t, "plant.transfer").map(Some);
    }
    if let (Some(num), Some(den)) = (&p.num, &p.den) {
        return Plant::from_coeffs(num, den, 0.0)
            .map(Some)
            .map_err(at("plant.num"));
    }
    if let (Some(poles), Some(gain)) = (&p.poles, p.gain) {
        let c = |v: &[ComplexSpec]| v.iter().map(|z| z.to_complex()).collect::<Vec<_>>();
        let zeros = c(p.zeros.as_deref().unwrap_or_default());
        return Plant::from_zpk(&zeros, &c(poles), gain, 0.0)
            .map(Some)
            .map_err(at("plant.poles"));
    }
    if let (Some(a), Some(b), Some(c)) = (&p.a, &p.b, &p.c) {
        return Plant::from_state_space(a, b, c, p.d.unwrap_or(0.0), 0.0)
            .map(Some)
            .map_err(at("plant.a"));
    }
    Ok(None)
}

/// Maps a constructor's error to the key it names (`num`, `A`, ...), else `default`.
fn at(default: &'static str) -> impl Fn(Error) -> Error {
    move |e| match &e {
        Error::InvalidParameter { param, reason } => {
            let key = crate::sim::scenario::key_of(*param)
                .filter(|k| k.starts_with("plant."))
                .unwrap_or(default)
                .to_string();
            Error::scenario(key, reason.clone())
        }
        _ => Error::scenario(default, e.to_string()),
    }
}
