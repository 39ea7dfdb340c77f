use delaystab::design::pid::Pid;
use delaystab::design::predictor::pid_closed_loop;
use delaystab::lti::Plant;
use delaystab::lti::ss::{Realization, StateSpace};
use delaystab::poly::Poly;
use delaystab::stability::roots::{RootsOptions, rightmost_roots};

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn scratch() {
    let mut rng = Lcg(7);
    let mut fails = 0;
    let t0 = std::time::Instant::now();
    for i in 0..1 {
        let mut f = || 1.0 + 0.16 * (2.0 * rng.next() - 1.0);
        let num = Poly::new(vec![0.5 * f(), 1.0 * f()]);
        let den = Poly::new(vec![-6.0 * f(), 1.0 * f(), 4.0 * f(), 1.0]);
        let tau = 0.3 * f();
        let plant = Plant::new(num.clone(), den.clone(), tau).unwrap();
        let ss = StateSpace::from_plant(&plant, Realization::Controllable).unwrap();
        let pid = Pid::new(12.0, 7.0, 1.0).unwrap().with_filter(10.0).unwrap();
        let eq = pid_closed_loop(&pid, &ss, tau).unwrap();
        let r = rightmost_roots(&eq, &RootsOptions { count: 1, nodes: None });
        if let Err(e) = r {
            fails += 1;
            if fails < 6 {
                println!("{i}: {:?} {:?} {tau}: {e}", num, den);
                let r6 = rightmost_roots(&eq, &RootsOptions { count: 6, nodes: None });
                println!("   {:?}", r6.map(|r| r.roots.iter().map(|c| c.s).collect::<Vec<_>>()));
            }
        }
    }
    println!("fails {fails} in {:?}", t0.elapsed());
}

fn det(m: &faer::Mat<num_complex::Complex64>) -> num_complex::Complex64 {
    let n = m.nrows();
    let mut a: Vec<Vec<num_complex::Complex64>> = (0..n).map(|i| (0..n).map(|j| m[(i, j)]).collect()).collect();
    let mut d = num_complex::Complex64::new(1.0, 0.0);
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].norm().total_cmp(&a[j][k].norm())).unwrap();
        if p != k { a.swap(p, k); d = -d; }
        d *= a[k][k];
        if a[k][k].norm() == 0.0 { return a[k][k]; }
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n { let v = a[k][j]; a[i][j] -= f * v; }
        }
    }
    d
}

#[test]
fn scratch2() {
    use num_complex::Complex64 as C;
    let num = Poly::new(vec![0.49891396269427674, 1.1458110522896916]);
    let den = Poly::new(vec![-6.780625578225816, 0.9272788836435254, 3.7009657152726265, 1.0]);
    let tau = 0.2652884332379117;
    let plant = Plant::new(num, den, tau).unwrap();
    let ss = StateSpace::from_plant(&plant, Realization::Controllable).unwrap();
    let pid = Pid::new(12.0, 7.0, 1.0).unwrap().with_filter(10.0).unwrap();
    let eq = pid_closed_loop(&pid, &ss, tau).unwrap();
    let (sig, h) = (-0.33195388689621597, 148.09497265484165);
    let pts = [C::new(sig, -h), C::new(h, -h), C::new(h, h), C::new(sig, h)];
    let mut total = 0.0;
    for e in 0..4 {
        let (a, b) = (pts[e], pts[(e + 1) % 4]);
        let m = 200000;
        let mut fa = det(&eq.char_matrix(a));
        for j in 1..=m {
            let z = a + (b - a) * (j as f64 / m as f64);
            let fb = det(&eq.char_matrix(z));
            total += (fb / fa).arg();
            fa = fb;
        }
        println!("edge {e}: {}", total / std::f64::consts::TAU);
    }
    for y in [-148.0, -100.0, -50.0, -10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0, 50.0, 100.0, 148.0] {
        let z = C::new(sig, y);
        println!("{y}: {}", det(&eq.char_matrix(z)));
    }
}
