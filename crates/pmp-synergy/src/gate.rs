//! The terminal-attractor gate Γ(t; t₀, T) of appendix A1.
//!
//! Γ = ξ̇ / (1 − ξ) with the minimum-jerk profile ξ(τ) = 6τ⁵ − 15τ⁴ + 10τ³, τ = (t − t₀)/T, and
//! Γ = 0 outside (t₀, t₀ + T). Its integral is the gate's *progress*
//! σ(t) = ∫Γ dt = −ln(1 − ξ(t)) ∈ [0, ∞), which diverges at the deadline. Every computation
//! below uses 1 − ξ(τ) = ξ(1 − τ) (the profile is symmetric). That keeps it accurate right up
//! to the deadline, where 1 − ξ would otherwise cancel.

/// The bound on a gate's times (s): |t₀| and T at most 10⁹ s, 32 years of a control loop's
/// clock, where f64 still resolves 0.1 µs (ulp(10⁹) ≈ 1.2e-7). Beyond, a gate's course is lost
/// in rounding: t₀ = −1e308 with T = 1 closes at t₀ + T = t₀, and a run over such gates never
/// ended (issue 25).
pub const MAX_GATE_TIME: f64 = 1e9;

/// The most strokes of a sequence ([`Gate::strokes`]): each is a gate that every derivative
/// evaluation visits and every record sample holds (Γ and σ); 10⁴ is pages of handwriting, and
/// keeps a sample's gates within 160 kB.
pub const MAX_STROKES: usize = 10_000;

/// Why a gate could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GateError {
    #[error("gate duration must be positive and at most {MAX_GATE_TIME} s, got {0} s")]
    Duration(f64),
    #[error("gate start time must be within ±{MAX_GATE_TIME} s, got {0} s")]
    Start(f64),
    #[error("constant gate rate must be finite and non-negative, got {0}")]
    Rate(f64),
    #[error("a stroke sequence has at most {MAX_STROKES} strokes, got {0}")]
    Strokes(usize),
    #[error(
        "a gate moving at Γ = {gamma:.3}/s cannot be stretched to {duration} s without a jump in speed: \
         at most {longest:.3} s from now"
    )]
    TooLong { gamma: f64, duration: f64, longest: f64 },
}

/// A gate: data, not code. Many fields on many bodies may share one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Gate {
    /// The terminal attractor of Eq. (A1): open on (t₀, t₀ + T).
    Terminal { t0: f64, duration: f64 },
    /// Γ = `rate` for t > t₀: an ungated, exponential field (Eq. 2).
    Constant { t0: f64, rate: f64 },
    /// A gate taken over in mid-course ([`Gate::retimed`]): Γ of a terminal gate of
    /// `duration` closing at `end` (kept exactly as asked, not as t₀ + T rounds), its progress
    /// raised by `offset` so that σ continues from where the gate it replaces left it. Valid
    /// from the moment of the change on.
    Resumed { end: f64, duration: f64, offset: f64 },
}

/// ξ(τ) = τ³(10 − 15τ + 6τ²).
#[inline]
pub fn min_jerk(tau: f64) -> f64 {
    let tau = tau.clamp(0.0, 1.0);
    tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau)
}

impl Gate {
    /// A terminal-attractor gate opening at `t0` for `duration` seconds.
    pub fn terminal(t0: f64, duration: f64) -> Result<Self, GateError> {
        if t0.is_nan() || t0.abs() > MAX_GATE_TIME {
            return Err(GateError::Start(t0));
        }
        if !(duration > 0.0 && duration <= MAX_GATE_TIME) {
            return Err(GateError::Duration(duration));
        }
        Ok(Self::Terminal { t0, duration })
    }

