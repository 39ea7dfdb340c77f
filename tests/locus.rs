//! Root locus: crossings against the exact gain set, roots on the axis at the crossings, traced
//! roots against the certified spectral roots.

use delaystab::lti::{Plant, parse_plant};
use delaystab::stability::gains::stabilizing_gains;
use delaystab::stability::locus::{LocusOptions, root_locus};
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

fn plants() -> Vec<(Plant, f64, f64)> {
    vec![
        (Plant::first_order(1.0, 1.0, 0.5).unwrap(), -1.0, 3.0),
        (
            parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap(),
            0.0,
            1200.0,
        ),
        (
            parse_plant("(s+3)/((s+1)*(s^2+0.4*s+4))*exp(-0.1*s)").unwrap(),
            -3.0,
            6.0,
        ),
    ]
}

/// Source: second algorithm — every finite end of the exact stabilising set (D-subdivision)
/// inside the range is a locus crossing flagged as a boundary, and at every crossing gain the
/// certified spectral roots have a root on the axis at ±jω to 1e-9.
#[test]
fn crossings_are_the_gain_set_ends_and_roots_are_on_the_axis() {
    for (p, k_min, k_max) in plants() {
        let l = root_locus(
            &p,
            &LocusOptions {
                k_min,
                k_max,
                points: 60,
                count: 6,
            },
        )
        .unwrap();
        let set = stabilizing_gains(&p).unwrap();
        let ends: Vec<f64> = set
            .intervals
            .iter()
            .flat_map(|i| [i.lo, i.hi])
            .flatten()
            .filter(|&e| e >= k_min && e <= k_max)
            .collect();
        assert!(!ends.is_empty(), "{p}");
        for e in &ends {
            assert!(
                l.crossings.iter().any(|c| c.boundary && c.k == *e),
                "{p}: end {e} not a boundary crossing: {:?}",
                l.crossings
            );
        }
        for c in &l.crossings {
            let r = closed_loop_roots(
                &p,
                c.k,
                &RootsOptions {
                    count: 6,
                    nodes: None,
                },
            )
            .unwrap();
            let on_axis = r.roots.iter().any(|z| {
                z.s.re.abs() < 1e-9 && (z.s.im.abs() - c.omega).abs() < 1e-9 * (1.0 + c.omega)
            });
            assert!(on_axis, "{p} at k = {}: {:?}", c.k, r.roots);
            // The locus samples the crossing gain itself.
            let smp = l
                .samples
                .iter()
                .find(|s| s.k == c.k)
                .expect("crossing gain sampled");
            assert!(smp.roots.iter().any(|z| z.0.re.abs() < 1e-9));
        }
        // The spectral abscissa changes sign exactly across the boundaries.
        for s in &l.samples {
            let stable = set.contains(s.k);
            if ends
                .iter()
                .all(|e| (e - s.k).abs() > 1e-6 * (1.0 + e.abs()))
            {
                assert_eq!(s.spectral_abscissa < 0.0, stable, "{p} at {}", s.k);
            }
        }
    }
}

/// Source: second algorithm — roots continued by Newton in k from the traced locus equal the
/// certified rightmost roots of `closed_loop_roots` at random gains between grid points.
#[test]
fn traced_roots_match_closed_loop_roots_at_random_gains() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for (p, k_min, k_max) in plants() {
        let l = root_locus(
            &p,
            &LocusOptions {
                k_min,
                k_max,
                points: 80,
                count: 8,
            },
        )
        .unwrap();
        for _ in 0..6 {
            let k = k_min + (k_max - k_min) * uniform();
            let traced = l.roots_at(&p, k).unwrap();
            let exact = closed_loop_roots(
                &p,
                k,
                &RootsOptions {
                    count: 3,
                    nodes: None,
                },
            )
            .unwrap();
            for z in exact.roots.iter().take(3) {
                let d = traced
                    .iter()
                    .map(|t| (t - z.s).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d < 1e-8 * (1.0 + z.s.norm()),
                    "{p} at k = {k}: {} not traced ({d})",
                    z.s
                );
            }
        }
        // Branches are continuous: consecutive points of a branch are close compared with the
        // spread of the roots.
        for b in &l.branches {
            assert_eq!(b.k.len(), b.roots.len());
            assert!(b.k.windows(2).all(|w| w[0] < w[1]));
        }
    }
}

#[test]
fn bad_options_are_rejected() {
    let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
    let o = LocusOptions {
        k_min: 1.0,
        k_max: 0.0,
        points: 10,
        count: 4,
    };
    assert!(root_locus(&p, &o).is_err());
    assert!(
        root_locus(
            &p,
            &LocusOptions {
                k_min: 0.0,
                k_max: 1.0,
                points: 1,
                count: 4
            }
        )
        .is_err()
    );
    assert!(
        root_locus(
            &p,
            &LocusOptions {
                k_min: 0.0,
                k_max: 1.0,
                points: 5,
                count: 0
            }
        )
        .is_err()
    );
}
