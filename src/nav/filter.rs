//! The discrete Kalman filter on fixed-size matrices: predict with (Φ, Q_d) of the core (the
//! later states are random constants), sequential scalar updates in Joseph form with
//! chi-square gating, a uniform fusion-status record per measurement, and a covariance health
//! check at every prediction.
//!
//! Only the states of the [`Active`] set are carried: the others keep zero variance and are
//! skipped by every product, so a mode pays for the states it uses and no more.

use super::state::*;
use nalgebra::SMatrix;

/// One scalar measurement `z = h·x + v`, `v ~ N(0, r)`.
#[derive(Debug, Clone, Copy)]
pub struct ScalarMeasurement {
    pub z: f64,
    pub h: StateVec,
    pub r: f64,
}

/// A measurement that passed the gate: `P h`, its innovation variance `S = h P hᵀ + r` (> 0)
/// and its innovation `ν = z − h x`, what the update's gain is made of.
#[derive(Debug, Clone, Copy)]
pub struct Innovation {
    pub ph: StateVec,
    pub s: f64,
    pub nu: f64,
}

/// Outcome of fusing one measurement (PX4's estimator_aid_source record, in spirit).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct FusionStatus {
    pub observation: f64,
    pub variance: f64,
    pub innovation: f64,
    pub innovation_variance: f64,
    /// ν²/(S·gate); > 1 means rejected.
    pub test_ratio: f64,
    pub rejected: bool,
    pub fused: bool,
    pub time_last_fuse: f64,
    /// Samples fused and rejected so far.
    pub fused_count: u64,
    pub rejected_count: u64,
}

/// What the covariance check found, counted over the filter's life (KF-GINS `checkCov` in
/// spirit: a broken covariance is reported, not hidden by `max(0)`).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct CovarianceHealth {
    /// Predictions checked (variances at every one; symmetry after P was written from outside
    /// the filter's own equations, which keep it exactly symmetric).
    pub checks: u64,
    /// Checks that found a negative variance.
    pub negative_variance: u64,
    /// Checks that found a non-finite variance.
    pub non_finite: u64,
    /// Checks that found the covariance asymmetric beyond [`ASYMMETRY_TOLERANCE`].
    pub asymmetric: u64,
    /// Largest asymmetry seen, |P_ij − P_ji| / √(P_ii P_jj).
    pub max_asymmetry: f64,
}

impl CovarianceHealth {
    pub fn ok(&self) -> bool {
        self.negative_variance == 0 && self.non_finite == 0 && self.asymmetric == 0
    }
}

/// Relative asymmetry above which a check counts: the sequential updates leave round-off of
/// order 1e-16 relative between predictions, far below this.
pub const ASYMMETRY_TOLERANCE: f64 = 1e-9;

/// A past state smoothed by the measurements that follow it (fixed-point smoothing): the
/// estimate and covariance of the state at `t` given every measurement fused since, and its
/// cross-covariance with the current state. What the fixed-interval smoother needs at its
/// epochs ([`crate::nav::smoother`]).
#[derive(Debug, Clone)]
pub struct Anchor {
    pub t: f64,
    pub x: StateVec,
    pub p: StateMat,
    /// Cov(x(t), x(now)).
    pub cross: StateMat,
}

#[derive(Debug, Clone)]
pub struct Kalman {
    pub x: StateVec,
    pub p: StateMat,
    active: Active,
    health: CovarianceHealth,
    anchor: Option<Box<Anchor>>,
    /// P was written other than by `predict` and `update` (which write both triangles alike
    /// and cannot break its symmetry): measure the symmetry at the next check.
    updated: bool,
}

impl Kalman {
    /// A filter carrying the `active` states, starting at zero estimate and covariance `p0`
    /// (its rows and columns of states not carried are dropped).
    pub fn new(p0: StateMat, active: Active) -> Self {
        let mut p = p0;
        for i in 0..N {
            if !active.contains(i) {
                p.row_mut(i).fill(0.0);
                p.column_mut(i).fill(0.0);
            }
        }
        Self {
            x: StateVec::zeros(),
            p,
            active,
            health: CovarianceHealth::default(),
            anchor: None,
            updated: true,
        }
    }

