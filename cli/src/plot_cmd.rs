//! `delaystab plot nyquist|roots|chart|response ... --out FILE.svg`: one figure per call, SVG
//! (PNG when FILE ends in `.png`). The figures are built by `delaystab::report::figures`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use delaystab::report::figures::{
    ChartFigureOptions, Figure, NyquistData, ResponseOptions, ResponseRun, RootMapData,
    nyquist_figure, response_figure, root_map_figure, stability_chart_figure,
};
use delaystab::stability::chart::{ChartOptions, default_window, stability_chart_data};

/// Draw a figure: Nyquist diagram, root map, (τ, k) stability chart, or a scenario's response.
#[derive(Args, Debug)]
pub struct PlotCommand {
    #[command(subcommand)]
    pub kind: PlotKind,
}

/// The figure kinds.
#[derive(Subcommand, Debug)]
pub enum PlotKind {
    /// Nyquist diagram of k·G(jω)e^(−jωτ) with −1, the direction of travel and the real-axis
    /// crossings (the paper's Fig. 4 for the CSTR and --gain 600).
    Nyquist {
        #[command(flatten)]
        plant: crate::cli::PlantArg,
        /// The loop's controller: --gain K (u = r − k·y), a PID or any C(s).
        #[command(flatten)]
        controller: crate::loop_args::LoopArgs,
        /// Lowest frequency (default: 10⁻³ × the smallest pole modulus).
        #[arg(long, allow_hyphen_values = true)]
        w_min: Option<f64>,
        /// Highest frequency (default: 10² × the largest pole modulus).
        #[arg(long, allow_hyphen_values = true)]
        w_max: Option<f64>,
        /// Output file (.svg, or .png for PNG).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Rightmost closed-loop roots of D(s) + k·N(s)e^(−τs) in the complex plane (repeat
    /// --gain to compare gains).
    Roots {
        #[command(flatten)]
        plant: crate::cli::PlantArg,
        /// Static gain k (repeatable).
        #[arg(long = "gain", required = true, allow_hyphen_values = true)]
        gains: Vec<f64>,
        /// Number of rightmost roots per gain.
        #[arg(long, default_value_t = 8)]
        count: usize,
        /// Output file (.svg, or .png for PNG).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Stability chart in the (τ, k) plane: D-subdivision curves, the exactly stable region,
    /// the paper's bound τ* and Corollary 1's interval. The plant's delay is varied; its own
    /// delay only places Corollary 1's interval (and the --gain mark).
    Chart {
        #[command(flatten)]
        plant: crate::cli::PlantArg,
        /// Largest delay shown (default: 1.6 × the paper's bound, or a plant-based scale).
        #[arg(long, allow_hyphen_values = true)]
        tau_max: Option<f64>,
        /// Lowest gain shown (default from the exact gain sets).
        #[arg(long, allow_hyphen_values = true)]
        k_min: Option<f64>,
        /// Highest gain shown.
        #[arg(long, allow_hyphen_values = true)]
        k_max: Option<f64>,
        /// Raster columns (along τ).
        #[arg(long, default_value_t = 200)]
        nx: usize,
        /// Raster rows (along k).
        #[arg(long, default_value_t = 200)]
        ny: usize,
        /// Mark the operating point (plant's delay, K).
        #[arg(long, allow_hyphen_values = true)]
        gain: Option<f64>,
        /// Output file (.svg, or .png for PNG).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Time response of one or more scenario files, overlaid (legend: the file stems): y, r
    /// and ŷ; u; and the prediction error ŷ − y when a controller has a predictor.
    Response {
        /// The scenarios (TOML), one or more.
        #[arg(value_name = "SCENARIO.toml", required = true, num_args = 1..)]
        scenarios: Vec<PathBuf>,
        /// Override a scenario key in every scenario before it is read, KEY=VALUE
        /// (repeatable), e.g. --set simulation.t_end=60; keys: docs/scenario.md.
        #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
        set: Vec<String>,
        /// Output file (.svg, or .png for PNG).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
}

/// Builds and writes the figure; returns the text to print ("wrote FILE" and the caption).
///
/// # Errors
/// Invalid plants, gains, windows or scenarios (input errors: exit status 2), and I/O errors.
pub fn run(cmd: &PlotCommand) -> Result<String> {
    let target = match &cmd.kind {
        PlotKind::Nyquist { out, .. }
        | PlotKind::Roots { out, .. }
        | PlotKind::Chart { out, .. }
        | PlotKind::Response { out, .. } => out,
    };
    crate::paths::check_output("--out", target, &crate::paths::FIGURE_EXTS)?;
    let (fig, out): (Figure, &PathBuf) = match &cmd.kind {
        PlotKind::Nyquist {
            plant,
            controller,
            w_min,
            w_max,
            out,
        } => {
            let p = plant.plant()?;
            let (_, lt) = controller.loop_transfer(&p, None)?;
            let band = match (w_min, w_max) {
                (None, None) => None,
                (lo, hi) => {
                    let auto = delaystab::freq::nyquist::default_band(&lt.plant)?;
                    Some((lo.unwrap_or(auto.0), hi.unwrap_or(auto.1)))
                }
            };
            (
                nyquist_figure(&NyquistData::compute(&lt.plant, lt.gain, band)?)?,
                out,
            )
        }
        PlotKind::Roots {
            plant,
            gains,
            count,
            out,
        } => {
            let p = plant.plant()?;
            for k in gains {
                crate::cli::check_gain(&p, *k)?;
            }
            (
                root_map_figure(&RootMapData::compute(&p, gains, *count)?)?,
                out,
            )
        }
        PlotKind::Chart {
            plant,
            tau_max,
            k_min,
            k_max,
            nx,
            ny,
            gain,
            out,
        } => {
            let p = plant.plant()?;
            let ((t0, t_auto), (k_lo, k_hi)) = default_window(&p)?;
            let mut opts = ChartOptions::new(
                (t0, tau_max.unwrap_or(t_auto)),
                (k_min.unwrap_or(k_lo), k_max.unwrap_or(k_hi)),
            )
            .raster(*nx, *ny);
            if opts.k_range.0 >= opts.k_range.1 {
                // Only one end given and it lies beyond the automatic other end.
                let span = (opts.k_range.0.abs() + opts.k_range.1.abs()).max(1.0);
                match (k_min, k_max) {
                    (Some(_), None) => opts.k_range.1 = opts.k_range.0 + span,
                    (None, Some(_)) => opts.k_range.0 = opts.k_range.1 - span,
                    _ => {}
                }
            }
            let data = stability_chart_data(&p, &opts)?;
            let fopts = ChartFigureOptions {
                operating_point: gain.map(|k| (p.delay(), k)),
                ..ChartFigureOptions::default()
            };
            (stability_chart_figure(&data, &fopts)?, out)
        }
        PlotKind::Response {
            scenarios,
            set,
            out,
        } => {
            // Every file is read and checked before anything is simulated.
            let loops = scenarios
                .iter()
                .map(|p| crate::cli::load_scenario(p, set))
                .collect::<anyhow::Result<Vec<_>>>()?;
            let mut names: Vec<String> = Vec::new();
            let mut results = Vec::new();
            for (p, lp) in scenarios.iter().zip(&loops) {
                let res = lp
                    .simulate()
                    .with_context(|| format!("simulating {}", p.display()))?;
                names.push(stem_label(p, &names));
                results.push(res);
            }
            let opts = ResponseOptions {
                title: format!("Closed-loop response: {}", names.join(", ")),
                error: true,
                ..ResponseOptions::default()
            };
            let runs: Vec<ResponseRun> = names
                .iter()
                .zip(&results)
                .map(|(name, res)| ResponseRun {
                    label: name,
                    samples: &res.samples,
                })
                .collect();
            (response_figure(&runs, &opts)?, out)
        }
    };
    fig.write(out)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(format!("wrote {}\n{}\n", out.display(), fig.caption))
}

/// The legend label of a scenario: its file stem, made unique with ` (2)`, ` (3)`, ... when
/// two files share a stem.
fn stem_label(path: &std::path::Path, taken: &[String]) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    let mut label = stem.clone();
    let mut k = 2;
    while taken.contains(&label) {
        label = format!("{stem} ({k})");
        k += 1;
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(subcommand)]
        kind: PlotKind,
    }

    fn parse(args: &[&str]) -> PlotCommand {
        let t = T::try_parse_from(std::iter::once("plot").chain(args.iter().copied())).unwrap();
        PlotCommand { kind: t.kind }
    }

    const CSTR: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

    /// `name` inside the test's own scratch folder.
    fn tmp(dir: &tempfile::TempDir, name: &str) -> String {
        dir.path().join(name).to_string_lossy().into_owned()
    }

    #[test]
    fn nyquist_roots_chart_write_files() {
        let scratch = tempfile::TempDir::new().unwrap();
        for (args, file, label) in [
            (vec!["nyquist", CSTR, "--gain", "600"], "n.svg", "k = 600"),
            (
                vec![
                    "roots", CSTR, "--gain", "600", "--gain", "1000", "--count", "4",
                ],
                "r.svg",
                "k = 1000",
            ),
            (
                vec!["chart", CSTR, "--nx", "20", "--ny", "20", "--gain", "600"],
                "c.svg",
                "τ* = 0.4903",
            ),
            (
                vec![
                    "chart",
                    "--first-order",
                    "1,1,0.3",
                    "--k-min",
                    "-1",
                    "--tau-max",
                    "2",
                    "--nx",
                    "8",
                    "--ny",
                    "8",
                ],
                "c1.png",
                "",
            ),
        ] {
            let out = tmp(&scratch, file);
            let mut a = args.clone();
            a.extend(["--out", &out]);
            let msg = run(&parse(&a)).unwrap();
            assert!(msg.starts_with(&format!("wrote {out}")), "{msg}");
            let bytes = std::fs::read(&out).unwrap();
            if file.ends_with(".png") {
                assert_eq!(&bytes[..4], b"\x89PNG");
            } else {
                assert!(String::from_utf8(bytes).unwrap().contains(label), "{file}");
            }
        }
    }

    #[test]
    fn bad_input_is_an_input_error() {
        let scratch = tempfile::TempDir::new().unwrap();
        let out = tmp(&scratch, "bad.svg");
        for args in [
            vec!["nyquist", CSTR, "--gain", "nan"],
            vec!["nyquist", CSTR, "--gain", "600", "--w-min", "-1"],
            vec!["chart", CSTR, "--tau-max", "-1"],
            vec!["chart", CSTR, "--nx", "0"],
            vec!["roots", CSTR, "--gain", "600", "--count", "0"],
            vec!["response", "/nonexistent/scenario.toml"],
        ] {
            let mut a = args.clone();
            a.extend(["--out", &out]);
            let e = run(&parse(&a)).unwrap_err();
            let input = e
                .chain()
                .find_map(|c| c.downcast_ref::<delaystab::Error>())
                .is_some_and(|d| d.is_input_error());
            assert!(input, "{args:?}: {e:#}");
        }
    }

    #[test]
    fn response_from_scenario_file() {
        let scratch = tempfile::TempDir::new().unwrap();
        let sc = tmp(&scratch, "s.toml");
        std::fs::write(
            &sc,
            "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.2\n[controller]\ntype = \"static\"\n\
             gain = 2.0\n[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
             [simulation]\nt_end = 5.0\n",
        )
        .unwrap();
        let out = tmp(&scratch, "resp.svg");
        run(&parse(&["response", &sc, "--out", &out])).unwrap();
        let svg = std::fs::read_to_string(&out).unwrap();
        assert!(svg.contains("input u") && svg.contains("Closed-loop response: s"));
    }
}
