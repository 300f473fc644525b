// The iteration matrices σI − J of the implicit integrators (radau5's real
// system σ = γ/h and complex system σ = (α − iβ)/h, the Rosenbrock methods'
// M = I/(γh) − J), factorized with what the problem declares exact
// eliminated first:
//
//  - kinematic pairs (OdeProblem::kinematic_pairs): y'_p = y_v exactly, so
//    row p of σI − J is σ e_p − e_v and σ Δp − Δv = r_p gives
//    Δp = (r_p + Δv)/σ. Substituted into the other rows, column p folds into
//    column v: E'_iv = E_iv − J_ip/σ, r'_i = r_i + J_ip r_p/σ;
//  - quadratures (OdeProblem::quadratures, the trailing components): no
//    right-hand side depends on them (their columns of J are zero), so
//    Δk = (r_k + Σ_j J_kj Δj)/σ once the rest is solved.
//
// What is left is factorized with partial pivoting (dense_lu.hpp). The Newton iterates are
// those of the full system (in exact arithmetic), at (m/n)³ of the
// factorization and (m/n)² of each solve's cost: for the paper's hand 22
// of 33 components (the six joint angles and the cube's position out, and the two
// energy integrals). Without pairs and quadratures, the matrix and the LU are
// the full σI − J's, entry for entry. The rows of J for the positions are
// not read (the identity y'_p = y_v stands for them); what the solves need
// of J (its position columns, its quadrature rows) is copied at factorize().
//
// Checked against a dense LU of σI − J in tests/integrators/shifted_lu_test.cpp.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "dense_lu.hpp"
#include "torsim/integrator.hpp"

namespace torsim::integrators {

/// Which components stay in the factorized system, from the problem's
/// declarations; validated (a malformed declaration is an error, not
/// silently ignored).
class Reduction {
 public:
  /// n components, the problem's pairs and its trailing quadratures.
  void setup(Eigen::Index n, std::span<const KinematicPair> pairs, int quadratures) {
    if (n == n_ && quadratures == nq_ && same(pairs)) return;  // no work (nor allocation) per advance
    const std::vector<KinematicPair> want(pairs.begin(), pairs.end());
    const Eigen::Index qb = n - quadratures;
    if (quadratures < 0 || qb < 0)
      throw std::invalid_argument("the problem declares " + std::to_string(quadratures) +
                                  " quadratures of " + std::to_string(n) + " components");
    std::vector<int> role(static_cast<std::size_t>(n), 0);  // 1 position, 2 velocity
    for (const KinematicPair& k : want) {
      auto bad = [&](const char* why) {
        return std::invalid_argument("kinematic pair (position " + std::to_string(k.position) +
                                     ", velocity " + std::to_string(k.velocity) + "): " + why);
      };
      if (k.position < 0 || k.position >= qb || k.velocity < 0 || k.velocity >= qb)
        throw bad("not a component outside the quadratures");
      if (k.position == k.velocity) throw bad("a component paired with itself");
      int& rp = role[static_cast<std::size_t>(k.position)];
      int& rv = role[static_cast<std::size_t>(k.velocity)];
      if (rp == 1) throw bad("the position is already in another pair");
      if (rp == 2) throw bad("the position is another pair's velocity");
      if (rv == 1) throw bad("the velocity is another pair's position");
      rp = 1;
      rv = 2;
    }
    n_ = n;
    nq_ = quadratures;
    pairs_ = want;
    keep_.clear();
    where_.assign(static_cast<std::size_t>(n), -1);
    for (Eigen::Index i = 0; i < qb; ++i)
      if (role[static_cast<std::size_t>(i)] != 1) {
        where_[static_cast<std::size_t>(i)] = static_cast<int>(keep_.size());
        keep_.push_back(static_cast<int>(i));
      }
  }
  Eigen::Index size() const { return n_; }
  Eigen::Index reduced() const { return static_cast<Eigen::Index>(keep_.size()); }
  Eigen::Index quadrature_begin() const { return n_ - nq_; }
  const std::vector<int>& keep() const { return keep_; }          ///< reduced → full index
  int where(int full) const { return where_[static_cast<std::size_t>(full)]; }  ///< or −1
  const std::vector<KinematicPair>& pairs() const { return pairs_; }

