//! Keeping every wheel within its speed limit (see [`Saturated`] for the maths).

use nalgebra::SVector;
use smallsize_types::BodyVelocity;

use crate::{KinematicsError, RobotGeometry, WheelSpeeds};

/// A command after saturation, and what each saturation variant optimises.
///
/// Let `s_max` be the rim speed limit, `a = J[v_x, v_y, 0]ᵀ` the wheel speeds of the
/// commanded translation and `b = J[0, 0, ω]ᵀ` those of the commanded rotation. Both
/// variants return `(λ v, κ ω)` with scales `0 ≤ λ, κ ≤ 1`, so the linear velocity keeps
/// its direction and sense exactly. The feasible scales form the convex polygon
/// `F = {(λ, κ) ∈ [0, 1]² : |λ a_n + κ b_n| ≤ s_max ∀ n}`, and each variant is the exact,
/// closed-form optimum of a linear objective over it:
///
/// * [`RobotGeometry::saturate_preserving_direction`]: `λ = κ`, the largest such point of
///   `F` on the diagonal, the 1-D LP `λ* = min(1, s_max / max_n |a_n + b_n|)`. The whole
///   twist `[v_x, v_y, ω]` keeps its direction: the robot drives the same arc (same
///   curvature `ω / |v|`), only slower. Optimal in the sense: the fastest command that is
///   a non-negative multiple of the requested one.
/// * [`RobotGeometry::saturate_rotation_first`]: lexicographic. First the largest `κ` of
///   any point of `F` (the most rotation any command `(λ v, κ ω)` can have), then the
///   largest `λ` with `(λ, κ*) ∈ F` (the fastest travel along the commanded direction
///   with that rotation). `λ` is eliminated by Fourier–Motzkin: with `σ_n = sign a_n`,
///   `λ` must lie between the lower bounds `0` and `(−s_max − σ_n b_n κ)/|a_n|` and the
///   upper bounds `1` and `(s_max − σ_n b_n κ)/|a_n|`; every (upper, lower) pair is one
///   linear inequality in `κ`, so `κ*` is the least of `O(N²)` ratios. Optimal in the
///   sense: heading control is never sacrificed for speed. Since the diagonal point of
///   the first variant lies in `F`, it never rotates less than that variant; it may
///   translate less (the rotation uses wheel headroom), and the path curvature changes.
///   If the rotation alone is feasible, `κ* = 1`. When every wheel has the same rotation
///   coefficient (axles through the centre at one radius, as on the thesis robot) and the
///   drive directions do not all lie in one half-plane, translating cannot help a
///   rotation the wheels cannot make alone: the result is then the largest feasible spin
///   with `λ = 0`. On other layouts translating may relieve the tightest wheel, and the
///   optimum then includes that translation.
///
/// Neither maximises speed over *all* directions: that would change the direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturated<const N: usize = 4> {
    /// The command actually sent, robot frame: `(λ v_x, λ v_y, κ ω)`.
    pub velocity: BodyVelocity,
    /// `λ ∈ [0, 1]`: factor applied to the linear velocity (1 = unchanged).
    pub linear_scale: f64,
    /// `κ ∈ [0, 1]`: factor applied to the angular velocity (1 = unchanged).
    pub angular_scale: f64,
    /// Wheel speeds of [`Saturated::velocity`]; `|rim_n| ≤ s_max` up to rounding (a
    /// few ulp; the tests check a relative 1e-12).
    pub wheels: WheelSpeeds<N>,
}

impl<const N: usize> RobotGeometry<N> {
    /// Scales the whole command by one factor so that no wheel exceeds
    /// [`RobotGeometry::rim_speed_limit`]; see [`Saturated`] for optimality.
    ///
    /// # Errors
    /// [`KinematicsError::NonFiniteInput`] if the command is not finite.
    #[inline]
    pub fn saturate_preserving_direction(
        &self,
        velocity: &BodyVelocity,
    ) -> Result<Saturated<N>, KinematicsError> {
        check(velocity)?;
        let rim = self.rim_speeds(velocity);
        let peak = rim.amax();
        // λ* = min(1, s_max / max|s_n|)
        let scale = if peak > self.rim_limit { self.rim_limit / peak } else { 1.0 };
        Ok(self.finish(velocity, scale, scale, rim * scale))
    }

