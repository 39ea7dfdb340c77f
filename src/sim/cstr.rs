//! The jacketed CSTR of the paper's Section 4: nonlinear model, all steady states,
//! linearisation, and the comparison with the paper's printed transfer function.
//!
//! ## The model
//!
//! An exothermic first-order reaction A → B (propylene oxide hydrolysis to propylene glycol)
//! in a cooled, perfectly mixed tank. States `x = [C_A, T, T_j]`:
//!
//! ```text
//! dC_A/dt = F/V (C_Af − C_A) − k(T) C_A
//! dT/dt   = F/V (T_f − T) + (ΔH/ρc_p) k(T) C_A − UA/(V ρc_p) (T − T_j)
//! dT_j/dt = F_jf/V_j (T_jf − T_j) + UA/(V_j ρ_j c_pj) (T − T_j)
//! k(T)    = k₀ exp(−E / (R (T + 459.67)))
//! ```
//!
//! | symbol | field | default | unit |
//! |---|---|---|---|
//! | reactor volume | `V` | 85 | ft³ |
//! | activation energy (magnitude) | `E` | 32 400 | Btu/lbmol |
//! | heat-transfer coefficient | `U` | 75 | Btu/(h ft² °F) |
//! | heat of reaction (magnitude, exothermic > 0) | `dH` | 39 000 | Btu/lbmol |
//! | heat-transfer area | `A` | 88 | ft² |
//! | frequency factor | `k0` | 16.96·10¹² | 1/h |
//! | gas constant | `R` | 1.987 | Btu/(lbmol °R) |
//! | jacket volume | `Vj` | 21.25 | ft³ |
//! | ρc_p of the reactor contents | `rho_cp` | 53.25 | Btu/(ft³ °F) |
//! | ρ_j c_pj of the coolant | `rhoj_cpj` | 55.6 | Btu/(ft³ °F) |
//! | feed concentration | `CAf` | 0.132 | lbmol/ft³ |
//! | feed flow | `F` | 340 | ft³/h |
//! | coolant flow | `Fjf` | 28.75 | ft³/h |
//! | feed temperature | `Tf` | 60 | °F |
//! | coolant inlet temperature (manipulated) | `Tjf` | 50 | °F |
//!
//! Table 1 of the paper prints the unit of `U` as Btu/(h °F); it is a coefficient per unit
//! area (Btu/(h ft² °F)), so that `UA = 75 · 88 = 6600 Btu/(h °F)` is the conductance that
//! enters the balances. The mass balance alone (independent of UA) puts Table 2's
//! `C_A = 0.066` at `T ≈ 101.1 °F` (k(101.1 °F) = 3.991 1/h against F/V·(C_Af/C_A − 1) = 4),
//! which confirms `k0`, `E`, `R` and the °F→°R conversion; no single value of UA makes
//! Table 2 consistent (see [`compare_with_paper`] and ERRATA 6).
//!
//! Temperatures are in °F; the Arrhenius term uses the absolute temperature
//! `T + 459.67` °R. Time is in hours.
//!
//! ## Errata applied
//! - **ERRATA 5**: the heat-generation term is `(−ΔH)/(ρc_p) k C_A` (the paper prints
//!   `/(RT)`, which is dimensionally wrong); the Arrhenius temperature is absolute.
//! - **ERRATA 6**: Table 2 is *not* a steady state of these balances with Table 1's
//!   parameters. [`compare_with_paper`] quantifies this: the jacket balance at Table 2's point
//!   is off by ≈ 250.8 °F/h; Table 2's `(C_A, T)` is a steady state only for a coolant inlet
//!   near 0 °F (0.04 °F for T = 101.1 °F with the mass balance's C_A = 0.06607; 0.81 °F
//!   with the printed C_A = 0.066), and then `T_j ≈ 81.4 °F`, not 55 °F. The physical gain T_jf → C_A is
//!   **negative** at every operating point: the numerator of `C_A(s)/T_jf(s)` is
//!   `J₁₂ J₂₃ F_jf/V_j` with `J₁₂ = −k'(T) C_A < 0` and `J₂₃ = UA/(Vρc_p) > 0`
//!   (a warmer coolant speeds the reaction and consumes more A), while the paper prints
//!   `+0.0646`.
//!
//! ## Steady states
//! Eliminating `C_A` from the mass balance and `T_j` from the jacket balance,
//! `C_A(T) = F C_Af / (F + V k(T))`, `T_j(T) = (F_jf ρ_jc_pj T_jf + UA T)/(F_jf ρ_jc_pj + UA)`,
//! leaves one equation in T, the heat balance `Q_g(T) = Q_r(T)` (Btu/h) with
//!
//! ```text
//! Q_g(T) = ΔH F C_Af · V k(T) / (F + V k(T))          (heat generated, sigmoidal in T)
//! Q_r(T) = F ρc_p (T − T_f) + UA_eff (T − T_jf)       (heat removed, a straight line)
//! UA_eff = UA · F_jf ρ_jc_pj / (UA + F_jf ρ_jc_pj)   (wall and coolant in series)
//! ```
//!
//! **Search range.** For ΔH ≥ 0, `0 ≤ Q_g < ΔH F C_Af` (complete conversion bounds the heat
//! released), and `Q_r` is increasing with slope `s_r = Fρc_p + UA_eff > 0`. Hence every
//! steady state satisfies `T₀ ≤ T < T₀ + ΔH F C_Af / s_r`, where `T₀ = (Fρc_p T_f +
//! UA_eff T_jf)/s_r` is the no-reaction temperature (a weighted mean of `T_f` and `T_jf`).
//! (For ΔH < 0 the interval lies below `T₀`.) This range is exact, not a guess: it contains
//! all steady states for any parameters, and `Q_g − Q_r` has strict opposite signs at its
//! (slightly padded) ends. See [`steady_state_range`].
//!
//! **Root finding.** `Q_g − Q_r` is sampled on a fine grid; the zeros of its derivative
//! (analytic) are refined by bisection, splitting the range into pieces on which `Q_g − Q_r`
//! is monotone; every piece with a sign change holds exactly one steady state, refined by
//! bisection to adjacent floating-point numbers. Close pairs near a fold are thus not
//! missed. Each state is reported with the eigenvalues of the Jacobian (faer) and its
//! stability, ordered by increasing T.
//!
//! **Residual scaling.** [`SteadyState::residual`] is `maxᵢ |fᵢ(x)| / sᵢ`, where `sᵢ` is the
//! sum of the absolute values of the terms of balance i at x (the size of what cancels);
//! it is below 1e-12 in practice and always below 1e-9.
//!
//! ## Linearisation
//! [`jacobian`] and [`input_jacobian`] are analytic. [`transfer_function`] returns
//! `G(s) = c (sI − J)⁻¹ b` with `det(sI − J)` and `adj(sI − J)` from the
//! Faddeev–LeVerrier recursion (exact for 3×3), as a [`Plant`] with the measurement delay on
//! `C_A` (default [`MEASUREMENT_DELAY`] = 0.25 h, the paper's value).
//!
//! ## References
//! - B. W. Bequette, *Process Control: Modeling, Design, and Simulation*, Prentice Hall,
//!   2003 (the propylene-glycol jacketed CSTR; Jacobian linearisation).
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible
//!   complex conjugate poles and time delay*, Section 4, Tables 1–2 (the example), with the
//!   project's ERRATA 5–6.
//! - C. van Heerden, "Autothermic processes", *Ind. Eng. Chem.* 45 (1953) 1242–1247 (heat
//!   generation/removal picture and the slope condition for steady-state stability).
//! - U. J. J. Le Verrier (1840) / D. K. Faddeev, I. S. Sominsky, *Problems in Higher Algebra*
//!   (1949): the characteristic-polynomial and adjugate recursion.