 private:
  bool same(std::span<const KinematicPair> w) const {
    if (w.size() != pairs_.size()) return false;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (w[i].position != pairs_[i].position || w[i].velocity != pairs_[i].velocity) return false;
    return true;
  }
  Eigen::Index n_ = -1;
  int nq_ = 0;
  std::vector<KinematicPair> pairs_;
  std::vector<int> keep_, where_;
};

/// LU of σI − J over a Reduction; Scalar is double or std::complex<double>.
template <class Scalar>
class ShiftedLU {
  static constexpr bool kComplex = !std::is_same_v<Scalar, double>;

 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// Factorizes σI − J (J: n × n, its quadrature columns zero).
  void factorize(const Reduction& red, const Eigen::MatrixXd& J, Scalar sigma) {
    factorize_stages(red, J, sigma);
  }
  /// b ← (σI − J)⁻¹ b, b of the full size n.
  void solve(Vector& b) const { solve_stages(b); }
 private:
  void factorize_stages(const Reduction& red, const Eigen::MatrixXd& J,
                                               Scalar sigma) {
    red_ = &red;
    sigma_ = sigma;
    inv_sigma_ = Scalar(1) / sigma;  // one (complex) division, then products
    const std::vector<int>& keep = red.keep();
    const Eigen::Index m = red.reduced();
    if (lu_.size() != m) lu_.resize(m);
    for (Eigen::Index c = 0; c < m; ++c)
      for (Eigen::Index r = 0; r < m; ++r) {
        lu_.re(r, c) = -J(keep[r], keep[c]);
        if constexpr (kComplex) lu_.im(r, c) = 0;
      }
    for (Eigen::Index r = 0; r < m; ++r) {
      lu_.re(r, r) += real(sigma);
      if constexpr (kComplex) lu_.im(r, r) += sigma.imag();
    }
    // J's position columns over the kept rows, contiguous for the solves.
    const std::vector<KinematicPair>& pairs = red.pairs();
    Jp_.resize(m, static_cast<Eigen::Index>(pairs.size()));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int v = red.where(pairs[k].velocity);
      for (Eigen::Index r = 0; r < m; ++r) {
        const double j = J(keep[r], pairs[k].position);
        Jp_(r, static_cast<Eigen::Index>(k)) = j;
        lu_.re(r, v) -= j * real(inv_sigma_);
        if constexpr (kComplex) lu_.im(r, v) -= j * inv_sigma_.imag();
      }
    }
    // The quadratures' rows of J, contiguous for the solves.
    const Eigen::Index n = red.size(), qb = red.quadrature_begin();
    Jq_.resize(qb, n - qb);
    for (Eigen::Index q = qb; q < n; ++q)
      for (Eigen::Index j = 0; j < qb; ++j) Jq_(j, q - qb) = J(q, j);
    lu_.compute();
    xr_.resize(m);
    xi_.resize(kComplex ? m : 0);
  }

  void solve_stages(Vector& b) const {
    const Reduction& red = *red_;
    const std::vector<int>& keep = red.keep();
    const Eigen::Index m = red.reduced(), n = red.size(), qb = red.quadrature_begin();
    for (Eigen::Index r = 0; r < m; ++r) set(r, b(keep[r]));
    const std::vector<KinematicPair>& pairs = red.pairs();
    // Two pairs per pass (x_r ← (x_r + J_rp r_p/σ) + J_rp' r_p'/σ: the
    // order of one at a time, half the passes over x).
    double* __restrict xr = xr_.data();
    double* __restrict xi = kComplex ? xi_.data() : nullptr;
    std::size_t k = 0;
    for (; k + 1 < pairs.size(); k += 2) {
      const Scalar r0 = mul(b(pairs[k].position), inv_sigma_);
      const Scalar r1 = mul(b(pairs[k + 1].position), inv_sigma_);
      const double* __restrict j0 = &Jp_(0, static_cast<Eigen::Index>(k));
      const double* __restrict j1 = &Jp_(0, static_cast<Eigen::Index>(k + 1));
      const double a0 = real(r0), a1 = real(r1);
      for (Eigen::Index r = 0; r < m; ++r) xr[r] = (xr[r] + j0[r] * a0) + j1[r] * a1;
      if constexpr (kComplex) {
        const double b0 = r0.imag(), b1 = r1.imag();
        for (Eigen::Index r = 0; r < m; ++r) xi[r] = (xi[r] + j0[r] * b0) + j1[r] * b1;
      }
    }
    if (k < pairs.size()) {
      const Scalar rp = mul(b(pairs[k].position), inv_sigma_);
      const double* __restrict jp = &Jp_(0, static_cast<Eigen::Index>(k));
      const double rr = real(rp);
      for (Eigen::Index r = 0; r < m; ++r) xr[r] += jp[r] * rr;
      if constexpr (kComplex) {
        const double ri = rp.imag();
        for (Eigen::Index r = 0; r < m; ++r) xi[r] += jp[r] * ri;
      }
    }
    lu_.solve(xr_.data(), kComplex ? xi_.data() : nullptr);
    for (Eigen::Index r = 0; r < m; ++r) b(keep[r]) = get(r);
    for (const KinematicPair& k : red.pairs())
      b(k.position) = mul(b(k.position) + get(red.where(k.velocity)), inv_sigma_);
    for (Eigen::Index q = qb; q < n; ++q) {
      const double* __restrict jq = &Jq_(0, q - qb);  // row q of J, contiguous
      Scalar s = b(q);
      for (Eigen::Index j = 0; j < qb; ++j) s += jq[j] * b(j);
      b(q) = mul(s, inv_sigma_);
    }
  }

  /// a b, for complex numbers written out (GCC's complex multiply calls
  /// libgcc's __muldc3, which checks for infinities).
  static Scalar mul(Scalar a, Scalar b) {
    if constexpr (kComplex)
      return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
    else
      return a * b;
  }
  static double real(Scalar s) {
    if constexpr (kComplex)
      return s.real();
    else
      return s;
  }
  Scalar get(Eigen::Index r) const {
    if constexpr (kComplex)
      return {xr_(r), xi_(r)};
    else
      return xr_(r);
  }
  void set(Eigen::Index r, Scalar v) const {
    xr_(r) = real(v);
    if constexpr (kComplex) xi_(r) = v.imag();
  }
  const Reduction* red_ = nullptr;
  Scalar sigma_{}, inv_sigma_{};
  DenseLU<kComplex> lu_;
  Eigen::MatrixXd Jp_;  ///< J(keep[r], pair k's position)
  Eigen::MatrixXd Jq_;  ///< J(quadrature q, j) at (j, q − first quadrature)
  mutable Eigen::VectorXd xr_, xi_;  ///< the reduced right-hand side, real and imaginary parts
};

}  // namespace torsim::integrators