    /// Starts smoothing the current state (time `t`) by the measurements to come; returns the
    /// anchor that was running, if any, with what it had gathered.
    pub fn set_anchor(&mut self, t: f64) -> Option<Box<Anchor>> {
        let new = Box::new(Anchor {
            t,
            x: self.x,
            p: self.p,
            cross: self.p,
        });
        self.anchor.replace(new)
    }

    /// Marks P as written from outside the filter's equations (its symmetry is measured at the
    /// next check).
    pub fn touched(&mut self) {
        self.updated = true;
    }

    /// The running anchor, if any.
    pub fn anchor(&self) -> Option<&Anchor> {
        self.anchor.as_deref()
    }

    /// Drops the running anchor (the covariance was changed outside the filter equations).
    pub fn clear_anchor(&mut self) {
        self.anchor = None;
    }

    pub fn active(&self) -> &Active {
        &self.active
    }

    pub fn health(&self) -> &CovarianceHealth {
        &self.health
    }

    /// 1σ of state `i`; NaN if its variance is negative (which the health check counts).
    pub fn sigma(&self, i: usize) -> f64 {
        let v = self.p[(i, i)];
        if v < 0.0 { f64::NAN } else { v.sqrt() }
    }

    /// `x ← Φx`, `P ← ΦPΦᵀ + Q_d` with Φ = diag(Φ_core, I), Q_d = diag(Q_d,core, 0) (the later
    /// states are random constants): the core's congruence, and Φ_core times the core column
    /// of each carried later state; kept symmetric, and the covariance checked.
    pub fn predict(&mut self, phi: &CoreMat, qd: &CoreMat) {
        self.check();
        let xc: CoreVec = self.x.fixed_rows::<CORE>(0).into();
        self.x.fixed_rows_mut::<CORE>(0).copy_from(&(phi * xc));
        // Column-major storage, column c of P at p[N c .. N c + N]: blocks move by slices.
        let p = self.p.as_mut_slice();
        let mut pcc = CoreMat::zeros();
        for c in 0..CORE {
            pcc.as_mut_slice()[CORE * c..CORE * (c + 1)].copy_from_slice(&p[N * c..N * c + CORE]);
        }
        let pcc = super::linalg::congruence(phi, &pcc) + qd;
        for c in 0..CORE {
            p[N * c..N * c + CORE].copy_from_slice(&pcc.as_slice()[CORE * c..CORE * (c + 1)]);
        }
        for &j in self.active.augmented() {
            let col = CoreVec::from_column_slice(&p[N * j..N * j + CORE]);
            let col = phi * col;
            p[N * j..N * j + CORE].copy_from_slice(col.as_slice());
            for (r, v) in col.iter().enumerate() {
                p[j + N * r] = *v;
            }
        }
        if let Some(an) = self.anchor.as_deref_mut() {
            // Cov(x(t), Φ x(now)) = Cross Φᵀ (the later states' columns are unchanged).
            let c: SMatrix<f64, N, CORE> = an.cross.fixed_view::<N, CORE>(0, 0).into();
            let c = super::linalg::mul_transpose_sparse_rows(&c, phi);
            an.cross.fixed_view_mut::<N, CORE>(0, 0).copy_from(&c);
        }
    }

