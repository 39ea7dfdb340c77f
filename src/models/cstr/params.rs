//! Parameters (Table 1), inputs (Table 2) and the reactor's input/output names.

use super::RANKINE_OFFSET;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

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

/// Largest factor by which a CSTR parameter or input may differ from its Table 1/2 value
/// (either way; zero stays allowed where the parameter may be zero). Beyond it the steady
/// states and the Jacobian leave double precision (e.g. `exp(−E/RT)` under- or overflows)
/// and the answer would be a numerical failure, not a reactor.
pub const MAX_CSTR_FACTOR: f64 = 1e6;

/// Highest temperature (°F) accepted for `Tf` and `Tjf` (and the lowest is absolute zero).
pub const MAX_CSTR_TEMPERATURE: f64 = 1e4;

impl Constraint {
    fn check(self, name: &str, x: f64, default: f64) -> Result<f64> {
        if !x.is_finite() {
            return Err(Error::invalid_input(
                name,
                format!("must be a finite number, got {x}"),
            ));
        }
        if self == Constraint::Temperature && x > MAX_CSTR_TEMPERATURE {
            return Err(Error::invalid_input(
                name,
                format!("{x:e} °F is above the limit {MAX_CSTR_TEMPERATURE:e} °F"),
            ));
        }
        if self != Constraint::Temperature
            && x != 0.0
            && default != 0.0
            && !(x.abs() <= default.abs() * MAX_CSTR_FACTOR
                && x.abs() >= default.abs() / MAX_CSTR_FACTOR)
        {
            return Err(Error::invalid_input(
                name,
                format!(
                    "{x:e} is more than {MAX_CSTR_FACTOR:e} away from its \
                     table value {default}"
                ),
            ));
        }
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
            Err(Error::invalid_input(name, format!("{what}, got {x}")))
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

            fn slot(&mut self, name: &str) -> Option<(&mut f64, Constraint, f64)> {
                match name {
                    $( stringify!($name) => Some((&mut self.$name, Constraint::$c, $default)), )*
                    _ => None,
                }
            }

            /// Checks every value: finite, volumes/flows/ρc_p/k₀/R positive, E, U, A, C_Af
            /// non-negative, temperatures above absolute zero and at most
            /// [`MAX_CSTR_TEMPERATURE`], every other value within [`MAX_CSTR_FACTOR`] of its
            /// table value.
            ///
            /// # Errors
            /// [`Error::InvalidParameter`] naming the first offending parameter.
            pub fn validate(&self) -> Result<()> {
                $( Constraint::$c.check(stringify!($name), self.$name, $default)?; )*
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
    /// use delaystab::models::cstr::CstrParams;
    /// let mut p = CstrParams::default();
    /// p.set("Tjf", 0.8).unwrap();
    /// assert_eq!(p.Tjf, 0.8);
    /// assert!(p.set("Tjj", 1.0).is_err());
    /// assert!(p.set("V", -1.0).is_err());
    /// ```
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let known = Self::NAMES.join(", ");
        let (slot, c, default) = self.slot(name).ok_or_else(|| {
            Error::invalid_input(name, format!("unknown CSTR parameter (known: {known})"))
        })?;
        *slot = c.check(name, value, default)?;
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
            .ok_or_else(|| Error::invalid_input(assignment, "expected NAME=VALUE"))?;
        let (name, value) = (name.trim(), value.trim());
        let x: f64 = value
            .parse()
            .map_err(|_| Error::invalid_input(name, format!("`{value}` is not a number")))?;
        self.set(name, x)
    }

    /// Value of parameter `name`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown name.
    pub fn get(&self, name: &str) -> Result<f64> {
        let mut copy = *self;
        copy.slot(name)
            .map(|(v, _, _)| *v)
            .ok_or_else(|| Error::invalid_input(name, "unknown CSTR parameter"))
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

/// The CSTR's inputs, in the order of the columns of [`super::input_jacobian`].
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
            .ok_or_else(|| {
                Error::invalid_input(s, "unknown CSTR input (known: Tjf, F, Fjf, CAf, Tf)")
            })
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
            .ok_or_else(|| Error::invalid_input(s, "unknown CSTR output (known: CA, T, Tj)"))
    }
}