    /// Keeps the rotation (or as much of it as any command `(λ v, κ ω)` allows), then
    /// drives as fast along the commanded direction as the remaining headroom allows, so
    /// that no wheel exceeds [`RobotGeometry::rim_speed_limit`]; see the
    /// [`Saturated`] for optimality.
    ///
    /// # Errors
    /// [`KinematicsError::NonFiniteInput`] if the command is not finite.
    #[inline]
    pub fn saturate_rotation_first(
        &self,
        velocity: &BodyVelocity,
    ) -> Result<Saturated<N>, KinematicsError> {
        check(velocity)?;
        let limit = self.rim_limit;
        // b = J[0, 0, ω]ᵀ,  a = J[v_x, v_y, 0]ᵀ
        let b: SVector<f64, N> = self.J.column(2) * velocity.angular;
        let a: SVector<f64, N> =
            self.J.column(0) * velocity.linear.x + self.J.column(1) * velocity.linear.y;
        // Wheel n bounds λ by (±s − β_n κ)/|a_n|, β_n = sign(a_n) b_n.
        let abs_a = a.abs();
        let beta = SVector::<f64, N>::from_fn(|n, _| if a[n] < 0.0 { -b[n] } else { b[n] });

        // κ* = 1 when the rotation alone is feasible ((λ, κ) = (0, 1) ∈ F); otherwise
        // the least upper bound on κ from every pair (upper_i ≥ lower_j).
        let mut kappa = 1.0_f64;
        let wheels_to_pair = if b.amax() <= limit { 0 } else { N };
        for i in 0..wheels_to_pair {
            if abs_a[i] == 0.0 {
                // No λ term: |κ b_i| ≤ s directly.
                if b[i].abs() * kappa > limit {
                    kappa = limit / b[i].abs();
                }
                continue;
            }
            // upper_i ≥ 0:  β_i κ ≤ s
            if beta[i] * kappa > limit {
                kappa = limit / beta[i];
            }
            // 1 ≥ lower_i:  −β_i κ ≤ s + |a_i|
            if -beta[i] * kappa > limit + abs_a[i] {
                kappa = (limit + abs_a[i]) / -beta[i];
            }
            // upper_i ≥ lower_j:  κ (β_i |a_j| − β_j |a_i|) ≤ s (|a_i| + |a_j|)
            for j in 0..N {
                if j == i || abs_a[j] == 0.0 {
                    continue;
                }
                let e = beta[i] * abs_a[j] - beta[j] * abs_a[i];
                let c = limit * (abs_a[i] + abs_a[j]);
                if e * kappa > c {
                    kappa = c / e;
                }
            }
        }

        // λ* = min(1, min_i upper_i(κ*)), clamped at 0 against rounding.
        let mut lambda = 1.0_f64;
        for i in 0..N {
            if abs_a[i] > 0.0 {
                lambda = lambda.min((limit - beta[i] * kappa) / abs_a[i]);
            }
        }
        let lambda = lambda.max(0.0);
        Ok(self.finish(velocity, lambda, kappa, a * lambda + b * kappa))
    }

    #[inline]
    fn finish(
        &self,
        velocity: &BodyVelocity,
        linear_scale: f64,
        angular_scale: f64,
        rim: SVector<f64, N>,
    ) -> Saturated<N> {
        Saturated {
            velocity: BodyVelocity {
                linear: velocity.linear * linear_scale,
                angular: velocity.angular * angular_scale,
            },
            linear_scale,
            angular_scale,
            wheels: self.wheel_speeds_from_rim(&rim),
        }
    }
}