use crate::error::{Error, Result, finite};
use crate::lti::Plant;
use crate::poly::{Poly, sort_roots};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Offset from °F to °R: `T_abs = T + 459.67`.
pub const RANKINE_OFFSET: f64 = 459.67;

/// The paper's measurement delay on `C_A`, 0.25 h (Section 4).
pub const MEASUREMENT_DELAY: f64 = 0.25;

/// Table 2's operating point `[C_A, T, T_j]` = [0.066 lbmol/ft³, 101.1 °F, 55 °F].
pub const TABLE2_STATE: [f64; 3] = [0.066, 101.1, 55.0];

/// Constraint on a parameter value, checked by [`CstrParams::set`] and
/// [`CstrParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Constraint {
    Positive,
    NonNegative,
    Finite,
    /// Above absolute zero (°F).
    Temperature,
}

impl Constraint {
    fn check(self, name: &str, x: f64) -> Result<f64> {
        let x = finite(name, x)?;
        let ok = match self {
            Constraint::Positive => x > 0.0,
            Constraint::NonNegative => x >= 0.0,
            Constraint::Finite => true,
            Constraint::Temperature => x > -RANKINE_OFFSET,
        };
        if ok {
            Ok(x)
        } else {
            let what = match self {
                Constraint::Positive => "must be > 0".to_string(),
                Constraint::NonNegative => "must be ≥ 0".to_string(),
                Constraint::Finite => "must be finite".to_string(),
                Constraint::Temperature => {
                    format!("must be above absolute zero (> −{RANKINE_OFFSET} °F)")
                }
            };
            Err(Error::invalid(name, format!("{what}, got {x}")))
        }
    }
}

/// Defines [`CstrParams`], its serde mirror and the name table from one list.
macro_rules! cstr_params {
    ($( $(#[$doc:meta])* $name:ident = $default:expr, $c:ident; )*) => {
        /// Parameters (Table 1) and inputs (Table 2) of the CSTR. Field names are the
        /// `--set NAME=VALUE` / scenario contract; `E` and `dH` are positive magnitudes.
        ///
        /// Deserialising (TOML/JSON) accepts any subset of the fields (the rest take the
        /// tables' defaults), rejects unknown names and validates every value.
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(try_from = "RawCstrParams")]
        pub struct CstrParams {
            $( $(#[$doc])* pub $name: f64, )*
        }

        #[allow(non_snake_case)]
        #[derive(Deserialize)]
        #[serde(default, deny_unknown_fields)]
        struct RawCstrParams {
            $( $name: f64, )*
        }

        impl Default for RawCstrParams {
            fn default() -> Self {
                RawCstrParams { $( $name: $default, )* }
            }
        }

        impl TryFrom<RawCstrParams> for CstrParams {
            type Error = Error;
            fn try_from(r: RawCstrParams) -> Result<CstrParams> {
                let p = CstrParams { $( $name: r.$name, )* };
                p.validate()?;
                Ok(p)
            }
        }

        impl Default for CstrParams {
            /// Table 1 parameters with Table 2 inputs.
            fn default() -> Self {
                CstrParams { $( $name: $default, )* }
            }
        }

        impl CstrParams {
            /// The parameter names, in the contract's order.
            pub const NAMES: &'static [&'static str] = &[$( stringify!($name), )*];

            fn slot(&mut self, name: &str) -> Option<(&mut f64, Constraint)> {
                match name {
                    $( stringify!($name) => Some((&mut self.$name, Constraint::$c)), )*
                    _ => None,
                }
            }

            /// Checks every value: finite, volumes/flows/ρc_p/k₀/R positive, E, U, A, C_Af
            /// non-negative, temperatures above absolute zero.
            ///
            /// # Errors
            /// [`Error::InvalidParameter`] naming the first offending parameter.
            pub fn validate(&self) -> Result<()> {
                $( Constraint::$c.check(stringify!($name), self.$name)?; )*
                Ok(())
            }
        }
    };
}

cstr_params! {
    /// Reactor volume V (ft³).
    V = 85.0, Positive;
    /// Activation energy E = −ΔE (Btu/lbmol), positive magnitude.
    E = 32400.0, NonNegative;
    /// Heat-transfer coefficient U (Btu/(h ft² °F)).
    U = 75.0, NonNegative;
    /// Heat of reaction magnitude −ΔH (Btu/lbmol); positive for the exothermic reaction.
    dH = 39000.0, Finite;
    /// Heat-transfer area A (ft²).
    A = 88.0, NonNegative;
    /// Frequency factor k₀ (1/h).
    k0 = 16.96e12, Positive;
    /// Gas constant R (Btu/(lbmol °R)).
    R = 1.987, Positive;
    /// Jacket volume V_j (ft³).
    Vj = 21.25, Positive;
    /// ρc_p of the reactor contents (Btu/(ft³ °F)).
    rho_cp = 53.25, Positive;
    /// ρ_j c_pj of the coolant (Btu/(ft³ °F)).
    rhoj_cpj = 55.6, Positive;
    /// Feed concentration C_Af (lbmol/ft³).
    CAf = 0.132, NonNegative;
    /// Feed flow F (ft³/h).
    F = 340.0, Positive;
    /// Coolant flow F_jf (ft³/h).
    Fjf = 28.75, Positive;
    /// Feed temperature T_f (°F).
    Tf = 60.0, Temperature;
    /// Coolant inlet temperature T_jf (°F), the manipulated input.
    Tjf = 50.0, Temperature;
}

impl CstrParams {
    /// Sets parameter `name` (one of [`CstrParams::NAMES`], exact spelling) to `value`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown name (the message lists the known ones)
    /// or a value violating the parameter's constraint; `self` is then unchanged.
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::cstr::CstrParams;
    /// let mut p = CstrParams::default();
    /// p.set("Tjf", 0.8).unwrap();
    /// assert_eq!(p.Tjf, 0.8);
    /// assert!(p.set("Tjj", 1.0).is_err());
    /// assert!(p.set("V", -1.0).is_err());
    /// ```
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let known = Self::NAMES.join(", ");
        let (slot, c) = self.slot(name).ok_or_else(|| {
            Error::invalid(name, format!("unknown CSTR parameter (known: {known})"))
        })?;
        *slot = c.check(name, value)?;
        Ok(())
    }

    /// Applies one `NAME=VALUE` assignment (the `--set` syntax).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a missing `=`, a value that is not a number, or as
    /// [`CstrParams::set`].
    pub fn apply_assignment(&mut self, assignment: &str) -> Result<()> {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| Error::invalid(assignment, "expected NAME=VALUE"))?;
        let (name, value) = (name.trim(), value.trim());
        let x: f64 = value
            .parse()
            .map_err(|_| Error::invalid(name, format!("`{value}` is not a number")))?;
        self.set(name, x)
    }

    /// Value of parameter `name`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown name.
    pub fn get(&self, name: &str) -> Result<f64> {
        let mut copy = *self;
        copy.slot(name)
            .map(|(v, _)| *v)
            .ok_or_else(|| Error::invalid(name, "unknown CSTR parameter"))
    }

    /// Overall conductance UA (Btu/(h °F)).
    pub fn ua(&self) -> f64 {
        self.U * self.A
    }

    /// Conductance from reactor to coolant inlet at steady state, wall and coolant flow in
    /// series: `UA·F_jf ρ_jc_pj/(UA + F_jf ρ_jc_pj)` (Btu/(h °F)).
    pub fn ua_eff(&self) -> f64 {
        let ua = self.ua();
        let wj = self.Fjf * self.rhoj_cpj;
        if ua + wj == 0.0 {
            0.0
        } else {
            ua * wj / (ua + wj)
        }
    }

    /// Value of input `u`.
    pub fn input(&self, u: CstrInput) -> f64 {
        match u {
            CstrInput::Tjf => self.Tjf,
            CstrInput::F => self.F,
            CstrInput::Fjf => self.Fjf,
            CstrInput::CAf => self.CAf,
            CstrInput::Tf => self.Tf,
        }
    }
}

