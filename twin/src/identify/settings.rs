//! The settings of an identification: the method, the choice of λ, the
//! force prior, the dummy displacement measurements and the initial-state
//! prior of the filter methods (weights: docs/inverse.md §1.4, §3).

use super::*;

/// The identification method (command-line names `dp`, `dp-steady`,
/// `fixed-lag`, `akf`, `gdf`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodName {
    /// Exact DP.
    Dp,
    /// DP with steady-state gains.
    DpSteady,
    /// Online fixed-lag estimator (latency from `latency_s`).
    FixedLag,
    /// Augmented Kalman filter (random-walk forces) + RTS smoother.
    Akf,
    /// Gillijns–De Moor joint input–state filter.
    Gdf,
}

impl MethodName {
    /// Every method, in command-line order.
    pub const ALL: [MethodName; 5] = [
        MethodName::Dp,
        MethodName::DpSteady,
        MethodName::FixedLag,
        MethodName::Akf,
        MethodName::Gdf,
    ];
    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<MethodName> {
        Ok(match s {
            "dp" => MethodName::Dp,
            "dp-steady" => MethodName::DpSteady,
            "fixed-lag" => MethodName::FixedLag,
            "akf" => MethodName::Akf,
            "gdf" => MethodName::Gdf,
            _ => bail!("unknown method {s:?}: expected dp, dp-steady, fixed-lag, akf or gdf"),
        })
    }
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            MethodName::Dp => "dp",
            MethodName::DpSteady => "dp-steady",
            MethodName::FixedLag => "fixed-lag",
            MethodName::Akf => "akf",
            MethodName::Gdf => "gdf",
        }
    }
    /// Whether the method is a filter that starts from a proper Gaussian prior
    /// on the initial state ([`initial_state_prior`]): `akf`, `gdf`,
    /// `fixed-lag`. `dp` and `dp-steady` estimate a free x0 (minimum-norm
    /// where unobservable).
    pub fn needs_initial_prior(self) -> bool {
        matches!(
            self,
            MethodName::Akf | MethodName::Gdf | MethodName::FixedLag
        )
    }
    /// Whether the method implements dummy displacement measurements
    /// ([`IdentifySettings::dummy_std`]): `dp` and `dp-steady`.
    pub fn supports_dummies(self) -> bool {
        matches!(self, MethodName::Dp | MethodName::DpSteady)
    }
}

/// How λ is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LambdaChoice {
    /// L-curve corner (maximum curvature) on a log grid with refinement.
    Auto,
    /// Minimum of generalized cross-validation on the same grid, with the
    /// exact influence trace (`inverse::regularization::gcv`).
    Gcv,
    /// Discrepancy principle: the λ whose whitened residual equals the
    /// assumed noise, ρ² = N·p (`inverse::regularization::discrepancy`, τ = 1).
    Discrepancy,
    /// A given factor.
    Value(f64),
}

impl LambdaChoice {
    /// Parses `auto`, `gcv`, `discrepancy` or a positive number.
    pub fn parse(s: &str) -> Result<LambdaChoice> {
        match s {
            "auto" => return Ok(LambdaChoice::Auto),
            "gcv" => return Ok(LambdaChoice::Gcv),
            "discrepancy" => return Ok(LambdaChoice::Discrepancy),
            _ => {}
        }
        let v: f64 = s.parse().map_err(|_| {
            anyhow!("--lambda {s:?}: expected `auto`, `gcv`, `discrepancy` or a positive number")
        })?;
        if !(v.is_finite() && v > 0.0) {
            bail!("--lambda {s}: the regularization factor must be finite and > 0");
        }
        Ok(LambdaChoice::Value(v))
    }
}

impl std::str::FromStr for LambdaChoice {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<LambdaChoice> {
        LambdaChoice::parse(s)
    }
}

/// Everything that defines an identification besides the data.
#[derive(Debug, Clone)]
pub struct IdentifySettings {
    /// DOF set of the twin.
    pub dofs: DofSet,
    /// Sensor list (see [`resolve_sensors`]).
    pub sensors: SensorList,
    /// Method.
    pub method: MethodName,
    /// λ choice.
    pub lambda: LambdaChoice,
    /// Latency of `fixed-lag`, s.
    pub latency_s: Option<f64>,
    /// Assumed sensor noise, % of each channel's RMS about its mean.
    pub noise_pct: f64,
    /// Compute ±σ bands.
    pub sigma: bool,
    /// L-curve grid: (λ_min, λ_max, points).
    pub lambda_grid: (f64, f64, usize),
    /// Length of the central window of the record on which the L-curve is
    /// evaluated, s (the whole record when shorter).
    pub lambda_window_s: f64,
    /// Statistically linearize nonlinear dampers ([`crate::linearization`]).
    pub linearize_dampers: bool,
    /// λ of the first pass that estimates the damper velocities.
    pub first_pass_lambda: f64,
    /// σ of dummy zero-displacement pseudo-measurements on every displacement
    /// and angle state (m, rad; `inverse::DummyDisplacements`), or none. They
    /// are the prior "the vehicle stays on the track" that the free-floating
    /// twin lacks; used with `dp` and `dp-steady` (the other methods do not
    /// implement them and run without).
    pub dummy_std: Option<f64>,
    /// The prior on the forces ([`ForcePrior`]).
    pub force_prior: ForcePrior,
    /// AC-coupled measured channels (`acc_…` name, high-pass corner Hz): the
    /// twin's outputs for them get the same high-pass
    /// (`crate::field::ac_coupling`) and their reading at rest is 0; empty
    /// when every channel is DC-coupled.
    pub high_pass: Vec<(String, f64)>,
}

