// The implicit integrators' linear algebra: the dense LU (dense_lu.hpp)
// against Eigen's; the Newton matrices σI − J with kinematic pairs and
// quadratures eliminated (shifted_lu.hpp): the same solution as the full
// system's dense LU, for a real and a complex shift; nothing changed when nothing is
// eliminated; malformed declarations refused; and radau5 and rodas on a
// second-order problem with a quadrature as accurate as without declaring it.
#include "shifted_lu.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>

#include "support/support.hpp"
#include "torsim/kinematics.hpp"
#include "torsim/params.hpp"
#include "torsim/registry.hpp"

namespace torsim::integrators {
namespace {

/// The hand's shape in small: n = 12, positions 0..3 with velocities 4..7,
/// states 8, 9 and quadratures 10, 11. Row p of J is e_v exactly (y'_p = y_v)
/// and the quadratures' columns are zero, as the problem declares.
struct Shape {
  static constexpr int n = 12, nq = 2;
  std::array<KinematicPair, 4> pairs{{{0, 4}, {1, 5}, {2, 6}, {3, 7}}};
  Eigen::MatrixXd J;
  explicit Shape(unsigned seed) {
    std::srand(seed);
    J = 50 * Eigen::MatrixXd::Random(n, n);
    J.rightCols(nq).setZero();
    for (const KinematicPair& k : pairs) {
      J.row(k.position).setZero();
      J(k.position, k.velocity) = 1;
    }
  }
};

template <class Scalar>
double relative_difference(const Eigen::MatrixXd& J, Scalar sigma, const Reduction& red) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  ShiftedLU<Scalar> lu;
  lu.factorize(red, J, sigma);
  const Vector b = Vector::Random(J.rows());
  Vector x = b;
  lu.solve(x);
  Matrix E = -J.cast<Scalar>();
  E.diagonal().array() += sigma;
  const Vector ref = E.partialPivLu().solve(b);
  return (x - ref).norm() / ref.norm();
}

TEST(ShiftedLU, EliminatingPairsAndQuadraturesSolvesTheFullSystem) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Shape s(seed);
    Reduction red;
    red.setup(Shape::n, s.pairs, Shape::nq);
    ASSERT_EQ(red.reduced(), 6);  // 12 − 4 positions − 2 quadratures
    for (double sigma : {3.6e3, 40.0, 0.5}) {
      EXPECT_LT(relative_difference<double>(s.J, sigma, red), 1e-12) << "σ = " << sigma;
      const std::complex<double> mu(2.68 * sigma, -3.05 * sigma);
      EXPECT_LT(relative_difference(s.J, mu, red), 1e-12) << "σ = " << mu;
    }
  }
}

TEST(DenseLU, SolvesLikeEigensPartialPivotingLU) {
  // The shape of radau5's systems: σ − J with a random J, n = 33, and a
  // matrix whose first column needs a row swap; real and complex.
  std::srand(3);
  for (const std::complex<double> shift : {std::complex<double>(2.7e3, -3.05e3), {0, 0}}) {
    Eigen::MatrixXcd A = Eigen::MatrixXd::Random(33, 33).cast<std::complex<double>>();
    A.diagonal().array() += shift;
    A(0, 0) = 0;
    const Eigen::VectorXcd b = Eigen::VectorXcd::Random(33);
    DenseLU<true> lu;
    lu.resize(33);
    for (int j = 0; j < 33; ++j)
      for (int i = 0; i < 33; ++i) {
        lu.re(i, j) = A(i, j).real();
        lu.im(i, j) = A(i, j).imag();
      }
    lu.compute();
    Eigen::VectorXd xr = b.real(), xi = b.imag();
    lu.solve(xr.data(), xi.data());
    const Eigen::VectorXcd x = xr.cast<std::complex<double>>() + std::complex<double>(0, 1) * xi;
    const Eigen::VectorXcd ref = A.partialPivLu().solve(b);
    EXPECT_LT((A * x - b).norm() / b.norm(), 1e-12);
    EXPECT_LT((x - ref).norm() / ref.norm(), 1e-10);

    const Eigen::MatrixXd Ar = A.real();
    DenseLU<false> real;
    real.resize(33);
    for (int j = 0; j < 33; ++j)
      for (int i = 0; i < 33; ++i) real.re(i, j) = Ar(i, j);
    real.compute();
    Eigen::VectorXd y = b.real();
    real.solve(y.data(), nullptr);
    const Eigen::VectorXd yref = Ar.partialPivLu().solve(Eigen::VectorXd(b.real()));
    EXPECT_LT((Ar * y - b.real()).norm() / b.real().norm(), 1e-12);
    EXPECT_LT((y - yref).norm() / yref.norm(), 1e-10);
  }
}