/// The CSTR's inputs, in the order of the columns of [`input_jacobian`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CstrInput {
    /// Coolant inlet temperature T_jf (°F), the manipulated variable.
    Tjf,
    /// Feed flow F (ft³/h).
    F,
    /// Coolant flow F_jf (ft³/h).
    Fjf,
    /// Feed concentration C_Af (lbmol/ft³).
    CAf,
    /// Feed temperature T_f (°F).
    Tf,
}

impl CstrInput {
    /// All inputs in column order.
    pub const ALL: [CstrInput; 5] = [
        CstrInput::Tjf,
        CstrInput::F,
        CstrInput::Fjf,
        CstrInput::CAf,
        CstrInput::Tf,
    ];

    /// The contract name (`"Tjf"`, `"F"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            CstrInput::Tjf => "Tjf",
            CstrInput::F => "F",
            CstrInput::Fjf => "Fjf",
            CstrInput::CAf => "CAf",
            CstrInput::Tf => "Tf",
        }
    }
}

impl std::str::FromStr for CstrInput {
    type Err = Error;
    /// Parses a contract name, case-insensitively.
    fn from_str(s: &str) -> Result<Self> {
        CstrInput::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| Error::invalid(s, "unknown CSTR input (known: Tjf, F, Fjf, CAf, Tf)"))
    }
}

/// The CSTR's outputs (its states).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CstrOutput {
    /// Concentration C_A (lbmol/ft³), measured with the delay.
    CA,
    /// Reactor temperature T (°F).
    T,
    /// Jacket temperature T_j (°F).
    Tj,
}

impl CstrOutput {
    /// All outputs in state order.
    pub const ALL: [CstrOutput; 3] = [CstrOutput::CA, CstrOutput::T, CstrOutput::Tj];

    /// The contract name (`"CA"`, `"T"`, `"Tj"`).
    pub fn name(self) -> &'static str {
        match self {
            CstrOutput::CA => "CA",
            CstrOutput::T => "T",
            CstrOutput::Tj => "Tj",
        }
    }

    /// Index of this output in the state vector.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::str::FromStr for CstrOutput {
    type Err = Error;
    /// Parses a contract name, case-insensitively.
    fn from_str(s: &str) -> Result<Self> {
        CstrOutput::ALL
            .into_iter()
            .find(|y| y.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| Error::invalid(s, "unknown CSTR output (known: CA, T, Tj)"))
    }
}

/// Rate constant `k(T) = k₀ exp(−E/(R(T + 459.67)))` (1/h); 0 at or below absolute zero.
pub fn rate_constant(p: &CstrParams, t: f64) -> f64 {
    let ta = t + RANKINE_OFFSET;
    if ta <= 0.0 {
        0.0
    } else {
        p.k0 * (-p.E / (p.R * ta)).exp()
    }
}

/// `dk/dT = k E/(R T_abs²)` (1/(h °F)).
fn rate_constant_slope(p: &CstrParams, t: f64) -> f64 {
    let ta = t + RANKINE_OFFSET;
    if ta <= 0.0 {
        0.0
    } else {
        rate_constant(p, t) * p.E / (p.R * ta * ta)
    }
}

/// The three balances (Section 4 with ERRATA 5): `dx/dt` for `x = [C_A, T, T_j]`, with the
/// inputs taken from `p`.
///
/// # Example
/// ```
/// use delaystab::sim::cstr::{CstrParams, rhs};
/// // ERRATA 6: Table 2 is not a steady state; the jacket balance is off by ≈ 250.8 °F/h.
/// let f = rhs(&CstrParams::default(), &[0.066, 101.1, 55.0]);
/// assert!((f[2] - 250.8).abs() < 0.1);
/// ```
pub fn rhs(p: &CstrParams, x: &[f64; 3]) -> [f64; 3] {
    let [ca, t, tj] = *x;
    let r = rate_constant(p, t) * ca;
    let ua = p.ua();
    [
        p.F / p.V * (p.CAf - ca) - r,
        p.F / p.V * (p.Tf - t) + p.dH / p.rho_cp * r - ua / (p.V * p.rho_cp) * (t - tj),
        p.Fjf / p.Vj * (p.Tjf - tj) + ua / (p.Vj * p.rhoj_cpj) * (t - tj),
    ]
}

