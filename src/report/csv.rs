//! The one CSV writer of the crate (the `csv` crate: RFC 4180 quoting), and the tables built
//! with it. Numbers are written with Rust's shortest round-trip `Display` form.

use crate::error::{Error, Result};
use crate::models::cstr::CstrInput;
use crate::sim::model::Signal;
use crate::sim::run::{LoopRun, Sample};

/// A CSV table being written to memory.
pub struct Table {
    w: csv::Writer<Vec<u8>>,
}

impl Table {
    /// A table with a header line.
    pub fn new(header: &[&str]) -> Table {
        let mut t = Table {
            w: csv::WriterBuilder::new()
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(Vec::new()),
        };
        t.row(header.iter().copied());
        t
    }

    /// Appends one row (writing to memory cannot fail).
    pub fn row<I, T>(&mut self, fields: I)
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let _ = self.w.write_record(fields);
    }

    /// Appends one row of numbers.
    pub fn numbers(&mut self, fields: &[f64]) {
        self.row(fields.iter().map(|x| x.to_string()));
    }

    /// The text.
    ///
    /// # Errors
    /// [`Error::Io`] if the writer fails to flush (never for memory).
    pub fn finish(self) -> Result<String> {
        let bytes = self
            .w
            .into_inner()
            .map_err(|e| Error::io("(CSV buffer)", e.into_error()))?;
        String::from_utf8(bytes).map_err(|e| {
            Error::io(
                "(CSV buffer)",
                std::io::Error::new(std::io::ErrorKind::InvalidData, e),
            )
        })
    }

    /// The text (memory writers do not fail; an empty string if one did).
    pub fn into_string(self) -> String {
        self.finish().unwrap_or_default()
    }
}

/// The `simulate --csv` table: `t,r,y,u,d` plus `y_hat,e_y` for the predictor, plus `n` (the
/// measurement offset: noise or bias, the controller sees `y + n`; `y` is the plant output)
/// when an input acts on the measurement, plus one column `d_<input>` per reactor input that
/// a disturbance acts on (`d_Tf`, `d_F`, `d_Fjf`, `d_CAf`; one on `Tjf` is `d` itself): the
/// offset of that input from its steady value. `r`, `d`, `n` and `d_<input>` are the sums of
/// every input on that signal, whatever its shape (step, ramp, sine, pwl, noise).
///
/// # Example
/// ```
/// use delaystab::sim::model::Loop;
/// let lp = Loop::from_toml_str("[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n\
///     [controller]\ntype = \"static\"\ngain = 2.0\n[simulation]\nt_end = 1.0\noutput_step = 0.5\n")?;
/// let csv = delaystab::report::csv::simulation(&lp.run()?);
/// assert_eq!(csv.lines().next(), Some("t,r,y,u,d"));
/// assert_eq!(csv.lines().count(), 4); // header + t = 0, 0.5, 1
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn simulation(run: &LoopRun) -> String {
    let pred = run.closed_loop.predictor().is_some();
    let mut reactor: Vec<CstrInput> = Vec::new();
    for i in &run.definition.inputs {
        if let Signal::Reactor(u) = i.signal
            && u != CstrInput::Tjf
            && !reactor.contains(&u)
        {
            reactor.push(u);
        }
    }
    let mut header: Vec<String> = ["t", "r", "y", "u", "d"].map(String::from).to_vec();
    if pred {
        header.extend(["y_hat".to_string(), "e_y".to_string()]);
    }
    let meas = run
        .definition
        .inputs
        .iter()
        .any(|i| i.signal == Signal::Measurement);
    if meas {
        header.push("n".to_string());
    }
    header.extend(reactor.iter().map(|u| format!("d_{}", u.name())));
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new(&h);
    for x in &run.result.samples {
        let mut row = vec![x.t, x.r, x.y, x.u, x.d];
        if pred {
            row.extend([x.y_hat, x.e_y]);
        }
        if meas {
            row.push(run.definition.signal_value(Signal::Measurement, x.t));
        }
        row.extend(
            reactor
                .iter()
                .map(|&u| run.definition.signal_value(Signal::Reactor(u), x.t)),
        );
        t.numbers(&row);
    }
    t.into_string()
}

/// Several labelled runs in one table: `run,t,r,y,u,d,y_hat,e_y` (commas in labels become
/// `;`, so that the table needs no quoting).
pub fn runs(runs: &[(&str, &[Sample])]) -> String {
    let mut t = Table::new(&["run", "t", "r", "y", "u", "d", "y_hat", "e_y"]);
    for (label, samples) in runs {
        for x in samples.iter() {
            let mut row = vec![label.replace(',', ";")];
            row.extend([x.t, x.r, x.y, x.u, x.d, x.y_hat, x.e_y].map(|v| v.to_string()));
            t.row(row);
        }
    }
    t.into_string()
}