#[inline]
fn check(velocity: &BodyVelocity) -> Result<(), KinematicsError> {
    if velocity.is_finite() {
        Ok(())
    } else {
        Err(KinematicsError::NonFiniteInput { input: "velocity" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Drivetrain;
    use nalgebra::Point2;
    use proptest::prelude::*;
    use smallsize_types::Wheel;

    const TOL: f64 = 1e-12;

    fn command() -> impl Strategy<Value = BodyVelocity> {
        (-10.0..10.0f64, -10.0..10.0f64, -60.0..60.0f64)
            .prop_map(|(x, y, w)| BodyVelocity::new(x, y, w))
    }

    fn geometries() -> (RobotGeometry<3>, RobotGeometry<4>, RobotGeometry<5>, RobotGeometry<4>) {
        let dt = Drivetrain::thesis();
        // A lopsided layout: unequal radii, axles not through the centre, so the
        // rotation coefficients differ and translating can relieve the tightest wheel.
        let skewed =
            [(0.07, 0.03, 1.9), (-0.05, 0.06, 3.5), (-0.04, -0.07, 5.2), (0.06, -0.05, 0.4)]
                .map(|(x, y, beta)| Wheel { position: Point2::new(x, y), drive_angle: beta });
        (
            RobotGeometry::from_polar_angles([0.5, 2.6, 4.4], 0.085, dt).unwrap(),
            RobotGeometry::thesis(),
            RobotGeometry::from_polar_angles([0.3, 1.5, 2.5, 3.9, 5.1], 0.085, dt).unwrap(),
            RobotGeometry::new(skewed, dt).unwrap(),
        )
    }

    /// Independent reference for a 1-D LP: bisection on `t ∈ [0, 1]` for the largest
    /// feasible point of a convex feasibility predicate with `feasible(0)`.
    fn bisect_max(feasible: impl Fn(f64) -> bool) -> f64 {
        if feasible(1.0) {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if feasible(mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    /// Independent reference for rotation-first: enumerate the vertices of the feasible
    /// polygon `F ⊂ [0, 1]²` (pairwise intersections of its edge lines), take the largest
    /// `κ`, then the largest `λ` among vertices at that `κ`.
    fn lexicographic_by_vertices<const N: usize>(
        g: &RobotGeometry<N>,
        v: &BodyVelocity,
    ) -> (f64, f64) {
        let s = g.rim_speed_limit();
        let j = g.mixing_matrix();
        let a: Vec<f64> = (0..N).map(|n| j[(n, 0)] * v.linear.x + j[(n, 1)] * v.linear.y).collect();
        let b: Vec<f64> = (0..N).map(|n| j[(n, 2)] * v.angular).collect();
        // Lines p λ + q κ = r.
        let mut lines = vec![(1.0, 0.0, 0.0), (1.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)];
        for n in 0..N {
            lines.push((a[n], b[n], s));
            lines.push((a[n], b[n], -s));
        }
        let slack = 1e-9 * (1.0 + s);
        let feasible = |l: f64, k: f64| {
            (-1e-12..=1.0 + 1e-12).contains(&l)
                && (-1e-12..=1.0 + 1e-12).contains(&k)
                && (0..N).all(|n| (l * a[n] + k * b[n]).abs() <= s + slack)
        };
        let mut vertices = vec![];
        for x in 0..lines.len() {
            for y in x + 1..lines.len() {
                let (p1, q1, r1) = lines[x];
                let (p2, q2, r2) = lines[y];
                let det = p1 * q2 - p2 * q1;
                if det.abs() < 1e-14 {
                    continue;
                }
                let l = (r1 * q2 - r2 * q1) / det;
                let k = (p1 * r2 - p2 * r1) / det;
                if feasible(l, k) {
                    vertices.push((l, k));
                }
            }
        }
        let kappa = vertices.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let lambda = vertices
            .iter()
            .filter(|p| p.1 >= kappa - 1e-9)
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max);
        (kappa.clamp(0.0, 1.0), lambda.clamp(0.0, 1.0))
    }

    fn check_invariants<const N: usize>(
        g: &RobotGeometry<N>,
        v: &BodyVelocity,
        out: &Saturated<N>,
    ) -> Result<(), TestCaseError> {
        let limit = g.rim_speed_limit();
        // Never above any wheel limit, and the reported wheel speeds are the command's.
        prop_assert!(out.wheels.rim.amax() <= limit * (1.0 + TOL));
        prop_assert!((g.rim_speeds(&out.velocity) - out.wheels.rim).amax() < TOL * (1.0 + limit));
        // Direction of travel kept: a non-negative multiple, same sense.
        prop_assert!((0.0..=1.0).contains(&out.linear_scale));
        prop_assert!((0.0..=1.0).contains(&out.angular_scale));
        let cross = v.linear.perp(&out.velocity.linear);
        prop_assert!(cross.abs() <= TOL * (1.0 + v.linear.norm_squared()));
        prop_assert!(v.linear.dot(&out.velocity.linear) >= 0.0);
        prop_assert!(out.velocity.angular * v.angular >= 0.0);
        Ok(())
    }

    fn check_both<const N: usize>(
        g: &RobotGeometry<N>,
        v: &BodyVelocity,
    ) -> Result<(), TestCaseError> {
        let limit = g.rim_speed_limit();
        let feasible = |lin: f64, ang: f64| {
            let c = BodyVelocity { linear: v.linear * lin, angular: v.angular * ang };
            g.rim_speeds(&c).amax() <= limit
        };

        let d = g.saturate_preserving_direction(v).unwrap();
        check_invariants(g, v, &d)?;
        prop_assert_eq!(d.linear_scale, d.angular_scale);
        let reference = bisect_max(|t| feasible(t, t));
        prop_assert!(
            (d.linear_scale - reference).abs() < 1e-9,
            "{} vs {}",
            d.linear_scale,
            reference
        );

        let r = g.saturate_rotation_first(v).unwrap();
        check_invariants(g, v, &r)?;
        let (kappa, lambda) = lexicographic_by_vertices(g, v);
        prop_assert!((r.angular_scale - kappa).abs() < 1e-9, "{} vs {}", r.angular_scale, kappa);
        prop_assert!((r.linear_scale - lambda).abs() < 1e-7, "{} vs {}", r.linear_scale, lambda);
        // It never rotates less than the direction-preserving variant (whose point is
        // feasible for the rotation-first problem).
        prop_assert!(r.angular_scale >= d.angular_scale - 1e-12);
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(192))]

        #[test]
        fn saturation_respects_limits_keeps_direction_and_is_optimal(v in command()) {
            let (g3, g4, g5, skewed) = geometries();
            check_both(&g4, &v)?;
            check_both(&g3, &v)?;
            check_both(&g5, &v)?;
            check_both(&skewed, &v)?;
        }

        #[test]
        fn feasible_commands_pass_unchanged(v in command(), shrink in 0.0..1.0f64) {
            let g = RobotGeometry::thesis();
            // Shrink into the feasible set first.
            let peak = g.rim_speeds(&v).amax();
            let s = if peak > 0.0 { shrink * g.rim_speed_limit() / peak } else { 1.0 };
            let v = BodyVelocity { linear: v.linear * s, angular: v.angular * s };
            for out in [g.saturate_preserving_direction(&v).unwrap(), g.saturate_rotation_first(&v).unwrap()] {
                prop_assert_eq!(out.velocity, v);
                prop_assert_eq!((out.linear_scale, out.angular_scale), (1.0, 1.0));
            }
        }
    }

    #[test]
    fn top_forward_speed_of_the_thesis_robot_is_about_three_metres_per_second() {
        let g = RobotGeometry::thesis();
        let out = g.saturate_preserving_direction(&BodyVelocity::new(100.0, 0.0, 0.0)).unwrap();
        let v = out.velocity.linear.x;
        // Independent: s_max / cos(21.46°), s_max = 4370 rpm · 2π/60 / 4.4 · 0.027 m.
        let s_max = 4370.0 * std::f64::consts::TAU / 60.0 / 4.4 * 0.027;
        assert!((v - s_max / 21.46f64.to_radians().cos()).abs() < 1e-12);
        assert!((2.9..3.1).contains(&v), "{v}");
    }

    #[test]
    fn rotation_beyond_the_limit_leaves_no_room_to_translate_the_tight_wheels() {
        // Pure rotation saturates every wheel of the thesis robot at once (all at R ω),
        // so any translation would push some wheel over: λ = 0.
        let g = RobotGeometry::thesis();
        let out = g.saturate_rotation_first(&BodyVelocity::new(1.0, 0.5, 500.0)).unwrap();
        assert!(out.linear_scale < 1e-12, "{}", out.linear_scale);
        assert!((out.velocity.angular - g.rim_speed_limit() / 0.080).abs() < 1e-9);
    }

    #[test]
    fn on_a_lopsided_layout_translating_can_buy_rotation() {
        // Search the fixed command grid for a case where the rotation alone is infeasible
        // yet rotation-first finds more rotation by also translating (λ > 0): the reason
        // for the 2-D formulation rather than "saturate ω alone, then v".
        let (.., g) = geometries();
        let s = g.rim_speed_limit();
        let mut found = false;
        for i in 0..72 {
            let phi = f64::from(i) * 5f64.to_radians();
            let v = BodyVelocity::new(3.0 * phi.cos(), 3.0 * phi.sin(), 80.0);
            let alone = s / g.rim_speeds(&BodyVelocity::new(0.0, 0.0, 80.0)).amax();
            let r = g.saturate_rotation_first(&v).unwrap();
            assert!(r.angular_scale >= alone - 1e-12);
            if r.angular_scale > alone + 1e-3 {
                assert!(r.linear_scale > 0.0);
                found = true;
            }
        }
        assert!(found);
    }

    #[test]
    fn non_finite_commands_are_typed_errors() {
        let g = RobotGeometry::thesis();
        for v in [BodyVelocity::new(f64::NAN, 0.0, 0.0), BodyVelocity::new(0.0, 0.0, f64::INFINITY)]
        {
            let e = KinematicsError::NonFiniteInput { input: "velocity" };
            assert_eq!(g.saturate_preserving_direction(&v).unwrap_err(), e);
            assert_eq!(g.saturate_rotation_first(&v).unwrap_err(), e);
        }
    }

    #[test]
    fn zero_command_stays_zero() {
        let g = RobotGeometry::thesis();
        let out = g.saturate_rotation_first(&BodyVelocity::default()).unwrap();
        assert_eq!(out.velocity, BodyVelocity::default());
        assert_eq!(out.wheels.rim.amax(), 0.0);
    }
}