/// Sum of the absolute values of the terms of each balance at `x`: the scale of
/// [`SteadyState::residual`].
fn rhs_scale(p: &CstrParams, x: &[f64; 3]) -> [f64; 3] {
    let [ca, t, tj] = *x;
    let r = rate_constant(p, t) * ca;
    let ua = p.ua();
    [
        (p.F / p.V * p.CAf).abs() + (p.F / p.V * ca).abs() + r.abs(),
        (p.F / p.V * (p.Tf - t)).abs()
            + (p.dH / p.rho_cp * r).abs()
            + (ua / (p.V * p.rho_cp) * (t - tj)).abs(),
        (p.Fjf / p.Vj * (p.Tjf - tj)).abs() + (ua / (p.Vj * p.rhoj_cpj) * (t - tj)).abs(),
    ]
}

/// Relative residual `maxᵢ |fᵢ(x)|/sᵢ` with `sᵢ` the sum of |terms| of balance i (see the
/// module docs); an exact zero scale counts as an absolute residual.
pub fn relative_residual(p: &CstrParams, x: &[f64; 3]) -> f64 {
    let f = rhs(p, x);
    let s = rhs_scale(p, x);
    (0..3)
        .map(|i| f[i].abs() / if s[i] > 0.0 { s[i] } else { 1.0 })
        .fold(0.0, f64::max)
}

/// Analytic Jacobian `∂f/∂x` (rows: balances, columns: `C_A, T, T_j`).
pub fn jacobian(p: &CstrParams, x: &[f64; 3]) -> [[f64; 3]; 3] {
    let [ca, t, _] = *x;
    let k = rate_constant(p, t);
    let dk = rate_constant_slope(p, t);
    let q = p.F / p.V;
    let ua = p.ua();
    let hr = ua / (p.V * p.rho_cp);
    let hj = ua / (p.Vj * p.rhoj_cpj);
    let g = p.dH / p.rho_cp;
    [
        [-q - k, -dk * ca, 0.0],
        [g * k, -q + g * dk * ca - hr, hr],
        [0.0, hj, -p.Fjf / p.Vj - hj],
    ]
}

/// Column `∂f/∂u` of the input matrix for input `u`.
pub fn input_column(p: &CstrParams, x: &[f64; 3], u: CstrInput) -> [f64; 3] {
    let [ca, t, tj] = *x;
    match u {
        CstrInput::Tjf => [0.0, 0.0, p.Fjf / p.Vj],
        CstrInput::F => [(p.CAf - ca) / p.V, (p.Tf - t) / p.V, 0.0],
        CstrInput::Fjf => [0.0, 0.0, (p.Tjf - tj) / p.Vj],
        CstrInput::CAf => [p.F / p.V, 0.0, 0.0],
        CstrInput::Tf => [0.0, p.F / p.V, 0.0],
    }
}

/// Analytic input Jacobian `B = ∂f/∂u` (3×5, columns in [`CstrInput::ALL`] order:
/// `T_jf, F, F_jf, C_Af, T_f`).
pub fn input_jacobian(p: &CstrParams, x: &[f64; 3]) -> [[f64; 5]; 3] {
    let mut b = [[0.0; 5]; 3];
    for (j, u) in CstrInput::ALL.into_iter().enumerate() {
        let col = input_column(p, x, u);
        for i in 0..3 {
            b[i][j] = col[i];
        }
    }
    b
}

/// Heat generated and removed at temperature T along the steady-state relations of the
/// mass and jacket balances (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeatBalance {
    /// Q_g(T) (Btu/h).
    pub generation: f64,
    /// Q_r(T) (Btu/h).
    pub removal: f64,
    /// dQ_g/dT (Btu/(h °F)).
    pub generation_slope: f64,
    /// dQ_r/dT = Fρc_p + UA_eff (Btu/(h °F)).
    pub removal_slope: f64,
}

/// `Q_g(T)`, `Q_r(T)` and their slopes (van Heerden's picture).
pub fn heat_balance(p: &CstrParams, t: f64) -> HeatBalance {
    let k = rate_constant(p, t);
    let dk = rate_constant_slope(p, t);
    let d = p.F + p.V * k;
    let c = p.dH * p.F * p.CAf;
    let sr = p.F * p.rho_cp + p.ua_eff();
    HeatBalance {
        generation: c * p.V * k / d,
        removal: p.F * p.rho_cp * (t - p.Tf) + p.ua_eff() * (t - p.Tjf),
        generation_slope: c * p.F * p.V * dk / (d * d),
        removal_slope: sr,
    }
}

/// The state `[C_A(T), T, T_j(T)]` satisfying the mass and jacket balances at temperature T;
/// it is a steady state iff `Q_g(T) = Q_r(T)`.
pub fn state_at_temperature(p: &CstrParams, t: f64) -> [f64; 3] {
    let ca = p.F * p.CAf / (p.F + p.V * rate_constant(p, t));
    let wj = p.Fjf * p.rhoj_cpj;
    let ua = p.ua();
    let tj = (wj * p.Tjf + ua * t) / (wj + ua);
    [ca, t, tj]
}

/// The coolant inlet T_jf for which temperature T is a steady state (explicit from the heat
/// balance: `T_jf = T − (Q_g(T) − Fρc_p (T − T_f))/UA_eff`).
///
/// # Errors
/// [`Error::InvalidParameter`] when UA = 0 (the coolant does not act on the reactor).
pub fn coolant_inlet_for_temperature(p: &CstrParams, t: f64) -> Result<f64> {
    let ua_eff = p.ua_eff();
    if ua_eff <= 0.0 {
        return Err(Error::invalid(
            "UA",
            "must be > 0 for T_jf to set the reactor temperature",
        ));
    }
    let h = heat_balance(p, finite("T", t)?);
    Ok(t - (h.generation - p.F * p.rho_cp * (t - p.Tf)) / ua_eff)
}

/// The closed interval of temperatures (°F) that contains every steady state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TemperatureRange {
    /// Lower end (°F).
    pub lo: f64,
    /// Upper end (°F).
    pub hi: f64,
}

