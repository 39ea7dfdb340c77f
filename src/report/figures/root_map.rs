//! The root map: rightmost closed-loop roots at each gain.

use super::{Figure, FigureBody, fmt_g, minus, plant_label};
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::plot::{Annotation, Rgb, RootMapOptions, RootSet, Style, root_map_spec};
use crate::stability::roots::{RightmostRoots, RootsOptions, closed_loop_roots};

/// What the root map draws: the plant (for its labels) and the rightmost roots at each gain.
#[derive(Debug, Clone)]
pub struct RootMapData {
    /// The plant.
    pub plant: Plant,
    /// `(k, rightmost roots of D + k N e^(−τs))`, in the order given.
    pub maps: Vec<(f64, RightmostRoots)>,
    /// How many roots were asked for at each gain.
    pub count: usize,
}

impl RootMapData {
    /// The `count` rightmost roots at every gain ([`closed_loop_roots`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or non-finite gain list or `count = 0`; errors
    /// of [`closed_loop_roots`].
    pub fn compute(plant: &Plant, gains: &[f64], count: usize) -> Result<RootMapData> {
        if gains.is_empty() {
            return Err(Error::invalid(Param::Gains, "give at least one gain"));
        }
        if let Some(k) = gains.iter().find(|k| !k.is_finite()) {
            return Err(Error::invalid(
                Param::Gains,
                format!("must be finite, got {k}"),
            ));
        }
        let opts = RootsOptions {
            count,
            ..RootsOptions::default()
        };
        let maps = gains
            .iter()
            .map(|&k| closed_loop_roots(plant, k, &opts).map(|r| (k, r)))
            .collect::<Result<_>>()?;
        Ok(RootMapData {
            plant: plant.clone(),
            maps,
            count,
        })
    }
}

/// A root map of the static loop `u = r − k·y`: the `count` rightmost characteristic roots
/// for each gain in `gains`, and the spectral abscissa of the first gain as a dashed line.
///
/// # Errors
/// Errors of the chart layout.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, report::figures::root_map_figure};
/// let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
/// use delaystab::report::figures::RootMapData;
/// let fig = root_map_figure(&RootMapData::compute(&p, &[1.5], 6).unwrap()).unwrap();
/// assert!(fig.svg().unwrap().contains("k = 1.5"));
/// ```
pub fn root_map_figure(d: &RootMapData) -> Result<Figure> {
    let (plant, count) = (&d.plant, d.count);
    let mut sets = Vec::new();
    let mut first_abscissa: Option<(f64, f64)> = None;
    let mut notes = Vec::new();
    for (k, r) in &d.maps {
        let k = *k;
        first_abscissa.get_or_insert((k, r.spectral_abscissa));
        let verdict = if r.spectral_abscissa < 0.0 {
            "stable"
        } else {
            "unstable"
        };
        notes.push(format!(
            "k = {}: spectral abscissa {} ({verdict})",
            fmt_g(k),
            minus(&format!("{:.4}", r.spectral_abscissa))
        ));
        sets.push(RootSet::new(
            format!("k = {} ({verdict})", fmt_g(k)),
            r.roots.iter().map(|c| c.s).collect(),
        ));
    }
    let ropts = RootMapOptions {
        title: format!(
            "Rightmost characteristic roots of D(s) + k·N(s)e^(−{}s)",
            fmt_g(plant.delay())
        ),
        x_label: "Re s [1/time]".into(),
        y_label: "Im s [rad/time]".into(),
        ..RootMapOptions::default()
    };
    let mut spec = root_map_spec(&sets, &ropts)?;
    if let Some((k, a)) = first_abscissa.filter(|p| p.1.is_finite()) {
        spec.annotations.push(
            Annotation::vline(
                a,
                format!(
                    "spectral abscissa at k = {}: {}",
                    fmt_g(k),
                    minus(&format!("{a:.4}"))
                ),
            )
            .styled(Style::dashed().color(Rgb::RED)),
        );
    }
    let caption = format!(
        "The {count} rightmost roots of the closed-loop characteristic quasi-polynomial \
         D(s) + k·N(s)e^(−τs) for G(s)e^(−τs) = {} (spectral discretisation refined by \
         Newton). {}.",
        plant_label(plant),
        notes.join("; ")
    );
    Ok(Figure {
        body: FigureBody::Chart(spec),
        caption,
    })
}
