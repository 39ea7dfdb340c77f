//! `delaystab designer [PLANT] [--port P] [--no-open] [--listen ADDR]`: the interactive
//! designer in the browser (a loopback HTTP server with one embedded page).

use anyhow::{Context, Result};
use clap::Args;
use delaystab_designer::input::{PlantForm, PlantInput};

/// Arguments of `delaystab designer`.
#[derive(Args, Debug)]
pub struct DesignerArgs {
    #[command(flatten)]
    pub plant: crate::cli::PlantArg,
    /// Port to listen on (0: any free port).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Do not open the page in a browser.
    #[arg(long)]
    pub no_open: bool,
    /// Listen on this address instead of 127.0.0.1 (reachable from other machines: a warning
    /// is printed).
    #[arg(long, value_name = "ADDR")]
    pub listen: Option<std::net::IpAddr>,
}

/// Checks the plant (exit 2 when bad), then serves until interrupted.
///
/// # Errors
/// A bad plant (input error) or a port that cannot be bound.
pub fn run(a: &DesignerArgs) -> Result<String> {
    let given = [
        (PlantForm::Expression, &a.plant.expr),
        (PlantForm::FirstOrder, &a.plant.first_order),
        (PlantForm::ThirdOrder, &a.plant.third_order),
    ]
    .into_iter()
    .find_map(|(form, text)| text.as_ref().map(|t| (form, t.clone())));
    let plant = match given {
        Some((form, text)) => {
            a.plant.plant()?;
            Some(PlantInput { form, text })
        }
        None => None,
    };
    let opts = delaystab_designer::ServeOptions {
        port: a.port,
        listen: a
            .listen
            .unwrap_or(std::net::IpAddr::V4(std::net::Ipv4Addr::LOCALHOST)),
        plant,
    };
    delaystab_designer::serve(&opts, !a.no_open)
        .with_context(|| format!("cannot serve on {}:{}", opts.listen, opts.port))?;
    Ok(String::new())
}