    /// Checks the covariance: variances ≥ 0 and finite at every prediction; symmetry (and
    /// symmetrising) when P was written from outside since the last check — the filter's own
    /// prediction and update write both triangles alike. A non-finite off-diagonal entry reaches
    /// the diagonal through the next prediction and is counted there.
    fn check(&mut self) {
        let h = &mut self.health;
        h.checks += 1;
        let mut negative = false;
        let mut non_finite = false;
        if !std::mem::take(&mut self.updated) {
            for &j in self.active.indices() {
                let pjj = self.p[(j, j)];
                negative |= pjj < 0.0;
                non_finite |= !pjj.is_finite();
            }
            h.negative_variance += u64::from(negative);
            h.non_finite += u64::from(non_finite);
            return;
        }
        // The largest d²/s of asymmetry d = P_ij − P_ji against s = P_ii·P_jj, kept as a
        // fraction so that the loop needs no division.
        let (mut worst_d2, mut worst_s) = (0.0, 1.0);
        let idx = self.active.indices();
        // Column-major storage: P_ij is p[i + N j].
        let p = self.p.as_mut_slice();
        for (b, &j) in idx.iter().enumerate() {
            let pjj = p[j + N * j];
            negative |= pjj < 0.0;
            non_finite |= !pjj.is_finite();
            for &i in &idx[..b] {
                let (ij, ji) = (i + N * j, j + N * i);
                let (pij, pji) = (p[ij], p[ji]);
                let d = pij - pji;
                let d2 = d * d;
                let s = (p[i + N * i] * pjj).abs();
                if d2 * worst_s > worst_d2 * s {
                    (worst_d2, worst_s) = (d2, s);
                }
                let m = 0.5 * (pij + pji);
                p[ij] = m;
                p[ji] = m;
            }
        }
        let asym = if worst_s > 0.0 {
            (worst_d2 / worst_s).sqrt()
        } else if worst_d2 > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        h.negative_variance += u64::from(negative);
        h.non_finite += u64::from(non_finite);
        h.asymmetric += u64::from(asym > ASYMMETRY_TOLERANCE);
        h.max_asymmetry = h.max_asymmetry.max(asym);
    }

    /// Gates `m` at time `t`: its normalised innovation squared ν²/S against `gate` (a
    /// chi-square threshold with one degree of freedom), the outcome recorded in `status` (the
    /// previous record in, the new one out). An S that is not positive (a negative `r`, a
    /// broken covariance) is rejected rather than divided by, and so is a NaN (a corrupt
    /// observation). The one gate of the filter: [`update`](Self::update) fuses what passes,
    /// [`AidStatus::check`](super::aid::AidStatus::check) only records it. Returns what the
    /// update needs when `m` passed.
    pub fn gate(
        &self,
        t: f64,
        m: &ScalarMeasurement,
        gate: f64,
        status: &mut FusionStatus,
    ) -> Option<Innovation> {
        // P h over the non-zero entries of h (a handful of the 24).
        let mut ph = StateVec::zeros();
        for &k in self.active.indices() {
            let hk = m.h[k];
            if hk != 0.0 {
                ph.axpy(hk, &self.p.column(k), 1.0);
            }
        }
        let s = m.h.dot(&ph) + m.r;
        let nu = m.z - m.h.dot(&self.x);
        let test_ratio = if s > 0.0 {
            nu * nu / (s * gate)
        } else {
            f64::INFINITY
        };
        // NaN (a corrupt observation) must reject too, hence not `test_ratio > 1.0`.
        let rejected = test_ratio.is_nan() || test_ratio > 1.0;
        *status = FusionStatus {
            observation: m.z,
            variance: m.r,
            innovation: nu,
            innovation_variance: s,
            test_ratio,
            rejected,
            fused: !rejected,
            time_last_fuse: if rejected { status.time_last_fuse } else { t },
            fused_count: status.fused_count + u64::from(!rejected),
            rejected_count: status.rejected_count + u64::from(rejected),
        };
        (!rejected).then_some(Innovation { ph, s, nu })
    }

    /// Fuses one scalar measurement at time `t` unless the [`gate`](Self::gate) rejects it.
    /// `status` carries the previous record in and the new one out.
    pub fn update(&mut self, t: f64, m: &ScalarMeasurement, gate: f64, status: &mut FusionStatus) {
        let Some(Innovation { ph, s, nu }) = self.gate(t, m, gate, status) else {
            return;
        };
        let k = ph / s;
        self.x += k * nu;
        self.joseph(&k, &ph, s);
        if let Some(an) = self.anchor.as_deref_mut() {
            // The same measurement conditions the past state through Cov(x(t), z) = Cross h.
            let mut ch = StateVec::zeros();
            for &j in self.active.indices() {
                if m.h[j] != 0.0 {
                    ch.axpy(m.h[j], &an.cross.column(j), 1.0);
                }
            }
            an.x.axpy(nu / s, &ch, 1.0);
            for &j in self.active.indices() {
                an.p.column_mut(j).axpy(-ch[j] / s, &ch, 1.0);
                an.cross.column_mut(j).axpy(-ph[j] / s, &ch, 1.0);
            }
        }
    }

