// Integrator `radau5`: the three-stage Radau IIA collocation method, order 5,
// L-stable and stiffly accurate, with simplified Newton iterations that keep
// one Jacobian over many steps (Hairer & Wanner, Solving ODEs II, §IV.8, the
// method of their code RADAU5). For the stiff regimes: large k_ω, stiff
// normal laws, regularized friction.
//
// Stages. Z_i = h Σ_j a_ij f(t + c_j h, y + Z_j), c = ((4 − √6)/10, (4 + √6)/10, 1),
// y₁ = y + Z_3 (Eq. (8.2b) of §IV.8). With A⁻¹ = T Λ T⁻¹, Λ = diag(γ, [[α, β],
// [−β, α]]) (γ ≈ 3.6378, α ± iβ ≈ 2.6811 ± 3.0504i the eigenvalues of A⁻¹, T and Λ
// computed from A at start), the Newton correction in W = (T⁻¹ ⊗ I) Z splits
// into one real and one complex n × n system (Eqs. (8.16)–(8.19)), μ = α − iβ:
//   (γ/h − J) ΔW₁ = (T⁻¹F)₁ − (γ/h) W₁,
//   (μ/h − J)(ΔW₂ + iΔW₃) = (T⁻¹F)₂ + i(T⁻¹F)₃ − (μ/h)(W₂ + iW₃).
// The iteration starts from the previous step's collocation polynomial and
// stops when its contraction θ predicts ‖ΔW‖ below κ = min(0.03, √rtol').
//
// Linear algebra. Both systems are factorized with the problem's kinematic
// pairs (y'_p = y_v) and quadratures eliminated first (shifted_lu.hpp: for
// the hand 22 of 33 components), by a dense LU that keeps complex parts apart
// so that its loops run two lanes at a time (dense_lu.hpp).
//
// Jacobian reuse. J (forward differences, n evaluations) is kept after an
// accepted step whose Newton contraction θ ≤ `jacobian_theta` (default 0.1;
// RADAU5's 0.001 recomputed it 531 times on the paper run instead of 58); it is
// recomputed after a rejection with an older one. The step, and with it the
// factorizations, is kept while the controller proposes between
// `keep_step_min` and `keep_step_max` times it (default [1, 3]; RADAU5's
// [1, 1.2] refactorized 589 times instead of 171, and the extra steps cost
// less than the factorizations). Neither changes the solution the Newton
// iteration converges to (the collocation solution), only how fast it gets
// there and the (γ/h − J)⁻¹ filter of the error estimate.
//
// Error. err = (γ/h − J)⁻¹ (f(t, y) + (e₁Z₁ + e₂Z₂ + e₃Z₃)/h) with
// e = (−(13 + 7√6)/3, (−13 + 7√6)/3, −1/3) (Eq. (8.20)), in the RMS norm
// scaled by atol' + rtol' |y|, and filtered once more on a first or rejected
// step. rtol, atol are the user's tolerances, applied as in RADAU5:
// rtol' = 0.1 rtol^(2/3), atol' = rtol' atol / rtol (so rtol bounds the
// global error rather than the local one). h ← h / clamp(err^¼ / fac, 1/8, 5),
// fac = 0.9 (2 k_max + 1) / (k + 2 k_max), k the Newton iterations taken.
//
// Switches (a piecewise-smooth problem, OdeProblem::switches()): every law
// is held on the branch the step starts on (so the stages, the Jacobian and
// the error estimate see a smooth f), and an accepted step across which a
// switching function changed sign is cut at its earliest root, located on
// the collocation polynomial by the Illinois method to 1e-9 h; the state
// there is the dense output's, the law that switched takes its other
// branch and the Jacobian is formed again. Without switches nothing of this
// runs (the paper's rolling contact).
//
// Dense output: the collocation polynomial through (0, y), (c_i, y + Z_i),
// accurate to O(h⁴) between steps (the steps themselves to O(h⁶)).
// Parameters: rtol [1], atol [state units], dt_initial, dt_max (default 0.5),
// dt_min [s], jacobian_theta [1], newton_iterations [1], keep_step_min,
// keep_step_max [1].
#pragma once

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <vector>

#include "../shifted_lu.hpp"
#include "torsim/integrator.hpp"
#include "torsim/params.hpp"

