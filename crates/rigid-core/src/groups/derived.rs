//! The composite operations of every group, written once (CONVENTIONS.md, "One set of
//! operations per group").
//!
//! [`derived_ops!`] is invoked by each group file with its group and tangent types. It defines
//! `oplus`, `ominus`, `rplus`, `rminus`, `lplus`, `lminus`, `interpolate` and `angle_to` from
//! the group's own `compose`, `inverse`, `exp`, `log` and the tangent's `angle`, and, for a
//! rotation group (`derived_ops!(rotation ...)`), `slerp` = `interpolate`. No group has a
//! hand-written copy, so the meanings cannot drift apart:
//!
//! - `a.oplus(b)` = a b; `b.ominus(a)` = a⁻¹ b;
//! - `x.rplus(τ)` = x Exp(τ); `b.rminus(a)` = Log(a⁻¹ b);
//! - `x.lplus(τ)` = Exp(τ) x; `b.lminus(a)` = Log(b a⁻¹);
//! - `a.interpolate(b, t)` = a Exp(t Log(a⁻¹ b));
//! - `a.angle_to(b)` = |angle of Log(a⁻¹ b)| ∈ [0, π].
//!
//! The macro is compiled once (this file is not one of the per-width group files); the names
//! `Real`, `compose`, `inverse`, `exp`, `log` and `angle` resolve where it is invoked.

/// Defines the composite operations of a group from `compose`, `inverse`, `exp`, `log` and the
/// tangent's `angle` (see the module docs).
macro_rules! derived_ops {
    (rotation $group:ident, $tangent:ident) => {
        derived_ops!($group, $tangent);

        impl $group {
            /// Spherical linear interpolation, the same as `interpolate`:
            /// `self · Exp(t · Log(self⁻¹ · other))` along the shorter arc (`t = 0` gives `self`,
            /// `t = 1` gives `other`; for rotations exactly π apart one of the two arcs).
            #[inline]
            #[must_use]
            pub fn slerp(self, other: Self, t: Real) -> Self {
                self.interpolate(other, t)
            }
        }
    };
    ($group:ident, $tangent:ident) => {
        impl $group {
            /// The lecture's "smart plus" `x_a ⊕ x_b = x_a x_b` with `self = x_a` (the same as
            /// `compose`).
            #[inline]
            #[must_use]
            pub fn oplus(self, other: Self) -> Self {
                self.compose(other)
            }

            /// The lecture's "smart minus" `x_b ⊖ x_a = x_a⁻¹ x_b` with `self = x_b` and
            /// `other = x_a`: `b` seen from `a`, so `a.oplus(b.ominus(a))` is `b`.
            #[inline]
            #[must_use]
            pub fn ominus(self, other: Self) -> Self {
                other.inverse().compose(self)
            }

            /// Right plus `self · Exp(τ)` (τ in the body frame of `self`).
            #[inline]
            #[must_use]
            pub fn rplus(self, tau: $tangent) -> Self {
                self.compose(Self::exp(tau))
            }

            /// Right minus `Log(other⁻¹ · self)`, so `other.rplus(self.rminus(other))` is `self`.
            #[inline]
            #[must_use]
            pub fn rminus(self, other: Self) -> $tangent {
                self.ominus(other).log()
            }

            /// Left plus `Exp(τ) · self` (τ in the world frame).
            #[inline]
            #[must_use]
            pub fn lplus(self, tau: $tangent) -> Self {
                Self::exp(tau).compose(self)
            }

            /// Left minus `Log(self · other⁻¹)`, so `other.lplus(self.lminus(other))` is `self`.
            #[inline]
            #[must_use]
            pub fn lminus(self, other: Self) -> $tangent {
                self.compose(other.inverse()).log()
            }

            /// Geodesic interpolation `self · Exp(t · Log(self⁻¹ · other))`: `self` at `t = 0`,
            /// `other` at `t = 1` (a constant body-frame tangent in between; any real `t`
            /// extrapolates). When the relative rotation is exactly π one of the two geodesics
            /// is taken.
            #[inline]
            #[must_use]
            pub fn interpolate(self, other: Self, t: Real) -> Self {
                self.rplus(other.rminus(self) * t)
            }

            /// The rotation angle ∈ [0, π] of `self⁻¹ · other`, the magnitude of the angle of
            /// `Log(self⁻¹ · other)` (the geodesic distance of the rotations).
            #[inline]
            #[must_use]
            pub fn angle_to(self, other: Self) -> Real {
                other.rminus(self).angle().abs()
            }
        }
    };
}