/// The exact steady-state range `[T₀, T₀ + ΔH F C_Af / s_r]` (module docs), for ΔH < 0
/// mirrored below T₀, clamped above absolute zero.
///
/// # Errors
/// Invalid parameters ([`CstrParams::validate`]).
pub fn steady_state_range(p: &CstrParams) -> Result<TemperatureRange> {
    p.validate()?;
    let sr = p.F * p.rho_cp + p.ua_eff();
    let t0 = (p.F * p.rho_cp * p.Tf + p.ua_eff() * p.Tjf) / sr;
    let rise = p.dH * p.F * p.CAf / sr;
    let (lo, hi) = if rise >= 0.0 {
        (t0, t0 + rise)
    } else {
        (t0 + rise, t0)
    };
    Ok(TemperatureRange {
        lo: lo.max(-RANKINE_OFFSET),
        hi,
    })
}

/// One eigenvalue (1/h), serialised as `{"re": x, "im": y}`.
pub type Eigenvalue = crate::design::place::Complex64Json;

/// A steady state with its local stability.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// Concentration C_A (lbmol/ft³).
    #[serde(rename = "CA")]
    pub ca: f64,
    /// Reactor temperature T (°F).
    #[serde(rename = "T")]
    pub t: f64,
    /// Jacket temperature T_j (°F).
    #[serde(rename = "Tj")]
    pub tj: f64,
    /// All eigenvalues of the Jacobian have real part < −1e-12·‖J‖ (a state at a fold,
    /// with an eigenvalue at 0 up to rounding, is reported unstable).
    pub stable: bool,
    /// Eigenvalues of the Jacobian, by decreasing real part.
    pub eigenvalues: Vec<Eigenvalue>,
    /// Relative residual of the full balances ([`relative_residual`]).
    pub residual: f64,
    /// `dQ_g/dT − dQ_r/dT` (Btu/(h °F)); > 0 (slope condition violated) implies instability.
    pub heat_slope: f64,
}

impl SteadyState {
    /// The state vector `[C_A, T, T_j]`.
    pub fn x(&self) -> [f64; 3] {
        [self.ca, self.t, self.tj]
    }
}

/// All steady states, serialised as `{"steady_states": [...]}` (the `--json` contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyStates {
    /// By increasing T.
    pub steady_states: Vec<SteadyState>,
}

/// Eigenvalues of a 3×3 matrix (faer), by decreasing real part.
///
/// # Errors
/// [`Error::Numerical`] if the eigenvalue solver fails.
pub fn eigenvalues(j: &[[f64; 3]; 3]) -> Result<Vec<Complex64>> {
    if j.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::Numerical("Jacobian has non-finite entries".into()));
    }
    let m = faer::Mat::<f64>::from_fn(3, 3, |r, c| j[r][c]);
    let mut ev = m
        .eigenvalues()
        .map_err(|e| Error::Numerical(format!("Jacobian eigenvalues: {e:?}")))?;
    sort_roots(&mut ev);
    Ok(ev)
}

/// Builds the reported steady state at temperature `t`.
fn steady_state_at(p: &CstrParams, t: f64) -> Result<SteadyState> {
    let x = state_at_temperature(p, t);
    let j = jacobian(p, &x);
    let ev = eigenvalues(&j)?;
    let norm = j.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    let stable = ev.iter().all(|z| z.re < -1e-12 * norm);
    let h = heat_balance(p, t);
    Ok(SteadyState {
        ca: x[0],
        t: x[1],
        tj: x[2],
        stable,
        eigenvalues: ev.into_iter().map(Eigenvalue::from).collect(),
        residual: relative_residual(p, &x),
        heat_slope: h.generation_slope - h.removal_slope,
    })
}

/// Bisection of a sign change of `f` on `[a, b]` down to adjacent floating-point numbers;
/// returns the end with the smaller |f|.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let (mut fa, fb) = (f(a), f(b));
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut fb = fb;
    for _ in 0..2000 {
        let m = 0.5 * (a + b);
        if m <= a.min(b) || m >= a.max(b) {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fa > 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
            fb = fm;
        }
    }
    if fa.abs() <= fb.abs() { a } else { b }
}

/// Number of grid intervals used to bracket roots of the heat balance and its slope.
const GRID: usize = 4096;

/// All steady states for the inputs in `p`, by increasing T (module docs: reduction to
/// the heat balance, exact search range, monotone pieces, bisection).
///
/// # Errors
/// Invalid parameters; [`Error::Numerical`] if the eigenvalue solver fails.
///
/// # Example
/// ```
/// use delaystab::sim::cstr::{CstrParams, steady_states};
/// let ss = steady_states(&CstrParams::default()).unwrap();
/// assert!(!ss.steady_states.is_empty());
/// assert!(ss.steady_states.iter().all(|s| s.residual < 1e-9));
/// ```
pub fn steady_states(p: &CstrParams) -> Result<SteadyStates> {
    let range = steady_state_range(p)?;
    let g = |t: f64| {
        let h = heat_balance(p, t);
        h.generation - h.removal
    };
    let dg = |t: f64| {
        let h = heat_balance(p, t);
        h.generation_slope - h.removal_slope
    };
    // Pad so that g has strict, opposite signs at the ends.
    let pad = 1e-6 * (1.0 + range.lo.abs().max(range.hi.abs()) + (range.hi - range.lo));
    let lo = (range.lo - pad).max(-RANKINE_OFFSET + f64::EPSILON * RANKINE_OFFSET);
    let hi = range.hi + pad;
    let h = (hi - lo) / GRID as f64;
    let grid: Vec<f64> = (0..=GRID)
        .map(|i| if i == GRID { hi } else { lo + h * i as f64 })
        .collect();
    // Break points: the ends and the extrema of g (zeros of g').
    let mut breaks = vec![lo];
    let dvals: Vec<f64> = grid.iter().map(|&t| dg(t)).collect();
    for i in 0..GRID {
        if dvals[i] == 0.0 {
            breaks.push(grid[i]);
        } else if (dvals[i] > 0.0) != (dvals[i + 1] > 0.0) && dvals[i + 1] != 0.0 {
            breaks.push(bisect(dg, grid[i], grid[i + 1]));
        }
    }
    breaks.push(hi);
    breaks.dedup();
    let mut temps: Vec<f64> = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ga, gb) = (g(a), g(b));
        if ga == 0.0 {
            temps.push(a);
        } else if gb != 0.0 && (ga > 0.0) != (gb > 0.0) {
            temps.push(bisect(g, a, b));
        }
    }
    if g(hi) == 0.0 {
        temps.push(hi);
    }
    temps.sort_by(f64::total_cmp);
    temps.dedup();
    let steady_states = temps
        .into_iter()
        .map(|t| steady_state_at(p, t))
        .collect::<Result<Vec<_>>>()?;
    if let Some(bad) = steady_states
        .iter()
        .find(|s| s.residual.is_nan() || s.residual >= 1e-9)
    {
        return Err(Error::Numerical(format!(
            "steady state at T = {} °F has relative residual {:e}",
            bad.t, bad.residual
        )));
    }
    Ok(SteadyStates { steady_states })
}

