use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::sim::model::Loop;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

fn scenario(tau: f64) -> String {
    format!(
        "[plant]\ntransfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\ndelay = {tau:e}\n\
         [controller]\ntype = \"static\"\ngain = 700.0\n\
         [[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
         [simulation]\nt_end = 5.0\noutput_step = 0.01\n"
    )
}

#[test]
fn scratch() {
    let den = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    let cl = &den + &Poly::constant(0.0646 * 700.0);
    let r0 = cl.roots().unwrap();
    println!("tau0 {:?}", r0);
    for tau in [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 3e-3, 0.01, 0.02, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0] {
        let lp = Loop::from_toml_str(&scenario(tau)).unwrap();
        let t = std::time::Instant::now();
        let sp = lp.spectrum();
        let e1 = t.elapsed();
        let plant = Plant::new(Poly::constant(0.0646), den.clone(), tau).unwrap();
        let sc1 = closed_loop_roots(&plant, 700.0, &RootsOptions { count: 1, nodes: None });
        let sc6 = closed_loop_roots(&plant, 700.0, &RootsOptions { count: 6, nodes: None });
        println!(
            "{tau:e}: det6 {:?} ({e1:?}) | scalar1 {:?} | scalar6 {:?}",
            sp.map(|r| (r.spectral_abscissa, r.nodes, r.roots.last().unwrap().s.re)).map_err(|e| e.to_string()),
            sc1.map(|r| r.spectral_abscissa).map_err(|e| e.to_string()),
            sc6.map(|r| (r.spectral_abscissa, r.roots.last().unwrap().s.re)).map_err(|e| e.to_string()),
        );
    }
}