    /// Joseph form `P ← (I−Kh)P(I−Kh)ᵀ + K r Kᵀ`, expanded for a rank-one h:
    /// `P − K(Ph)ᵀ − (Ph)Kᵀ + K (hPhᵀ + r) Kᵀ`. The identity holds for any gain K, so round-off
    /// in K cannot make P indefinite. Written per entry as `P_ij + u_i u_j − (K_i (Ph)_j +
    /// (Ph)_i K_j)` with `u = √s K`: the same products summed in either order for (i, j) and
    /// (j, i), so the result is exactly symmetric. Column j runs over the contiguous rows up to
    /// the last carried state (rows not carried get + 0).
    fn joseph(&mut self, k: &StateVec, ph: &StateVec, s: f64) {
        let idx = self.active.indices();
        let rows = idx.last().map_or(0, |&i| i + 1);
        let u = k * s.sqrt();
        let p = self.p.as_mut_slice();
        let (k, ph, u) = (
            &k.as_slice()[..rows],
            &ph.as_slice()[..rows],
            &u.as_slice()[..rows],
        );
        for &j in idx {
            let (kj, phj, uj) = (k[j], ph[j], u[j]);
            let col = &mut p[N * j..N * j + rows];
            for (i, c) in col.iter_mut().enumerate() {
                *c += u[i] * uj - (k[i] * phj + ph[i] * kj);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd() -> StateMat {
        let a = StateMat::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1 - 0.4);
        a * a.transpose() + StateMat::identity()
    }

    #[test]
    fn joseph_update_equals_textbook_form_for_the_optimal_gain() {
        let mut kf = Kalman::new(spd(), Active::all());
        let p0 = kf.p;
        let mut h = StateVec::zeros();
        h[0] = 1.0;
        h[12] = 1.0;
        h[5] = -250.0;
        h[FV_ID + 2] = 0.7;
        let m = ScalarMeasurement { z: 0.3, h, r: 4.0 };
        let mut st = FusionStatus::default();
        kf.update(1.0, &m, 1e9, &mut st);
        let s = h.dot(&(p0 * h)) + 4.0;
        let k = p0 * h / s;
        let textbook = p0 - k * h.transpose() * p0;
        assert!((kf.p - textbook).abs().max() < 1e-9 * p0.abs().max());
        assert!((kf.x - k * 0.3).abs().max() < 1e-12);
        // Exactly symmetric, bit for bit, after any number of updates.
        for z in [0.1, -2.0, 5.0] {
            let mut h2 = h;
            h2[FV_ID + 4] = z;
            kf.update(1.0, &ScalarMeasurement { z, h: h2, r: 0.3 }, 1e9, &mut st);
        }
        assert_eq!(kf.p, kf.p.transpose());
        assert!(st.fused && !st.rejected && st.time_last_fuse == 1.0 && st.fused_count == 4);
    }

    #[test]
    fn states_not_carried_stay_out() {
        let active = Active::with(&[TAS_SCALE_ID]);
        let mut kf = Kalman::new(spd(), active);
        assert_eq!(kf.p[(FV_ID, FV_ID)], 0.0);
        assert_eq!(kf.p[(FV_ID, 0)], 0.0);
        let mut h = StateVec::zeros();
        h[0] = 1.0;
        h[FV_ID] = 1.0; // a row touching a state not carried changes nothing there
        let mut st = FusionStatus::default();
        kf.update(0.0, &ScalarMeasurement { z: 1.0, h, r: 1.0 }, 1e9, &mut st);
        assert_eq!(kf.x[FV_ID], 0.0);
        assert!(kf.p.row(FV_ID).iter().all(|&v| v == 0.0));
        let phi = CoreMat::identity() * 1.01;
        let before = kf.p[(TAS_SCALE_ID, 0)];
        kf.predict(&phi, &CoreMat::zeros());
        assert!(kf.p.row(FV_ID).iter().all(|&v| v == 0.0));
        assert!((kf.p[(TAS_SCALE_ID, 0)] - 1.01 * before).abs() < 1e-12);
    }

    /// The block prediction equals the dense `ΦPΦᵀ + Q` with the full Φ = diag(Φ_core, I).
    #[test]
    fn block_prediction_equals_the_dense_one() {
        let p0 = spd();
        let mut kf = Kalman::new(p0, Active::all());
        kf.x = StateVec::from_fn(|i, _| i as f64 * 0.1 - 1.0);
        let x0 = kf.x;
        let phi = CoreMat::from_fn(|r, c| {
            if r == c {
                1.0
            } else if (r * 3 + c) % 4 == 0 {
                0.01 * (r as f64 - c as f64)
            } else {
                0.0
            }
        });
        let qd = CoreMat::from_diagonal(&CoreVec::from_element(0.3));
        kf.predict(&phi, &qd);
        let mut full = StateMat::identity();
        full.fixed_view_mut::<CORE, CORE>(0, 0).copy_from(&phi);
        let mut qf = StateMat::zeros();
        qf.fixed_view_mut::<CORE, CORE>(0, 0).copy_from(&qd);
        let dense = full * p0 * full.transpose() + qf;
        assert!((kf.p - dense).abs().max() < 1e-12 * dense.abs().max());
        assert!((kf.x - full * x0).abs().max() < 1e-12);
        assert!(kf.health().ok());
    }

    #[test]
    fn a_broken_covariance_is_counted_not_hidden() {
        let mut p = StateMat::identity();
        p[(4, 4)] = -1e-6;
        p[(2, 7)] = 0.5; // asymmetric
        let mut kf = Kalman::new(p, Active::all());
        assert!(kf.sigma(4).is_nan());
        kf.predict(&CoreMat::identity(), &CoreMat::zeros());
        let h = kf.health();
        assert_eq!((h.checks, h.negative_variance, h.asymmetric), (1, 1, 1));
        assert!(!h.ok());
        // Symmetrised by the check.
        assert_eq!(kf.p[(2, 7)], kf.p[(7, 2)]);
    }

    #[test]
    fn gate_rejects_an_outlier_and_keeps_the_state() {
        let mut kf = Kalman::new(StateMat::identity(), Active::all());
        let mut h = StateVec::zeros();
        h[1] = 1.0;
        let mut st = FusionStatus {
            time_last_fuse: 0.5,
            ..Default::default()
        };
        // S = 2, ν = 10: ν²/S = 50 > 9.
        kf.update(2.0, &ScalarMeasurement { z: 10.0, h, r: 1.0 }, 9.0, &mut st);
        assert!(st.rejected && !st.fused && st.rejected_count == 1);
        assert!((st.test_ratio - 50.0 / 9.0).abs() < 1e-12);
        assert_eq!(st.time_last_fuse, 0.5);
        assert_eq!(kf.x, StateVec::zeros());
        assert_eq!(kf.p, StateMat::identity());
        // A NaN observation is rejected, never fused.
        kf.update(
            3.0,
            &ScalarMeasurement {
                z: f64::NAN,
                h,
                r: 1.0,
            },
            9.0,
            &mut st,
        );
        assert!(st.rejected);
        assert_eq!(kf.x, StateVec::zeros());
    }

    /// S = hPhᵀ + r ≤ 0 is no variance: the gate rejects it (ν²/S < 0 would otherwise pass, and
    /// the gain K = Ph/S would be nonsense) and the filter stays as it was.
    #[test]
    fn gate_rejects_a_non_positive_innovation_variance() {
        let mut kf = Kalman::new(StateMat::identity(), Active::all());
        let mut h = StateVec::zeros();
        h[1] = 1.0;
        let mut st = FusionStatus::default();
        // S = 1 + r: zero, then negative; ν = 0.5, then 0 (0/0 would be NaN).
        for (z, r, s) in [(0.5, -1.0, 0.0), (0.5, -3.0, -2.0), (0.0, -1.0, 0.0)] {
            let m = ScalarMeasurement { z, h, r };
            assert!(kf.gate(1.0, &m, 9.0, &mut st).is_none());
            assert_eq!((st.innovation_variance, st.test_ratio), (s, f64::INFINITY));
            kf.update(1.0, &m, 9.0, &mut st);
            assert!(st.rejected && !st.fused);
            assert_eq!(st.test_ratio, f64::INFINITY);
            assert_eq!(kf.x, StateVec::zeros());
            assert_eq!(kf.p, StateMat::identity());
        }
        assert_eq!((st.fused_count, st.rejected_count), (0, 6));
    }
}