/// 3×3 matrix product.
fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn trace(a: &[[f64; 3]; 3]) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

/// Faddeev–LeVerrier for 3×3: `det(sI − J) = s³ + c₂s² + c₁s + c₀` and
/// `adj(sI − J) = M₁s² + M₂s + M₃`. Returns `([c₀, c₁, c₂, 1], [M₁, M₂, M₃])`.
fn faddeev_leverrier(j: &[[f64; 3]; 3]) -> ([f64; 4], [[[f64; 3]; 3]; 3]) {
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let add_diag = |m: [[f64; 3]; 3], c: f64| {
        let mut m = m;
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += c;
        }
        m
    };
    let m1 = eye;
    let c2 = -trace(j);
    let m2 = add_diag(*j, c2);
    let jm2 = matmul(j, &m2);
    let c1 = -trace(&jm2) / 2.0;
    let m3 = add_diag(jm2, c1);
    let c0 = -trace(&matmul(j, &m3)) / 3.0;
    ([c0, c1, c2, 1.0], [m1, m2, m3])
}

/// `det(sI − J)` as a monic polynomial (Faddeev–LeVerrier).
pub fn characteristic_polynomial(j: &[[f64; 3]; 3]) -> Poly {
    Poly::new(faddeev_leverrier(j).0.to_vec())
}

/// Linearised transfer function `output(s)/input(s) = c (sI − J)⁻¹ b`, in deviation
/// variables about the state `x` (normally a steady state), with `measurement_delay` applied
/// when the output is `C_A` (the measured variable; T and T_j are taken as measured without
/// delay). The numerator is `c adj(sI − J) b`, the denominator `det(sI − J)`.
///
/// # Errors
/// Invalid parameters, a non-finite state, or a negative/non-finite delay.
///
/// # Example
/// ```
/// use delaystab::sim::cstr::*;
/// let p = CstrParams::default();
/// let ss = steady_states(&p).unwrap();
/// let g = transfer_function(&p, &ss.steady_states[0].x(), CstrInput::Tjf, CstrOutput::CA,
///     MEASUREMENT_DELAY).unwrap();
/// assert_eq!(g.order(), 3);
/// assert!(g.num().coeff(0) < 0.0); // warmer coolant → less A (ERRATA 6)
/// ```
pub fn transfer_function(
    p: &CstrParams,
    x: &[f64; 3],
    input: CstrInput,
    output: CstrOutput,
    measurement_delay: f64,
) -> Result<Plant> {
    p.validate()?;
    for (name, v) in ["CA", "T", "Tj"].iter().zip(x) {
        finite(name, *v)?;
    }
    let j = jacobian(p, x);
    let b = input_column(p, x, input);
    let (den, m) = faddeev_leverrier(&j);
    let o = output.index();
    // Coefficient of s^(2−k) in c adj(sI − J) b is row o of M_{k+1} times b.
    let coef = |mk: &[[f64; 3]; 3]| (0..3).map(|i| mk[o][i] * b[i]).sum::<f64>();
    let num = Poly::new(vec![coef(&m[2]), coef(&m[1]), coef(&m[0])]);
    let delay = if output == CstrOutput::CA {
        measurement_delay
    } else {
        0.0
    };
    Plant::new(num, Poly::new(den.to_vec()), delay)
}

/// The paper's printed plant `0.0646/((s − 1.1772)(s² + 10.51 s + 29.26)) e^(−0.25 s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperTransferFunction {
    /// Numerator α.
    pub alpha: f64,
    /// Unstable pole a (1/h).
    pub a: f64,
    /// ω_n² of the stable pair (1/h²).
    pub wn2: f64,
    /// 2ζω_n of the stable pair (1/h).
    pub two_zeta_wn: f64,
    /// Delay τ (h).
    pub delay: f64,
}

impl Default for PaperTransferFunction {
    /// Source: paper, Section 4.
    fn default() -> Self {
        PaperTransferFunction {
            alpha: 0.0646,
            a: 1.1772,
            wn2: 29.26,
            two_zeta_wn: 10.51,
            delay: 0.25,
        }
    }
}

/// The linearisation T_jf → C_A at one operating point, in the paper's terms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OperatingPointFit {
    /// What this point is.
    pub label: String,
    /// Coolant inlet T_jf of the operating point (°F).
    #[serde(rename = "Tjf")]
    pub tjf: f64,
    /// The steady state.
    pub state: SteadyState,
    /// Numerator of C_A/T_jf, ascending coefficients (monic denominator).
    pub num: Vec<f64>,
    /// Monic denominator, ascending coefficients.
    pub den: Vec<f64>,
    /// The plant as text, `(N)/(D)*exp(-τ*s)`.
    pub plant: String,
    /// Poles (1/h), by decreasing real part.
    pub poles: Vec<Eigenvalue>,
    /// Constant numerator coefficient (the paper's α; negative here, ERRATA 6).
    pub alpha: f64,
    /// Static gain G(0) (lbmol/(ft³ °F)); `None` with a pole at 0.
    pub dc_gain: Option<f64>,
    /// Rightmost real pole a with the remaining quadratic `s² + 2ζω_n s + ω_n²`
    /// (deflated exactly from D); `None` if there is no real pole.
    pub a: Option<f64>,
    /// ω_n² of the remaining quadratic.
    pub wn2: Option<f64>,
    /// 2ζω_n of the remaining quadratic.
    pub two_zeta_wn: Option<f64>,
    /// Relative differences to the paper, `(value − paper)/|paper|`, for α, a, ω_n², 2ζω_n.
    pub relative_difference: ParameterDifferences,
}

/// Relative differences `(value − paper)/|paper|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterDifferences {
    /// For α.
    pub alpha: f64,
    /// For a (NaN when a is undefined).
    pub a: f64,
    /// For ω_n².
    pub wn2: f64,
    /// For 2ζω_n.
    pub two_zeta_wn: f64,
}