    /// A constant gate Γ = `rate` from `t0` on.
    pub fn constant(t0: f64, rate: f64) -> Result<Self, GateError> {
        if t0.is_nan() || t0.abs() > MAX_GATE_TIME {
            return Err(GateError::Start(t0));
        }
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(GateError::Rate(rate));
        }
        Ok(Self::Constant { t0, rate })
    }

    /// `count` terminal gates of `duration` each, the next opening when the previous has run
    /// `1 − overlap` of its course (overlap 0.5 = the paper's 50 %).
    pub fn strokes(t0: f64, duration: f64, count: usize, overlap: f64) -> Result<Vec<Self>, GateError> {
        Self::terminal(t0, duration)?;
        if count > MAX_STROKES {
            return Err(GateError::Strokes(count));
        }
        let advance = duration * (1.0 - overlap.clamp(0.0, 0.999));
        (0..count).map(|i| Self::terminal(t0 + advance * i as f64, duration)).collect()
    }

    /// This gate re-timed at `t` to close `duration` seconds later, with Γ continuous: the
    /// speed of everything it drives does not jump. A minimum-jerk gate opened at t₀' for T'
    /// with Γ(t) = Γₑ and deadline t + `duration`. In its elapsed fraction τ, Γ·(time left) =
    /// h(τ) = 30τ²/(1 + 3τ + 6τ²), which rises from 0 to 3: so τ solves the quadratic
    /// h(τ) = a = Γₑ·duration, and a < 3 bounds the duration (a gate cannot slow down). Before
    /// the gate opens (Γₑ = 0) it is a fresh gate from `t`. σ continues from its value now.
    pub fn retimed(&self, t: f64, duration: f64) -> Result<Self, GateError> {
        if t.is_nan() || t.abs() > MAX_GATE_TIME {
            return Err(GateError::Start(t));
        }
        if !(duration > 0.0 && duration <= MAX_GATE_TIME) {
            return Err(GateError::Duration(duration));
        }
        let (gamma, sigma) = (self.gamma(t), self.sigma(t));
        let end = t + duration;
        if gamma == 0.0 || !sigma.is_finite() {
            return Ok(Self::Resumed { end, duration, offset: if sigma.is_finite() { sigma } else { 0.0 } });
        }
        let a = gamma * duration;
        if a >= 3.0 {
            return Err(GateError::TooLong { gamma, duration, longest: 3.0 / gamma });
        }
        let tau = (3.0 * a + (15.0 * a * (8.0 - a)).sqrt()) / (60.0 - 12.0 * a);
        let total = duration / (1.0 - tau);
        let offset = sigma - Self::Resumed { end, duration: total, offset: 0.0 }.sigma(t);
        Ok(Self::Resumed { end, duration: total, offset })
    }

    /// When the gate opens (a resumed gate: when its course would have begun).
    pub fn start(&self) -> f64 {
        match *self {
            Self::Terminal { t0, .. } | Self::Constant { t0, .. } => t0,
            Self::Resumed { end, duration, .. } => end - duration,
        }
    }

    /// The deadline t₀ + T (`None` for a constant gate).
    pub fn end(&self) -> Option<f64> {
        match *self {
            Self::Terminal { t0, duration } => Some(t0 + duration),
            Self::Resumed { end, .. } => Some(end),
            Self::Constant { .. } => None,
        }
    }

    /// Remaining fraction s = 1 − τ of the gate at `t`, in [0, 1].
    fn remaining(t0: f64, duration: f64, t: f64) -> f64 {
        (1.0 - (t - t0) / duration).clamp(0.0, 1.0)
    }

    /// (s, T, σ offset) at `t` for a terminal or resumed gate (a resumed gate counts s from its
    /// exact deadline).
    fn course_at(&self, t: f64) -> Option<(f64, f64, f64)> {
        match *self {
            Self::Terminal { t0, duration } => Some((Self::remaining(t0, duration, t), duration, 0.0)),
            Self::Resumed { end, duration, offset } => Some((((end - t) / duration).clamp(0.0, 1.0), duration, offset)),
            Self::Constant { .. } => None,
        }
    }

    /// The minimum-jerk profile ξ(t): 0 before the gate, 1 from its deadline on (a constant
    /// gate has no profile: 0). A resumed gate's: 1 − e^(−σ).
    pub fn xi(&self, t: f64) -> f64 {
        match self.course_at(t) {
            Some((s, _, offset)) => 1.0 - (-offset).exp() * min_jerk(s),
            None => 0.0,
        }
    }

    /// Γ(t), Eq. (A1). 0 outside (t₀, t₀ + T); finite inside, diverging like 3/(t₀ + T − t).
    pub fn gamma(&self, t: f64) -> f64 {
        if let Self::Constant { t0, rate } = *self {
            return if t > t0 { rate } else { 0.0 };
        }
        match self.course_at(t) {
            Some((s, duration, _)) if s > 0.0 && s < 1.0 => Self::gamma_at_remaining(duration, s),
            _ => 0.0,
        }
    }

    /// Γ = 30τ² / (T s (10 − 15s + 6s²)) with s = 1 − τ (ξ̇/(1 − ξ) simplified by s²).
    fn gamma_at_remaining(duration: f64, s: f64) -> f64 {
        let tau = 1.0 - s;
        Self::gamma_at(duration, s, tau)
    }

    /// The same with the elapsed fraction τ given to full precision.
    fn gamma_at(duration: f64, s: f64, tau: f64) -> f64 {
        30.0 * tau * tau / (duration * s * (10.0 - 15.0 * s + 6.0 * s * s))
    }

    /// Progress σ(t) = ∫_{-∞}^{t} Γ = −ln(1 − ξ(t)): 0 before the gate, ∞ from its deadline on
    /// (a resumed gate: its offset added).
    pub fn sigma(&self, t: f64) -> f64 {
        if let Self::Constant { t0, rate } = *self {
            return rate * (t - t0).max(0.0);
        }
        let Some((s, _, offset)) = self.course_at(t) else { return 0.0 };
        offset
            + if s == 1.0 {
                0.0
            } else if s == 0.0 {
                f64::INFINITY
            } else if s > 0.5 {
                // Early on ξ is small: −ln(1 − ξ) = −ln_1p(−ξ) keeps full relative accuracy.
                -(-min_jerk(1.0 - s)).ln_1p()
            } else {
                -min_jerk(s).ln()
            }
    }

    /// The exact integral ∫_a^b Γ dt = σ(b) − σ(a) (∞ if b reaches the deadline).
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let (Some((sa, ..)), Some((sb, ..))) = (self.course_at(a), self.course_at(b)) else {
            return self.sigma(b) - self.sigma(a);
        };
        if sb == 0.0 && sa > 0.0 {
            return f64::INFINITY;
        }
        if sa == sb {
            return 0.0;
        }
        (min_jerk(sa) / min_jerk(sb)).ln()
    }

    /// The time at which the progress reaches `sigma` (the inverse of [`sigma`](Self::sigma);
    /// the deadline for σ = ∞). Solves ξ(s) = e^(−σ) for the remaining fraction s by guarded
    /// Newton steps, accurate to round-off.
    pub fn time_at_sigma(&self, sigma: f64) -> f64 {
        self.clock_at_sigma(sigma).0
    }

    /// Γ expressed at progress σ (accurate near the deadline, where t cannot resolve s).
    pub fn gamma_at_sigma(&self, sigma: f64) -> f64 {
        self.clock_at_sigma(sigma).1
    }

    /// (t, Γ) at progress σ with one inversion: what a σ-time integrator needs at every stage.
    pub fn clock_at_sigma(&self, sigma: f64) -> (f64, f64) {
        let (end, duration, offset) = match *self {
            Self::Constant { t0, rate } => return (if rate > 0.0 { t0 + sigma / rate } else { f64::INFINITY }, rate),
            Self::Terminal { t0, duration } => (t0 + duration, duration, 0.0),
            Self::Resumed { end, duration, offset } => (end, duration, offset),
        };
        let (s, tau) = Self::remaining_at_sigma(sigma - offset);
        let gamma = if s == 0.0 { f64::INFINITY } else { Self::gamma_at(duration, s, tau) };
        let t = match *self {
            Self::Terminal { t0, .. } => t0 + duration * tau,
            _ => end - duration * s,
        };
        (t, gamma)
    }

    /// (s, τ): the remaining and elapsed fractions of the gate at progress σ, each to full
    /// relative precision.
    fn remaining_at_sigma(sigma: f64) -> (f64, f64) {
        if sigma <= 0.0 {
            return (1.0, 0.0);
        }
        if sigma == f64::INFINITY {
            return (0.0, 1.0);
        }
        // Solve ξ(x) = c in whichever of s (remaining) and τ = 1 − s (elapsed) is the smaller,
        // where ξ ≈ 10x³ and the cube-root guess is already close: c = e^(−σ) late in the gate,
        // c = 1 − e^(−σ) early (the symmetry 1 − ξ(τ) = ξ(1 − τ)). Guarded Newton steps on the
        // polynomial converge in a few iterations; both sides are ~c, so x keeps full relative
        // precision. Past σ ≈ 700, c underflows: s ≈ (e^(−σ)/10)^⅓ is then exact to rounding.
        let late = sigma > std::f64::consts::LN_2;
        let c = if late { (-sigma).exp() } else { -(-sigma).exp_m1() };
        // x ≈ (c/10)^⅓, computed in logs: e^(−σ) underflows long before x does.
        let ln_c = if late { -sigma } else { c.ln() };
        let mut x = ((ln_c - std::f64::consts::LN_10) / 3.0).exp().min(0.5);
        if c > 0.0 {
            let (mut lo, mut hi) = (0.0_f64, 0.5_f64);
            for _ in 0..60 {
                let g = min_jerk(x) - c;
                if g == 0.0 {
                    break;
                }
                if g > 0.0 {
                    hi = x;
                } else {
                    lo = x;
                }
                let dg = 30.0 * x * x * (1.0 - x) * (1.0 - x);
                let next = x - g / dg;
                // The bracket is inclusive: a converged step lands on the bound it just set.
                let next = if next >= lo && next <= hi && dg > 0.0 { next } else { 0.5 * (lo + hi) };
                let step = (next - x).abs();
                x = next;
                if step <= 2.0 * f64::EPSILON * x {
                    break;
                }
            }
        }
        if late { (x, 1.0 - x) } else { (1.0 - x, x) }
    }
}
