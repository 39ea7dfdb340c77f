//! One slider move of the designer for the paper's plant: the server's work (validation, every
//! panel's numbers, JSON), with the plant's cached parts warm, as the server runs it. Also the
//! alternative measured for the decision "draw in the page from JSON or SVG from `plot`".
//!
//! Besides criterion's means it prints p50/p95 over a drag of 200 gain values (BENCHMARKS.md).

use criterion::{Criterion, criterion_group, criterion_main};
use delaystab::lti::Plant;
use delaystab::stability::gains::GainSet;
use delaystab_designer::engine::{self, GainSets};
use delaystab_designer::input::*;
use std::collections::HashMap;
use std::hint::black_box;
use std::sync::{Arc, Mutex};

const CSTR: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

/// What the server caches per plant (gain set, unit-gain Nyquist curve, (ki, kd) region), and
/// the keys the page sends back (it holds the curve and the response grid after one answer).
#[derive(Default)]
struct Cache {
    gains: Mutex<HashMap<String, Arc<GainSet>>>,
    curves: Mutex<HashMap<String, Arc<engine::UnitCurve>>>,
    regions: Mutex<HashMap<String, Arc<delaystab::design::pid_region::PidRegion>>>,
    keys: Mutex<(Option<String>, Option<String>)>,
}

impl GainSets for Cache {
    fn gains(&self, p: &Plant) -> Result<Arc<GainSet>, delaystab::Error> {
        let key = p.to_string();
        if let Some(g) = self.gains.lock().unwrap().get(&key) {
            return Ok(g.clone());
        }
        let g = Arc::new(delaystab::stability::gains::stabilizing_gains(p)?);
        self.gains.lock().unwrap().insert(key, g.clone());
        Ok(g)
    }

    fn nyquist_curve(&self, p: &Plant) -> Result<Arc<engine::UnitCurve>, delaystab::Error> {
        let key = p.to_string();
        if let Some(c) = self.curves.lock().unwrap().get(&key) {
            return Ok(c.clone());
        }
        let c = Arc::new(engine::unit_curve(p)?);
        self.curves.lock().unwrap().insert(key, c.clone());
        Ok(c)
    }

    fn pid_region(
        &self,
        d: &engine::Design,
    ) -> Result<Arc<delaystab::design::pid_region::PidRegion>, delaystab::Error> {
        let key = delaystab_designer::pid::region_key(d);
        if let Some(r) = self.regions.lock().unwrap().get(&key) {
            return Ok(r.clone());
        }
        let r = Arc::new(delaystab_designer::pid::compute_region(d)?);
        self.regions.lock().unwrap().insert(key, r.clone());
        Ok(r)
    }
}

fn input(kind: ControllerKind, k: f64) -> DesignInput {
    DesignInput {
        plant: PlantInput {
            form: PlantForm::Expression,
            text: CSTR.into(),
        },
        controller: ControllerInput {
            kind,
            gain: k,
            poles: [-1.0, -3.0, -5.0]
                .iter()
                .map(|&re| Pole { re, im: 0.0 })
                .collect(),
            model_delay: kind.has_predictor().then_some(0.25),
            pid: kind.has_pid().then_some(PidGains {
                kp: 108.0,
                ki: 0.3,
                kd: 0.8,
            }),
        },
        delay: Some(0.25),
        horizon: None,
        disturbance: Some(-2.0),
        seq: Some(1),
        nyquist_key: None,
        grid_key: None,
    }
}

/// The whole request as the server handles it: parse, validate, evaluate, serialise.
fn slider_move(i: &DesignInput, cache: &Cache) -> usize {
    let mut i = i.clone();
    (i.nyquist_key, i.grid_key) = cache.keys.lock().unwrap().clone();
    let d = engine::design(&i).unwrap();
    let e = engine::evaluate(&d, i.seq, cache).unwrap();
    *cache.keys.lock().unwrap() = (
        e.nyquist.as_ref().map(|n| n.key.clone()),
        e.response.as_ref().map(|r| r.grid_key.clone()),
    );
    serde_json::to_vec(&e).unwrap().len()
}

/// The second request of a move: the delay range and the scan margins.
fn robustness(i: &DesignInput) -> usize {
    let d = engine::design(i).unwrap();
    let r = engine::robustness(&d, i.seq).unwrap();
    serde_json::to_vec(&r).unwrap().len()
}

fn percentiles(what: &str, kind: ControllerKind, n: usize, f: &dyn Fn(&DesignInput) -> usize) {
    let mut t = Vec::new();
    for j in 0..n {
        let k = 600.0 + 400.0 * (j as f64 / (n - 1) as f64);
        let i = input(kind, k);
        let s = std::time::Instant::now();
        black_box(f(&i));
        t.push(s.elapsed().as_secs_f64() * 1e3);
    }
    t.sort_by(f64::total_cmp);
    let p = |q: f64| t[((n - 1) as f64 * q).round() as usize];
    println!(
        "designer {what} {kind:?}, k 600→1000, {n} moves: p50 {:.2} ms, p95 {:.2} ms, max {:.2} ms",
        p(0.5),
        p(0.95),
        t[n - 1]
    );
}

fn bench(c: &mut Criterion) {
    let cache = Cache::default();
    for kind in [
        ControllerKind::Static,
        ControllerKind::Predictor,
        ControllerKind::PidPredictor,
    ] {
        let i = input(kind, 600.0);
        slider_move(&i, &cache);
        c.bench_function(&format!("designer/slider_move/{kind:?}"), |b| {
            b.iter(|| slider_move(black_box(&i), &cache))
        });
        percentiles("evaluate", kind, 200, &|i| slider_move(i, &cache));
    }
    for kind in [ControllerKind::Static, ControllerKind::Predictor] {
        percentiles("robustness", kind, 40, &robustness);
    }
    percentiles("robustness", ControllerKind::PidPredictor, 3, &robustness);
    // Parts of a static slider move.
    let d = engine::design(&input(ControllerKind::Static, 600.0)).unwrap();
    let e = engine::evaluate(&d, None, &cache).unwrap();
    println!("designer parts (static, k = 600), µs: {:?}", e.timings_us);
    println!(
        "designer JSON of one answer: {} bytes the first time, {} bytes once the page holds \
         the Nyquist curve and the response grid",
        serde_json::to_vec(&e).unwrap().len(),
        slider_move(&input(ControllerKind::Static, 600.0), &cache)
    );
    // The alternative: the library's SVG figures for the same move.
    let view = engine::plant_view(&d.plant).unwrap();
    c.bench_function("designer/figures_svg/Static", |b| {
        b.iter(|| engine::figures(black_box(&d), &view).unwrap().len())
    });
    c.bench_function("designer/plant_view", |b| {
        b.iter(|| engine::plant_view(black_box(&d.plant)).unwrap().chart.nx)
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
