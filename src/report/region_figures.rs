//! Figures and tables of the exact stabilisability region: data from
//! [`crate::stability::region`], drawn by [`crate::plot`].

use crate::error::Result;
use crate::plot::{Annotation, Raster, RegionChart, Rgb, Style};
use crate::stability::region::{RegionGrid, RegionPoint};

/// The stabilisable a·τ set of one point as text, intervals joined by `sep`.
pub fn region_set_text(p: &RegionPoint, sep: &str) -> String {
    if p.set.is_empty() {
        return "empty".into();
    }
    p.set
        .iter()
        .map(|i| format!("[{:.6} {:.6})", i.lo, i.hi))
        .collect::<Vec<_>>()
        .join(sep)
}

/// `region.csv`: the contract columns, then details.
/// The region grid as CSV (`zeta, wn_over_a, theta_exact, theta_paper, difference, mechanism, ...`),
/// in grid order; an undecided point has the mechanism `undecided`, empty values and its error
/// as the set.
pub fn region_csv(g: &RegionGrid) -> String {
    let mut t = crate::report::csv::Table::new(&[
        "zeta",
        "wn_over_a",
        "theta_exact",
        "theta_paper",
        "difference",
        "mechanism",
        "omega_at_limit",
        "disagreement",
        "set",
    ]);
    let mut points = g.points.iter();
    let mut undecided = g.undecided.iter().peekable();
    for at in 0..g.points.len() + g.undecided.len() {
        if let Some(u) = undecided.next_if(|u| u.index == at) {
            t.row([
                u.zeta.to_string(),
                u.w.to_string(),
                String::new(),
                (1.0 - 2.0 * u.zeta / u.w).to_string(),
                String::new(),
                "undecided".into(),
                String::new(),
                String::new(),
                u.error.clone(),
            ]);
            continue;
        }
        let Some(p) = points.next() else { break };
        t.row([
            p.zeta.to_string(),
            p.w.to_string(),
            p.theta_exact.map_or(String::new(), |v| v.to_string()),
            p.theta_paper.to_string(),
            p.difference.to_string(),
            p.mechanism.name().to_string(),
            p.omega_at_limit.map_or(String::new(), |v| v.to_string()),
            p.disagreement.to_string(),
            region_set_text(p, " "),
        ]);
    }
    t.into_string()
}

/// Indices of at most four w nodes, evenly spread.
fn shown_w(n: usize) -> Vec<usize> {
    if n <= 4 {
        (0..n).collect()
    } else {
        let mut v: Vec<usize> = (0..4).map(|i| i * (n - 1) / 3).collect();
        v.dedup();
        v
    }
}

/// Half-cell-widened range of nodes (rasters are sampled at cell centres).
fn cell_range(nodes: &[f64]) -> (f64, f64) {
    let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
    if nodes.len() < 2 {
        return (lo - 0.5, hi + 0.5);
    }
    let h = 0.5 * (hi - lo) / (nodes.len() - 1) as f64;
    (lo - h, hi + h)
}

