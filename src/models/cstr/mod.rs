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
//! Table 2 consistent (see `report::cstr::compare_with_paper` and ERRATA 6).
//!
//! Temperatures are in °F; the Arrhenius term uses the absolute temperature
//! `T + 459.67` °R. Time is in hours.
//!
//! ## Errata applied
//! - **ERRATA 5**: the heat-generation term is `(−ΔH)/(ρc_p) k C_A` (the paper prints
//!   `/(RT)`, which is dimensionally wrong); the Arrhenius temperature is absolute.
//! - **ERRATA 6**: Table 2 is *not* a steady state of these balances with Table 1's
//!   parameters. `report::cstr::compare_with_paper` quantifies this: the jacket balance at Table 2's point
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
//! Faddeev–LeVerrier recursion (exact for 3×3), as a [`crate::lti::Plant`] with the measurement delay on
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

mod balances;
mod deviation;
mod linearize;
mod params;
mod steady;

pub use balances::*;
pub use deviation::CstrPlant;
pub use linearize::*;
pub use params::*;
pub use steady::*;

/// Offset from °F to °R: `T_abs = T + 459.67`.
pub const RANKINE_OFFSET: f64 = 459.67;

/// The paper's measurement delay on `C_A`, 0.25 h (Section 4).
pub const MEASUREMENT_DELAY: f64 = 0.25;

/// Table 2's operating point `[C_A, T, T_j]` = [0.066 lbmol/ft³, 101.1 °F, 55 °F].
pub const TABLE2_STATE: [f64; 3] = [0.066, 101.1, 55.0];