namespace torsim::integrators {

/// The Radau IIA (s = 3) constants: c, A, and the real Schur-like split of A⁻¹.
struct RadauTableau {
  Eigen::Vector3d c;
  Eigen::Matrix3d A, T, Tinv;
  double gamma;             ///< the real eigenvalue of A⁻¹
  std::complex<double> mu;  ///< the complex eigenvalue α − iβ of A⁻¹ that W₂ + iW₃ carries
  Eigen::Vector3d e;        ///< error-estimate weights of Eq. (8.20)
  static const RadauTableau& get();
};

/// The collocation polynomial's values from the stage values Z and the
/// Lagrange weights l (Radau5::lagrange): out_i = ((0 + l₀Z₀ᵢ) + l₁Z₁ᵢ) + l₂Z₂ᵢ,
/// plus y_i where y is given (the dense output y_old + poly), each entry
/// rounded in that order. out may not alias Z or y.
void collocate(const std::array<Eigen::VectorXd, 3>& Z, const std::array<double, 3>& l,
               const Eigen::VectorXd* y, Eigen::VectorXd& out);

class Radau5 final : public Integrator {
 public:
  explicit Radau5(const ParamSet& p);
  static std::vector<ParamSpec> params();

 private:
  Outcome do_advance(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end) override {
    return run(p, t, y, t_end, nullptr);
  }
  Outcome do_advance_dense(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end,
                           OutputGrid& out) override {
    return run(p, t, y, t_end, &out);
  }
  /// A discontinuity: forget f, J, the polynomial and the Newton history.
  void do_restart() override {
    f_valid_ = jac_valid_ = have_poly_ = false;
    faccon_ = 1;
  }

  Outcome run(OdeProblem& p, double& t, Eigen::VectorXd& y, double t_end, OutputGrid* out);
  void resize(const OdeProblem& p, Eigen::Index n);
  void jacobian(OdeProblem& p, double t, const Eigen::VectorXd& y);
  void factorize(double h);
  /// Newton iterations for the stages of a step of size h; false if they diverge
  /// or are too slow (then h_retry is the step to retry with).
  bool newton(OdeProblem& p, double t, const Eigen::VectorXd& y, double h, double& h_retry);
  double rms(const Eigen::VectorXd& v) const;
  /// The Lagrange basis polynomials L_i of the collocation nodes at s (units of h).
  std::array<double, 3> lagrange(double s) const;
  /// Σ_i L_i(s) Z_i: the collocation polynomial minus y at s = (τ − t)/h.
  void poly(const std::array<Eigen::VectorXd, 3>& Z, double s, Eigen::VectorXd& out) const;
  /// The dense output at t + s h: yold_ + poly(Z_, s).
  void interpolate(double s, Eigen::VectorXd& out) const;
  /// Holds every law on the branch its switching function gives at (t, y).
  void hold_branches(OdeProblem& p, double t, const Eigen::VectorXd& y);
  /// True where g is beyond law k's held branch (never for a law not held).
  bool crossed(int k, double g) const {
    const signed char b = branch_[static_cast<std::size_t>(k)];
    return b > 0 ? g < 0 : b < 0 && g > 0;
  }
  /// The earliest root in (0, 1] of the switching functions crossed at the
  /// end of the step of size h from t (yold_, Z_ its polynomial): the s just
  /// beyond it, with g there in g1_.
  double locate_switch(OdeProblem& p, double t, double h);

  const RadauTableau& tab_;
  double rtol_, atol_, dt_max_, dt_min_, dt_, jac_theta_;
  int nit_;
  double keep_lo_, keep_hi_;
  double fnewt_;
  Eigen::Index n_ = -1;
  Eigen::MatrixXd J_;
  Reduction reduction_;          ///< the problem's kinematic pairs and quadratures, eliminated
  ShiftedLU<double> lu1_;        ///< γ/h − J
  ShiftedLU<std::complex<double>> lu2_;  ///< μ/h − J
  std::array<Eigen::VectorXd, 3> Z_, W_, F_, Zold_;
  Eigen::VectorXd f0_, fx_, tmp_, scal_, cont_, ynew_, yold_, fy_;
  Eigen::VectorXcd c2_;
  bool f_valid_ = false, jac_valid_ = false, have_poly_ = false, first_ = true;
  bool fresh_jac_ = false;
  double t_f_ = 0, lu_h_ = 0, h_old_ = 0, theta_ = 0, faccon_ = 1;
  int newt_ = 0;
  // Switches: their count, the held branches and g at the step's two ends.
  int nsw_ = 0;
  std::vector<signed char> branch_;
  Eigen::VectorXd g0_, g1_, gs_, gt_;  ///< g at the step's start, end, root bracket's low end, a trial
  int short_events_ = 0;
  double h_event_ = 0;       ///< the first step accepted after the last switch
  bool after_event_ = false;  ///< after a switch: the step it cut, to grow back to freely  ///< events in a row that advanced by almost nothing
};

}  // namespace torsim::integrators