/// Balances evaluated at Table 2's printed point with Table 2's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table2Check {
    /// dC_A/dt at Table 2 (lbmol/(ft³ h)).
    #[serde(rename = "dCA_dt")]
    pub dca_dt: f64,
    /// dT/dt at Table 2 (°F/h).
    #[serde(rename = "dT_dt")]
    pub dt_dt: f64,
    /// dT_j/dt at Table 2 (°F/h): ERRATA 6's ≈ 250 °F/h.
    #[serde(rename = "dTj_dt")]
    pub dtj_dt: f64,
    /// C_A that the mass balance gives at Table 2's T = 101.1 °F.
    #[serde(rename = "CA_at_T")]
    pub ca_at_t: f64,
    /// T_j that the reactor energy balance needs at Table 2's printed (C_A, T) = (0.066, 101.1).
    #[serde(rename = "Tj_needed")]
    pub tj_needed: f64,
    /// T_jf that the jacket balance then needs (°F).
    #[serde(rename = "Tjf_needed")]
    pub tjf_needed: f64,
    /// UA that would make the reactor energy balance hold at Table 2's (C_A, T, T_j).
    pub ua_for_reactor_balance: f64,
    /// UA that would make the jacket balance hold at Table 2's (T, T_j, T_jf).
    pub ua_for_jacket_balance: f64,
}

/// The comparison of the physical model with the paper's printed transfer function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperComparison {
    /// The paper's printed plant.
    pub paper: PaperTransferFunction,
    /// Table 2 against the balances.
    pub table2: Table2Check,
    /// Every steady state at Table 2's inputs (T_jf = 50 °F), by increasing T.
    pub at_table2_inputs: Vec<OperatingPointFit>,
    /// The operating point with Table 2's T = 101.1 °F (T_jf solved for; C_A ≈ 0.066).
    pub table2_temperature: OperatingPointFit,
    /// Among the open-loop unstable steady states over a sweep of T_jf, the one whose
    /// unstable pole is closest to (normally: equal to) the paper's a = 1.1772.
    pub closest_unstable_pole: Option<OperatingPointFit>,
    /// Short textual verdict.
    pub verdict: String,
}

fn rel(v: f64, paper: f64) -> f64 {
    (v - paper) / paper.abs()
}

/// Linearisation summary at steady state `state` for inputs `p`.
fn fit_at(
    p: &CstrParams,
    state: SteadyState,
    label: &str,
    delay: f64,
) -> Result<OperatingPointFit> {
    let paper = PaperTransferFunction::default();
    let g = transfer_function(p, &state.x(), CstrInput::Tjf, CstrOutput::CA, delay)?;
    let poles = g.poles()?;
    let alpha = g.num().coeff(0);
    let real = poles
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let (a, wn2, tzw) = if real.is_finite() && g.den().degree() == 3 {
        let c1 = g.den().coeff(2) + real;
        let c0 = g.den().coeff(1) + real * c1;
        (Some(real), Some(c0), Some(c1))
    } else {
        (None, None, None)
    };
    Ok(OperatingPointFit {
        label: label.to_string(),
        tjf: p.Tjf,
        num: g.num().coeffs().to_vec(),
        den: g.den().coeffs().to_vec(),
        plant: g.to_string(),
        poles: poles.into_iter().map(Eigenvalue::from).collect(),
        alpha,
        dc_gain: g.dc_gain(),
        a,
        wn2,
        two_zeta_wn: tzw,
        relative_difference: ParameterDifferences {
            alpha: rel(alpha, paper.alpha),
            a: a.map_or(f64::NAN, |a| rel(a, paper.a)),
            wn2: wn2.map_or(f64::NAN, |v| rel(v, paper.wn2)),
            two_zeta_wn: tzw.map_or(f64::NAN, |v| rel(v, paper.two_zeta_wn)),
        },
        state,
    })
}

