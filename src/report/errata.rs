//! The paper's errata as the report states them: the one place in the code that quotes the
//! project's `ERRATA.md` (numbered as there).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible
//!   complex conjugate poles and time delay*, and the project's `ERRATA.md` (items 1–9).

/// One erratum: its number in `ERRATA.md` and what the tool does about it (plain text;
/// `` `code` `` spans are shown as code).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Erratum {
    /// Number in `ERRATA.md`.
    pub number: u8,
    /// What is wrong in the paper and what is done here.
    pub text: &'static str,
}

/// Every erratum, in order.
pub const ERRATA: [Erratum; 9] = [
    Erratum {
        number: 1,
        text: "Eq. (4) prints s² − 2ζω_n s + ω_n²; the stable form with + is used (eq. 9).",
    },
    Erratum {
        number: 2,
        text: "Corollary 1 omits α: gains are |D(jω)|/α (533.20 < k < 926.70).",
    },
    Erratum {
        number: 3,
        text: "Note 2: the bound is 1/a − 2b/(b² + b_i²) and the ω² coefficient 2(b² − b_i²); both \
               are implemented corrected.",
    },
    Erratum {
        number: 4,
        text: "Lemma 2's proof is a small-frequency approximation: the exact gain set decides (see \
               `delaystab region`).",
    },
    Erratum {
        number: 5,
        text: "Energy balance: (−ΔH)/(ρc_p), Arrhenius in °R.",
    },
    Erratum {
        number: 6,
        text: "Table 2 is not a steady state of the model; the printed transfer function cannot be \
               obtained from it (table above).",
    },
    Erratum {
        number: 7,
        text: "F is realisation-dependent (table above).",
    },
    Erratum {
        number: 8,
        text: "Fig. 7's structure is not stated: read as the PID's output being the \
               predictor–controller's reference.",
    },
    Erratum {
        number: 9,
        text: "No initial conditions or uncertainty directions are given: the choices are stated \
               beside each figure.",
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: `ERRATA.md` numbers its items 1–9 in order.
    #[test]
    fn numbered_in_order() {
        for (i, e) in ERRATA.iter().enumerate() {
            assert_eq!(usize::from(e.number), i + 1);
            assert!(e.text.ends_with('.'), "{}", e.text);
        }
    }
}