/// The range of σ of the dummy displacement measurements, m and rad: from
/// 1 µm (below it the pseudo-measurements outweigh the accelerometers by more
/// than 10¹⁰ and the solution is the dummies' alone) to 10 m (beyond any
/// displacement of a body on its track: the dummies are then absent in effect).
pub const DUMMY_STD_RANGE: (f64, f64) = (1e-6, 10.0);

/// `Err` unless `sd` lies in [`DUMMY_STD_RANGE`].
pub fn check_dummy_std(sd: f64) -> anyhow::Result<()> {
    let (lo, hi) = DUMMY_STD_RANGE;
    if !(sd.is_finite() && (lo..=hi).contains(&sd)) {
        anyhow::bail!(
            "--dummy-std {}: expected σ in [{lo:e}, {hi}] (m for displacements, rad for angles) or `none`",
            sim::limits::show(sd)
        );
    }
    Ok(())
}

/// Default σ of the dummy displacement measurements, m and rad: 10 mm is
/// about the flange clearance of a wheelset on its track and the largest
/// lateral track irregularity of the default spectrum; 10 mrad bounds every
/// body's roll, pitch and yaw on straight track (Naets, Cuadrado & Desmet
/// 2015, Mech. Syst. Signal Process. 50–51:235–248, choose σ from the
/// expected displacement amplitude). With it the twin's free-floating
/// rigid-body modes are observed, the steady Riccati equation is well
/// conditioned and `dp-steady` and the L-curve take the fast path
/// (inverse/README.md); the identified forces are unchanged to ±0.0002 in γ.
pub const DEFAULT_DUMMY_STD: f64 = 0.01;

/// Standard deviation of the initial-state prior of the filter methods
/// ([`MethodName::needs_initial_prior`]) for displacements and angles, m and
/// rad: the same bound as the dummy displacements ([`DEFAULT_DUMMY_STD`]).
pub const INITIAL_DISPLACEMENT_STD: f64 = DEFAULT_DUMMY_STD;

/// Standard deviation of the initial-state prior for velocities and angular
/// rates, m/s and rad/s: about five times the largest velocity std of the
/// default run (axle boxes ≈ 0.02 m/s), so the prior is proper but barely
/// informative.
pub const INITIAL_RATE_STD: f64 = 0.1;

/// The proper Gaussian prior x0 ~ N(0, diag σ²) on the deviation state
/// (the vehicle starts near its static equilibrium on the nominal track):
/// σ = [`INITIAL_DISPLACEMENT_STD`] for states named `…_m`/`…_rad`,
/// [`INITIAL_RATE_STD`] for `…_mps`/`…_radps`. A state with another unit is
/// an error naming it.
pub fn initial_state_prior(state_names: &[String]) -> Result<InitialState> {
    let n = state_names.len();
    let mut information = DMatrix::zeros(n, n);
    for (i, name) in state_names.iter().enumerate() {
        let sd = if name.ends_with("_mps") || name.ends_with("_radps") {
            INITIAL_RATE_STD
        } else if name.ends_with("_m") || name.ends_with("_rad") {
            INITIAL_DISPLACEMENT_STD
        } else {
            bail!(
                "state `{name}`: no initial-state prior for its unit (expected a name ending in _m, _rad, _mps or _radps)"
            );
        };
        information[(i, i)] = 1.0 / (sd * sd);
    }
    Ok(InitialState::Free {
        mean: DVector::zeros(n),
        information,
    })
}

/// The prior on the identified forces.
#[derive(Debug, Clone, PartialEq)]
pub enum ForcePrior {
    /// Zeroth-order Tikhonov (white Gaussian prior), λ as [`LambdaChoice`].
    White,
    /// An autoregressive prior per force ([`crate::force_prior`]): AR(`order`)
    /// fitted to the white identification, its factor chosen by leave-out
    /// cross-validation on the measured channels `held_out` over the log grid
    /// `cv_grid` (λ_min, λ_max, points), evaluated on the same central window
    /// as the L-curve.
    Autoregressive {
        /// AR order p.
        order: usize,
        /// Measured channels left out in the cross-validation.
        held_out: Vec<String>,
        /// Grid of the factor on `diag(1/σ_w²)`.
        cv_grid: (f64, f64, usize),
    },
}

impl IdentifySettings {
    /// paper27, axle boxes + bogies + car body, `dp`, `--lambda auto`, 5 % noise, σ on.
    pub fn default_for(dofs: DofSet) -> Self {
        IdentifySettings {
            dofs,
            sensors: SensorList::groups(&[
                SensorGroup::Axlebox,
                SensorGroup::Bogie,
                SensorGroup::Carbody,
            ]),
            method: MethodName::Dp,
            lambda: LambdaChoice::Auto,
            latency_s: None,
            noise_pct: 5.0,
            sigma: true,
            lambda_grid: (1e-3, 1e7, 11),
            lambda_window_s: 2.0,
            linearize_dampers: true,
            first_pass_lambda: 1e3,
            dummy_std: Some(DEFAULT_DUMMY_STD),
            force_prior: ForcePrior::White,
            high_pass: Vec::new(),
        }
    }
}