/// Compares the model (parameters and inputs `p`, normally the defaults) with the paper's
/// Table 2 and printed transfer function (ERRATA 6), using `measurement_delay` on C_A.
///
/// # Errors
/// Invalid parameters or delay; [`Error::Numerical`] from the steady-state search.
///
/// # Example
/// ```
/// use delaystab::sim::cstr::*;
/// let c = compare_with_paper(&CstrParams::default(), MEASUREMENT_DELAY).unwrap();
/// assert!(c.table2.dtj_dt > 200.0);           // Table 2 is not a steady state
/// assert!(c.table2_temperature.alpha < 0.0);  // the physical gain is negative
/// ```
pub fn compare_with_paper(p: &CstrParams, measurement_delay: f64) -> Result<PaperComparison> {
    p.validate()?;
    let paper = PaperTransferFunction::default();
    let [ca2, t2, tj2] = TABLE2_STATE;
    let f = rhs(p, &TABLE2_STATE);
    let ua = p.ua();
    // Reactor energy balance at Table 2's (C_A, T): UA (T − T_j) = Fρc_p(T_f − T) + V ΔH k C_A.
    let q_net = p.F * p.rho_cp * (p.Tf - t2) + p.V * p.dH * rate_constant(p, t2) * ca2;
    let tj_needed = if ua > 0.0 { t2 - q_net / ua } else { f64::NAN };
    let wj = p.Fjf * p.rhoj_cpj;
    let table2 = Table2Check {
        dca_dt: f[0],
        dt_dt: f[1],
        dtj_dt: f[2],
        ca_at_t: state_at_temperature(p, t2)[0],
        tj_needed,
        tjf_needed: tj_needed - ua * (t2 - tj_needed) / wj,
        ua_for_reactor_balance: q_net / (t2 - tj2),
        ua_for_jacket_balance: wj * (tj2 - p.Tjf) / (t2 - tj2),
    };
    let at_table2_inputs = steady_states(p)?
        .steady_states
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            fit_at(
                p,
                s,
                &format!("steady state {} at Table 2's inputs", i + 1),
                measurement_delay,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    // Table 2's temperature: solve the heat balance for T_jf.
    let mut q = *p;
    q.set("Tjf", coolant_inlet_for_temperature(p, t2)?)?;
    let s2 = steady_states(&q)?
        .steady_states
        .into_iter()
        .min_by(|a, b| (a.t - t2).abs().total_cmp(&(b.t - t2).abs()))
        .ok_or_else(|| Error::Numerical("no steady state at the fitted T_jf".into()))?;
    let table2_temperature = fit_at(
        &q,
        s2,
        "T = 101.1 °F (Table 2), T_jf solved for",
        measurement_delay,
    )?;
    // Sweep the steady-state curve in T (each T is a steady state for T_jf(T)) for the
    // rightmost real eigenvalue a(T) > 0, then refine a(T) = 1.1772 by bisection.
    let range = steady_state_range(p)?;
    let (lo, hi) = (range.lo - 100.0, range.hi + 100.0);
    let unstable_pole = |t: f64| -> Option<f64> {
        let mut r = *p;
        r.set("Tjf", coolant_inlet_for_temperature(p, t).ok()?)
            .ok()?;
        let ev = eigenvalues(&jacobian(&r, &state_at_temperature(&r, t))).ok()?;
        (ev[0].re > 0.0 && ev[0].im == 0.0).then_some(ev[0].re)
    };
    let n = 2000;
    let ts: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let mut best: Option<(f64, f64)> = None;
    for w in ts.windows(2) {
        let (Some(a0), Some(a1)) = (unstable_pole(w[0]), unstable_pole(w[1])) else {
            continue;
        };
        let t = if (a0 - paper.a) * (a1 - paper.a) <= 0.0 {
            bisect(
                |t| unstable_pole(t).map_or(f64::NAN, |a| a - paper.a),
                w[0],
                w[1],
            )
        } else if (a0 - paper.a).abs() < (a1 - paper.a).abs() {
            w[0]
        } else {
            w[1]
        };
        if let Some(a) = unstable_pole(t) {
            let d = (a - paper.a).abs();
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((t, d));
            }
        }
    }
    let closest_unstable_pole = match best {
        Some((t, _)) => {
            let mut r = *p;
            r.set("Tjf", coolant_inlet_for_temperature(p, t)?)?;
            let s = steady_state_at(&r, t)?;
            Some(fit_at(
                &r,
                s,
                "unstable pole a = 1.1772 (T_jf swept)",
                measurement_delay,
            )?)
        }
        None => None,
    };
    let t2f = &table2_temperature;
    let mut verdict = format!(
        "Table 2 is not a steady state of the model with Table 1's parameters (UA = {:.0} Btu/(h °F)): \
         at Table 2's point dT/dt = {:.1} °F/h and dTj/dt = {:.1} °F/h; no single UA fixes both \
         balances (the reactor balance needs UA = {:.0}, the jacket balance UA = {:.0}). ",
        ua,
        table2.dt_dt,
        table2.dtj_dt,
        table2.ua_for_reactor_balance,
        table2.ua_for_jacket_balance,
    );
    for s in &at_table2_inputs {
        verdict += &format!(
            "At Table 2's inputs (T_jf = {} °F) the reactor has a {} steady state at T = {:.1} °F, \
             C_A = {:.4}: G = {}. ",
            p.Tjf,
            if s.state.stable { "stable" } else { "unstable" },
            s.state.t,
            s.state.ca,
            paper_form(s),
        );
    }
    verdict += &format!(
        "Table 2's T = 101.1 °F is a steady state only for T_jf = {:.2} °F (C_A = {:.5}, Tj = {:.1} °F, \
         not 55): G = {}, against the paper's 0.0646/((s - 1.1772)(s^2 + 10.51 s + 29.26)). ",
        t2f.tjf,
        t2f.state.ca,
        t2f.state.tj,
        paper_form(t2f),
    );
    if let Some(c) = &closest_unstable_pole {
        verdict += &format!(
            "Matching the unstable pole exactly (T_jf = {:.2} °F, T = {:.2} °F) gives G = {}. ",
            c.tjf,
            c.state.t,
            paper_form(c)
        );
    }
    verdict += "The pole locations can be approached, but the numerator is J12·J23·Fjf/Vj < 0 at every \
        operating point (warmer coolant → faster reaction → less A), while the paper prints +0.0646: \
        no consistent operating point reproduces the printed transfer function. The project designs \
        on the printed one, as the paper does.";
    Ok(PaperComparison {
        paper,
        table2,
        at_table2_inputs,
        table2_temperature,
        closest_unstable_pole,
        verdict,
    })
}

/// `α/((s − a)(s² + c₁s + c₀))·e^(−τs)` with four significant digits, or the plain plant.
fn paper_form(f: &OperatingPointFit) -> String {
    match (f.a, f.wn2, f.two_zeta_wn) {
        (Some(a), Some(c0), Some(c1)) => format!(
            "{:.4}/((s {} {:.4})(s^2 + {:.3} s + {:.3}))",
            f.alpha,
            if a >= 0.0 { "-" } else { "+" },
            a.abs(),
            c1,
            c0
        ),
        _ => f.plant.clone(),
    }
}

/// What `delaystab cstr` prints: the steady states, the linearisation T_jf → C_A at the chosen
/// one, and the comparison with the paper's printed transfer function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CstrReport {
    /// The parameters and inputs used.
    pub parameters: CstrParams,
    /// All steady states, by increasing T.
    pub steady_states: Vec<SteadyState>,
    /// Index of the steady state linearised.
    pub chosen: usize,
    /// `T_jf → C_A` at the chosen state, with the measurement delay.
    pub transfer_function: String,
    /// Its numerator (ascending).
    pub num: Vec<f64>,
    /// Its denominator (ascending, monic).
    pub den: Vec<f64>,
    /// Comparison with the paper's printed transfer function (at the Table values).
    pub paper_comparison: PaperComparison,
}

/// Builds the `delaystab cstr` report.
///
/// # Errors
/// [`Error::InvalidParameter`] when `chosen` is not a steady state index; numerical failures.
pub fn cstr_report(p: &CstrParams, chosen: usize) -> Result<CstrReport> {
    let ss = steady_states(p)?;
    let n = ss.steady_states.len();
    let st = ss.steady_states.get(chosen).cloned().ok_or_else(|| {
        Error::invalid(
            "--state",
            format!(
                "there are {n} steady states (0..{}), got {chosen}",
                n.saturating_sub(1)
            ),
        )
    })?;
    let g = transfer_function(
        p,
        &st.x(),
        CstrInput::Tjf,
        CstrOutput::CA,
        MEASUREMENT_DELAY,
    )?;
    Ok(CstrReport {
        parameters: p.clone(),
        steady_states: ss.steady_states,
        chosen,
        transfer_function: g.pretty(5),
        num: g.num().coeffs().to_vec(),
        den: g.den().coeffs().to_vec(),
        paper_comparison: compare_with_paper(&CstrParams::default(), MEASUREMENT_DELAY)?,
    })
}