/// The (ζ, θ) chart: exact sup θ*(ζ) and Lemma 2's line for up to four w, the θ where the
/// paper claims stabilisability but no gain stabilises shaded red, the reverse green.
/// The (ζ, a·τ) chart: the exact limit against Lemma 2's line for a few ω_n/a, disagreement shaded.
///
/// # Errors
/// Raster size mismatches.
pub fn region_theta_chart(g: &RegionGrid) -> Result<RegionChart> {
    let nz = g.zeta.len();
    let ws = shown_w(g.w.len());
    let mut exact = Vec::new();
    let mut paper = Vec::new();
    let mut notes = Vec::new();
    for (c, &iw) in ws.iter().enumerate() {
        let pts: Vec<&RegionPoint> = (0..nz).filter_map(|iz| g.point(iz, iw)).collect();
        exact.push(
            pts.iter()
                .map(|p| (p.zeta, p.theta_exact.unwrap_or(f64::NAN)))
                .collect::<Vec<_>>(),
        );
        paper.push(
            pts.iter()
                .map(|p| (p.zeta, p.theta_paper.max(0.0)))
                .collect::<Vec<_>>(),
        );
        // The label goes by the last point of its exact curve (where the curves have spread
        // apart); the plot module moves it to the nearest spot that hides no data.
        let w = g.w[iw];
        let end = pts
            .iter()
            .rev()
            .find_map(|p| p.theta_exact.map(|t| (p.zeta, t)))
            .unwrap_or((g.zeta[nz - 1], 0.0));
        let _ = c;
        notes.push(
            Annotation::text(end, format!("ω_n/a = {w:.3}"))
                .styled(Style::line().color(Rgb::BLACK)),
        );
    }
    let (ny, xr) = (120usize, cell_range(&g.zeta));
    let mut opt_cells = vec![false; nz * ny];
    let mut cons_cells = vec![false; nz * ny];
    for j in 0..ny {
        let th = (j as f64 + 0.5) / ny as f64;
        for iz in 0..nz {
            for &iw in &ws {
                if let Some(p) = g.point(iz, iw) {
                    let exact_in = p.set.iter().any(|i| th > i.lo && th < i.hi);
                    let paper_in = th < p.theta_paper;
                    opt_cells[j * nz + iz] |= paper_in && !exact_in;
                    cons_cells[j * nz + iz] |= exact_in && !paper_in;
                }
            }
        }
    }
    let mut shaded = Vec::new();
    if opt_cells.iter().any(|&c| c) {
        shaded.push(
            Raster::new(
                "paper claims stabilisable, no gain stabilises",
                xr,
                (0.0, 1.0),
                nz,
                ny,
                opt_cells,
            )?
            .color(Rgb::RED),
        );
    }
    if cons_cells.iter().any(|&c| c) {
        shaded.push(
            Raster::new(
                "stabilisable, paper says not",
                xr,
                (0.0, 1.0),
                nz,
                ny,
                cons_cells,
            )?
            .color(Rgb(44, 160, 44)),
        );
    }
    Ok(RegionChart {
        title: "Largest stabilisable a·τ: exact vs Lemma 2".into(),
        x_label: "ζ".into(),
        y_label: "a·τ".into(),
        exact,
        exact_label: "exact sup a·τ (D-subdivision)".into(),
        paper,
        paper_label: "Lemma 2: 1 − 2ζa/ω_n".into(),
        shaded,
        annotations: notes,
        x_range: Some(xr),
        y_range: Some((0.0, 1.0)),
        ..RegionChart::default()
    })
}

/// The (ζ, w) map: cells where the paper's θ set differs from the exact one, darker where no
/// θ is stabilisable although the paper claims some; the paper's existence line w = 2ζ.
/// The (ζ, ω_n/a) map of where Lemma 2 is wrong.
///
/// # Errors
/// Raster size mismatches.
pub fn region_map_chart(g: &RegionGrid) -> Result<RegionChart> {
    let (nz, nw) = (g.zeta.len(), g.w.len());
    let xr = cell_range(&g.zeta);
    let yr = cell_range(&g.w);
    // Cell flags in grid order; an undecided point is none of them (drawn grey).
    let cells = |f: &dyn Fn(&RegionPoint) -> bool| -> Vec<bool> {
        (0..nw)
            .flat_map(|iw| (0..nz).map(move |iz| (iz, iw)))
            .map(|(iz, iw)| g.point(iz, iw).is_some_and(f))
            .collect()
    };
    let differs = cells(&|p| p.disagreement > 1e-9);
    let never = cells(&|p| p.theta_exact.is_none() && p.theta_paper > 0.0);
    let sup_low = cells(&|p| p.difference > 1e-9);
    let mut shaded = vec![
        Raster::new("θ sets differ", xr, yr, nz, nw, differs)?.color(Rgb(255, 127, 14)),
        Raster::new("paper claims θ, none stabilisable", xr, yr, nz, nw, never)?.color(Rgb::RED),
    ];
    if sup_low.iter().any(|&c| c) {
        let mut r = Raster::new("exact sup below paper's", xr, yr, nz, nw, sup_low)?
            .color(Rgb(148, 103, 189));
        r.lighten = 0.3;
        shaded.push(r);
    }
    if !g.undecided.is_empty() {
        let mut und = vec![false; nz * nw];
        for u in &g.undecided {
            if let Some(c) = und.get_mut(u.index) {
                *c = true;
            }
        }
        shaded.push(Raster::new("undecided", xr, yr, nz, nw, und)?.color(Rgb(127, 127, 127)));
    }
    let line: Vec<(f64, f64)> = g.zeta.iter().map(|&z| (z, 2.0 * z)).collect();
    let routh: Vec<(f64, f64)> = g
        .zeta
        .iter()
        .filter(|&&z| z > 0.0)
        .map(|&z| (z, 0.5 / z))
        .collect();
    Ok(RegionChart {
        title: "Where Lemma 2 is wrong".into(),
        x_label: "ζ".into(),
        y_label: "ω_n/a".into(),
        exact: vec![routh],
        exact_label: "2ζω_n = a (θ = 0 stabilisable only above)".into(),
        paper: vec![line],
        paper_label: "Lemma 2: ω_n = 2ζa (paper: stabilisable above)".into(),
        shaded,
        x_range: Some(xr),
        y_range: Some(yr),
        ..RegionChart::default()
    })
}
