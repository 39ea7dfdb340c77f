use std::time::Instant;
fn main() {
    let p = delaystab::lti::parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    for _ in 0..3 {
        let t = Instant::now();
        let _ = delaystab::stability::gains::stabilizing_gains(&p).unwrap();
        let t1 = t.elapsed();
        let t = Instant::now();
        let _ = delaystab::freq::sensitivity::sensitivity_peaks(&p, 600.0).unwrap();
        let t2 = t.elapsed();
        let t = Instant::now();
        let _ = delaystab::freq::sensitivity::disk_margin(&p, 600.0).unwrap();
        let t3 = t.elapsed();
        let t = Instant::now();
        let _ = delaystab::freq::margins::gain_crossovers(&p, 600.0).unwrap();
        let t4 = t.elapsed();
        let t = Instant::now();
        let _ = delaystab::freq::margins::margins(&p, 600.0).unwrap();
        let t5 = t.elapsed();
        let t = Instant::now();
        let set = delaystab::stability::gains::stabilizing_gains(&p).unwrap();
        let b = delaystab::stability::gains::best_gain(&p, &set).unwrap();
        let t6 = t.elapsed();
        println!("gains {t1:?} peaks {t2:?} disk {t3:?} crossovers {t4:?} margins {t5:?} best {t6:?} {b:?}");
    }
    let p2 = delaystab::lti::parse_plant("2/(3*s-1)*exp(-0.8*s)").unwrap();
    let a = delaystab::stability::gains::analyze(&p2).unwrap();
    println!("{:?} {:?}", a.stabilizing_gains, a.best_gain);
}