TEST(ShiftedLU, WithNothingToEliminateItIsTheFullLUEntryForEntry) {
  const Shape s(4);
  Reduction red;
  red.setup(Shape::n, {}, 0);
  ASSERT_EQ(red.reduced(), Shape::n);
  const double sigma = 1234.5;
  ShiftedLU<double> lu;
  lu.factorize(red, s.J, sigma);
  DenseLU<false> full;
  full.resize(Shape::n);
  for (int j = 0; j < Shape::n; ++j)
    for (int i = 0; i < Shape::n; ++i) full.re(i, j) = -s.J(i, j) + (i == j ? sigma : 0.0);
  full.compute();
  const Eigen::VectorXd b = Eigen::VectorXd::Random(Shape::n);
  Eigen::VectorXd x = b, ref = b;
  lu.solve(x);
  full.solve(ref.data(), nullptr);
  for (int i = 0; i < Shape::n; ++i) EXPECT_EQ(x(i), ref(i)) << i;  // bit for bit
}

TEST(ShiftedLU, RefusesMalformedDeclarationsNamingThePair) {
  Reduction red;
  auto message = [&](std::vector<KinematicPair> pairs, int nq) -> std::string {
    try {
      red.setup(6, pairs, nq);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_NE(message({{0, 0}}, 0).find("paired with itself"), std::string::npos);
  EXPECT_NE(message({{0, 5}}, 1).find("(position 0, velocity 5): not a component outside the quadratures"),
            std::string::npos);
  EXPECT_NE(message({{0, 1}, {0, 2}}, 0).find("already in another pair"), std::string::npos);
  EXPECT_NE(message({{0, 1}, {1, 2}}, 0).find("another pair's velocity"), std::string::npos);
  EXPECT_NE(message({{1, 2}, {0, 1}}, 0).find("another pair's position"), std::string::npos);
  EXPECT_NE(message({}, 7).find("7 quadratures of 6"), std::string::npos);
}

/// A damped pendulum with its dissipated energy: θ' = ω, ω' = −sin θ − c ω,
/// D' = c ω² (a quadrature); `declare` says so to the integrator.
class Pendulum final : public OdeProblem {
 public:
  explicit Pendulum(bool declare) : declare_(declare) {}
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy(0) = y(1);
    dy(1) = -std::sin(y(0)) - kC * y(1);
    dy(2) = kC * y(1) * y(1);
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }
  bool time_dependent() const override { return false; }
  int quadratures() const override { return declare_ ? 1 : 0; }
  std::span<const KinematicPair> kinematic_pairs() const override {
    return declare_ ? std::span<const KinematicPair>(kPair) : std::span<const KinematicPair>();
  }
  static constexpr double kC = 0.3;

 private:
  static constexpr std::array<KinematicPair, 1> kPair{{{0, 1}}};
  bool declare_;
};

Eigen::VectorXd pendulum_at(const std::string& integrator, double rtol, bool declare, long* steps) {
  const Registry& reg = test::registry();
  ParamSet p = default_params(reg.find(PluginKind::Integrator, integrator).params);
  p.set("rtol", rtol);
  p.set("atol", rtol);
  auto integ = reg.create_as<Integrator>(PluginKind::Integrator, integrator, p);
  Pendulum prob(declare);
  Eigen::VectorXd y(3);
  y << 2.5, 0, 0;  // a wide swing: sin θ far from θ
  double t = 0;
  EXPECT_EQ(integ->advance(prob, t, y, 20.0), Integrator::Outcome::Reached);
  if (steps) *steps = integ->stats().steps;
  return y;
}

TEST(ShiftedLU, ImplicitMethodsAreAsAccurateWithThePendulumsPairAndQuadratureEliminated) {
  const Eigen::VectorXd ref = pendulum_at("dopri5", 1e-12, false, nullptr);
  // Energy balance of the reference: E(0) = E(20) + D(20).
  const double e0 = 1 - std::cos(2.5);
  const double e20 = 0.5 * ref(1) * ref(1) + 1 - std::cos(ref(0));
  ASSERT_NEAR(e20 + ref(2), e0, 1e-9);
  for (const char* name : {"radau5", "rodas"}) {
    for (double rtol : {1e-5, 1e-8}) {
      long s_full = 0, s_red = 0;
      const double full = (pendulum_at(name, rtol, false, &s_full) - ref).lpNorm<Eigen::Infinity>();
      const double red = (pendulum_at(name, rtol, true, &s_red) - ref).lpNorm<Eigen::Infinity>();
      EXPECT_LT(red, 10 * rtol) << name << " rtol " << rtol;
      // The same Newton iterates up to rounding: the same accuracy and steps.
      EXPECT_LT(red, 2 * full + 1e-13) << name << " rtol " << rtol << ": " << red << " vs " << full;
      EXPECT_LE(std::abs(s_red - s_full), s_full / 20 + 1) << name << " rtol " << rtol;
    }
  }
}

}  // namespace
}  // namespace torsim::integrators
