#include "torsim/hand_system.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "torsim/detail/avx_clones.hpp"
#include "torsim/error.hpp"

namespace torsim {
namespace {

/// M⁻¹ in block form: finger joint blocks, object translation, object rotation.
struct InverseMass {
  std::array<Mat3, 2> finger;
  double inv_mass = 0;
  Mat3 rot;

  template <int N>
  [[gnu::always_inline]] inline Eigen::Matrix<double, 12, N> apply(const Eigen::Matrix<double, 12, N>& b) const {
    Eigen::Matrix<double, 12, N> r;
    r.template middleRows<3>(0).noalias() = finger[0] * b.template middleRows<3>(0);
    r.template middleRows<3>(3).noalias() = finger[1] * b.template middleRows<3>(3);
    r.template middleRows<3>(6) = inv_mass * b.template middleRows<3>(6);
    r.template middleRows<3>(9).noalias() = rot * b.template middleRows<3>(9);
    return r;
  }
};

/// Solves S x = b for a symmetric positive definite 4×4 S (Cholesky, unrolled).
[[gnu::always_inline]] inline Eigen::Vector4d solve_spd4(const Eigen::Matrix4d& S,
                                                         const Eigen::Vector4d& b) {
  double L[4][4] = {};
  for (int j = 0; j < 4; ++j) {
    double d = S(j, j);
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    L[j][j] = std::sqrt(d);
    const double inv = 1.0 / L[j][j];
    for (int i = j + 1; i < 4; ++i) {
      double v = S(i, j);
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v * inv;
    }
  }
  double y[4];
  for (int i = 0; i < 4; ++i) {
    double v = b(i);
    for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
    y[i] = v / L[i][i];
  }
  Eigen::Vector4d x;
  for (int i = 3; i >= 0; --i) {
    double v = y[i];
    for (int k = i + 1; k < 4; ++k) v -= L[k][i] * x(k);
    x(i) = v / L[i][i];
  }
  return x;
}

[[gnu::always_inline]] inline void invert_finger_inertia(const Mat3& H, Mat3& inv) {
  // H = blockdiag(planar 2×2, H33).
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
  inv.setZero();
  inv(0, 0) = H(1, 1) / det;
  inv(0, 1) = -H(0, 1) / det;
  inv(1, 0) = -H(1, 0) / det;
  inv(1, 1) = H(0, 0) / det;
  inv(2, 2) = 1.0 / H(2, 2);
}

/// Rows 2i and 2i + 1 of A (contact i) share their zero columns and sit next
/// to each other in A's column-major storage, so their sums are formed side by
/// side in the two lanes of a Pair: two doubles in one SSE2 register (a GCC
/// vector extension, also clang's), +, − and × lane by lane with the scalar
/// operations' IEEE rounding, each lane term by term as the scalar sum.
using Pair = double __attribute__((vector_size(16)));
[[gnu::always_inline]] inline Pair load_pair(const double* p) {
  Pair r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}

/// Rows 2F, 2F + 1 of A times a 12-vector c (c(k) its entry k): finger F's
/// columns, then the object's (Full), or the object's only.
template <int F, bool Full, class C>
[[gnu::always_inline]] inline Pair rows_dot(const Eigen::Matrix<double, 4, 12>& A, C c) {
  const double* a = A.data() + 2 * F;  // A(2F, k) at a[4k], A(2F + 1, k) at a[4k + 1]
  constexpr int j = 3 * F;
  Pair sum;
  if constexpr (Full) {
    sum = load_pair(a + 4 * j) * c(j) + load_pair(a + 4 * (j + 1)) * c(j + 1) +
          load_pair(a + 4 * (j + 2)) * c(j + 2);
    for (int k = 6; k < 12; ++k) sum += load_pair(a + 4 * k) * c(k);
  } else {
    sum = load_pair(a + 24) * c(6);
    for (int k = 7; k < 12; ++k) sum += load_pair(a + 4 * k) * c(k);
  }
  return sum;
}

/// Columns 2F, 2F + 1 of M⁻¹Aᵀ, row k in m[k] (zero in the other finger's rows).
template <int F>
[[gnu::always_inline]] inline void mi_at_columns(const InverseMass& Minv,
                                                 const Eigen::Matrix<double, 4, 12>& A,
                                                 Pair (&m)[12]) {
  const double* a = A.data() + 2 * F;
  constexpr int j = 3 * F, o = 3 * (1 - F);
  const Mat3& M = Minv.finger[F];
  const Pair a0 = load_pair(a + 4 * j), a1 = load_pair(a + 4 * (j + 1)), a2 = load_pair(a + 4 * (j + 2));
  for (int k = 0; k < 3; ++k) {
    m[j + k] = M(k, 0) * a0 + M(k, 1) * a1 + M(k, 2) * a2;
    m[o + k] = Pair{0, 0};
  }
  for (int k = 6; k < 9; ++k) m[k] = Minv.inv_mass * load_pair(a + 4 * k);
  const Pair a9 = load_pair(a + 36), a10 = load_pair(a + 40), a11 = load_pair(a + 44);
  for (int k = 0; k < 3; ++k) m[9 + k] = Minv.rot(k, 0) * a9 + Minv.rot(k, 1) * a10 + Minv.rot(k, 2) * a11;
}

/// The rolling constraint solve (MODEL.md §4): λ = (A M⁻¹ Aᵀ)⁻¹ (A M⁻¹ Q + Ȧv + γ A v),
/// v̇ = M⁻¹ (Q − Aᵀ λ).
///
/// A's rows 2i, 2i + 1 (contact i) are zero in the other finger's three joint
/// columns, and M⁻¹ is block diagonal, so M⁻¹Aᵀ is zero in finger i's rows
/// for the other contact's columns. Each product below is the sum Eigen's
/// fixed-size products form (term by term in increasing column index; a
/// product with such a zero adds ±0 to a partial sum, which leaves it
/// unchanged), with those terms left out: the same values, about a third
/// fewer operations.
[[gnu::always_inline]] inline void solve_constraints(const InverseMass& Minv,
                                                     const Eigen::Matrix<double, 4, 12>& A,
                                                     const Eigen::Vector4d& bias, const Vec12& Q,
                                                     const Vec12& v, double gamma, Vec12& vdot,
                                                     Eigen::Vector4d& lambda, Eigen::Vector4d& Av) {
  Pair m01[12], m23[12];  // M⁻¹Aᵀ: row k, columns (0, 1) and (2, 3)
  mi_at_columns<0>(Minv, A, m01);
  mi_at_columns<1>(Minv, A, m23);
  const Vec12 MiQ = Minv.apply<1>(Q);
  // S = A M⁻¹ Aᵀ: within a contact finger and object terms, across the two
  // contacts the object's only. Column c of M⁻¹Aᵀ is lane c % 2 of its pair.
  Eigen::Matrix4d S;
  double* sp = S.data();  // column c at sp + 4c
  for (int c = 0; c < 4; ++c) {
    const Pair(&m)[12] = c < 2 ? m01 : m23;
    const int lane = c % 2;
    auto col = [&m, lane](int k) { return m[k][lane]; };
    const Pair top = c < 2 ? rows_dot<0, true>(A, col) : rows_dot<0, false>(A, col);
    const Pair bottom = c < 2 ? rows_dot<1, false>(A, col) : rows_dot<1, true>(A, col);
    __builtin_memcpy(sp + 4 * c, &top, sizeof top);
    __builtin_memcpy(sp + 4 * c + 2, &bottom, sizeof bottom);
  }
  auto of = [](const Vec12& x) { return [&x](int k) { return x(k); }; };
  const Pair q01 = rows_dot<0, true>(A, of(MiQ)), q23 = rows_dot<1, true>(A, of(MiQ));
  const Pair v01 = rows_dot<0, true>(A, of(v)), v23 = rows_dot<1, true>(A, of(v));
  const Eigen::Vector4d AMiQ(q01[0], q01[1], q23[0], q23[1]);
  Av = Eigen::Vector4d(v01[0], v01[1], v23[0], v23[1]);
  lambda = solve_spd4(S, AMiQ + bias + gamma * Av);
  // v̇ = M⁻¹Q − (M⁻¹Aᵀ) λ: finger f's joints see its own contact's λ only.
  const double l0 = lambda(0), l1 = lambda(1), l2 = lambda(2), l3 = lambda(3);
  for (int k = 0; k < 3; ++k) vdot(k) = MiQ(k) - (m01[k][0] * l0 + m01[k][1] * l1);
  for (int k = 3; k < 6; ++k) vdot(k) = MiQ(k) - (m23[k][0] * l2 + m23[k][1] * l3);
  for (int k = 6; k < 12; ++k)
    vdot(k) = MiQ(k) - (m01[k][0] * l0 + m01[k][1] * l1 + m23[k][0] * l2 + m23[k][1] * l3);
}

/// solve_constraints in a function of its own (so that the caller's inlining
/// budget is not spent there), in the AVX clone where the CPU has it.
[[gnu::noinline]] TORSIM_AVX_CLONES void constrained_acceleration(
    const InverseMass& Minv, const Eigen::Matrix<double, 4, 12>& A, const Eigen::Vector4d& bias,
    const Vec12& Q, const Vec12& v, double gamma, Vec12& vdot, Eigen::Vector4d& lambda,
    Eigen::Vector4d& Av) {
  solve_constraints(Minv, A, bias, Q, v, gamma, vdot, lambda, Av);
}
}  // namespace

FrictionDemand friction_demand(const Sample& s, int i, const HandParams& p) {
  FrictionDemand d;
  const double f = s.normal_force[i];
  const double a = ContactState::contact_radius(p.tip_radius, s.penetration[i]);
  const double Ft = s.tangential_force[i].norm(), M = std::abs(s.spin_moment[i]);
  const double inf = std::numeric_limits<double>::infinity();
  const double rt = f > 0 ? Ft / f : (Ft > 0 ? inf : 0.0);
  const double rm = f > 0 && a > 0 ? M / (f * a) : (M > 0 ? inf : 0.0);
  const double c = p.friction_c, mu = p.friction_mu;
  d.patch_radius = a;
  d.tangential_ratio = rt;
  d.torsional_ratio = rm;
  d.mu_needed = std::sqrt(rt * rt + (rm / c) * (rm / c));
  d.utilization = (rt / mu) * (rt / mu) + (rm / (c * mu)) * (rm / (c * mu));
  return d;
}

namespace {
/// names_[stage] while a model runs. Initial-exec TLS: one %fs-relative store
/// per enter() instead of a __tls_get_addr call (8 bytes of the static TLS
/// surplus glibc keeps for libraries loaded later, as the Python module is).
[[gnu::tls_model("initial-exec")]] thread_local const char* t_running = nullptr;
}  // namespace

const char* running_plugin() { return t_running; }

inline void HandSystem::enter(int& stage, int next) const {
  stage = next;
  t_running = next >= 0 ? names_[static_cast<std::size_t>(next)].c_str() : nullptr;
}

double virtual_attitude(const Vec3& tip1, const Vec3& tip2) {
  return std::atan2(tip2.y() - tip1.y(), tip2.x() - tip1.x());  // Eq. (14)
}

HandSystem::HandSystem(const HandParams& p, std::shared_ptr<const NormalModel> normal,
                       std::shared_ptr<const TorsionModel> torsion,
                       std::shared_ptr<const TangentialModel> tangential,
                       std::shared_ptr<const Controller> controller)
    : p_(p),
      inertia_(FingerInertia::from(p)),
      ibar_(p.object_inertia()),
      inv_ibar_(1.0 / ibar_),
      inv_mass_(1.0 / p.object_mass),
      normal_(std::move(normal)),
      torsion_(std::move(torsion)),
      tangential_(std::move(tangential)),
      controller_(std::move(controller)) {
  rolling_ = tangential_->constraint();
  layout_.normal_size = normal_->state_size();
  layout_.torsion_size = torsion_->state_size();
  layout_.tangential_size = rolling_ ? 0 : tangential_->state_size();
  int at = StateLayout::base;
  for (int i = 0; i < kFingers; ++i) {
    layout_.normal[i] = at;
    at += layout_.normal_size;
  }
  for (int i = 0; i < kFingers; ++i) {
    layout_.torsion[i] = at;
    at += layout_.torsion_size;
  }
  for (int i = 0; i < kFingers; ++i) {
    layout_.tangential[i] = at;
    at += layout_.tangential_size;
  }
  layout_.dissipated = at++;
  layout_.work = at++;
  layout_.size = at;
  scratch_.resize(layout_.size);
  for (int i = 0; i < kFingers; ++i) {  // what the models see that no evaluation changes
    contact_[static_cast<std::size_t>(i)].finger = i;
    contact_[static_cast<std::size_t>(i)].radius = p_.tip_radius;
  }
}

std::span<const KinematicPair> HandSystem::kinematic_pairs() {
  static constexpr std::array<KinematicPair, 9> pairs = [] {
    std::array<KinematicPair, 9> k{};
    for (int i = 0; i < 6; ++i) k[static_cast<std::size_t>(i)] = {StateLayout::q + i, StateLayout::qd + i};
    for (int i = 0; i < 3; ++i) k[static_cast<std::size_t>(6 + i)] = {StateLayout::x + i, StateLayout::xd + i};
    return k;
  }();
  return pairs;  // stage_assembly: d(q) = v.head<6>(), d(x) = xd
}

void HandSystem::initial_state(const std::array<Vec3, 2>& q, const Vec3& x,
                               const Eigen::Quaterniond& R, Eigen::VectorXd& y) {
  y.setZero(layout_.size);
  y.segment<3>(StateLayout::q) = q[0];
  y.segment<3>(StateLayout::q + 3) = q[1];
  y.segment<3>(StateLayout::x) = x;
  const Eigen::Quaterniond u = R.normalized();
  y.segment<4>(StateLayout::quat) << u.w(), u.x(), u.y(), u.z();
  std::array<ContactGeometry, 2> g;
  contacts(y, g);
  for (int i = 0; i < kFingers; ++i) {
    Jw0_[i] = omega_jacobian(q[i]);
    dr0_[i] = g[i].penetration;
    contact_[static_cast<std::size_t>(i)].penetration0 = dr0_[i];
    contact_[static_cast<std::size_t>(i)].J_omega0 = Jw0_[i];
  }
  // Model states start from the contact as it is at t = 0.
  const Mat3 Rm = u.toRotationMatrix();
  for (int i = 0; i < kFingers; ++i) {
    ContactState c;
    c.finger = i;
    c.radius = p_.tip_radius;
    c.penetration = c.penetration0 = dr0_[i];
    c.J_omega = c.J_omega0 = Jw0_[i];
    c.normal = Rm.col(0);
    c.tangent_y = Rm.col(1);
    c.tangent_z = Rm.col(2);
    normal_->initial_state(c, StateOut(y.data() + layout_.normal[i], layout_.normal_size));
    torsion_->initial_state(c, StateOut(y.data() + layout_.torsion[i], layout_.torsion_size));
  }
}

void HandSystem::initial_tangential_state(const Setpoint& sp, Eigen::VectorXd& y) const {
  if (rolling_) return;
  Sample s;
  force_rolling_ = true;
  try {
    sample(sp, y, s);
  } catch (...) {
    force_rolling_ = false;
    throw;
  }
  force_rolling_ = false;
  std::array<ContactGeometry, 2> g;
  contacts(y, g);
  const Eigen::Quaterniond u(y(StateLayout::quat), y(StateLayout::quat + 1),
                             y(StateLayout::quat + 2), y(StateLayout::quat + 3));
  const Mat3 Rm = u.normalized().toRotationMatrix();
  for (int i = 0; i < kFingers; ++i) {
    ContactState c;
    c.finger = i;
    c.radius = p_.tip_radius;
    c.penetration = c.penetration0 = g[i].penetration;
    c.normal_force = s.normal_force[i];
    c.J_omega = c.J_omega0 = Jw0_[i];
    c.normal = Rm.col(0);
    c.tangent_y = Rm.col(1);
    c.tangent_z = Rm.col(2);
    c.mu = p_.friction_mu;
    c.patch_c = p_.friction_c;
    c.patch_radius = ContactState::contact_radius(c.radius, c.penetration);
    c.initial_force = s.lambda.segment<2>(2 * i);
    tangential_->initial_state(
        c, StateOut(y.data() + layout_.tangential[i], layout_.tangential_size));
  }
}

void HandSystem::contacts(const Eigen::VectorXd& y, std::array<ContactGeometry, 2>& g) const {
  const int Q = StateLayout::quat;
  const Eigen::Quaterniond quat(y(Q), y(Q + 1), y(Q + 2), y(Q + 3));
  const Mat3 R = quat.normalized().toRotationMatrix();
  const Vec3 x = y.segment<3>(StateLayout::x), xd = y.segment<3>(StateLayout::xd),
             w = y.segment<3>(StateLayout::w);
  std::array<FingerKinematics, kFingers> fk;
  finger_kinematics_both(p_, inertia_, p_.base,
                         {y.segment<3>(StateLayout::q), y.segment<3>(StateLayout::q + 3)},
                         {y.segment<3>(StateLayout::qd), y.segment<3>(StateLayout::qd + 3)}, fk);
  contact_geometry_both(p_, R, x, xd, w, fk, g);
}

void HandSystem::constraints(const Eigen::VectorXd& y, Eigen::Matrix<double, 4, 12>& A,
                             Eigen::Vector4d& bias) const {
  std::array<ContactGeometry, 2> g;
  contacts(y, g);
  for (int i = 0; i < kFingers; ++i) {
    A.row(2 * i) = g[i].row_y;
    A.row(2 * i + 1) = g[i].row_z;
    bias(2 * i) = g[i].bias_y;
    bias(2 * i + 1) = g[i].bias_z;
  }
}

void HandSystem::derivative(const Setpoint& sp, const Eigen::VectorXd& y,
                            Eigen::VectorXd& dy) const {
  evaluate(sp, y, dy, nullptr);
}

void HandSystem::sample(const Setpoint& sp, const Eigen::VectorXd& y, Sample& s) const {
  evaluate(sp, y, scratch_, &s);
}

void HandSystem::contact_states(const Setpoint& sp, const Eigen::VectorXd& y,
                                std::array<ContactState, 2>& c) const {
  evaluate(sp, y, scratch_, nullptr);
  c = contact_;
}

double HandSystem::energy(const Setpoint& sp, const Eigen::VectorXd& y) const {
  Sample s;
  sample(sp, y, s);
  return s.energy;
}

void HandSystem::set_model_names(const std::string& normal, const std::string& torsion,
                                 const std::string& controller, const std::string& tangential) {
  names_ = {"normal plugin '" + normal + "'", "torsion plugin '" + torsion + "'",
            "controller plugin '" + controller + "'", "tangential plugin '" + tangential + "'"};
}

std::string HandSystem::describe(const NonFinite& n) const {
  if (n.stage < 0) return "";
  std::ostringstream m;
  m << names_[static_cast<std::size_t>(n.stage)] << " returned " << n.output << " = " << n.value;
  if (n.contact >= 0) m << " at contact " << n.contact + 1 << " (finger " << n.contact + 1 << ")";
  return m.str();
}

namespace {
bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

/// Records the first non-finite output; FiniteCheck<false> compiles to nothing
/// (the fast path of evaluate_models).
template <bool On>
struct FiniteCheck {
  HandSystem::NonFinite& first;
  bool armed = On;  ///< nothing was found yet
  void operator()(int stage, int contact, const char* what, double v) {
    if constexpr (On) {
      if (armed && !std::isfinite(v)) {
        first = {stage, contact, what, v};
        armed = false;
      }
    }
  }
  void vec(int stage, int contact, const char* what, const Vec3& v) {
    if constexpr (On)
      for (int k = 0; k < 3; ++k) (*this)(stage, contact, what, v(k));
  }
  void span(int stage, int contact, const char* what, const double* d, int n) {
    if constexpr (On)
      for (int k = 0; k < n; ++k) (*this)(stage, contact, what, d[k]);
  }
};
}  // namespace

void HandSystem::evaluate(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy,
                          Sample* s) const {
  int stage = -1;  // which model is being called, for the message if it throws
  struct Leave {  // whatever happens, no model is running after this call
    ~Leave() { t_running = nullptr; }
  } leave;
  try {
    evaluate_models<false>(sp, y, dy, s, stage);
    // A non-finite derivative from a finite state: some plugin output went
    // bad. Evaluate again, checking each output, to record which (the models
    // are pure functions of y; this costs nothing while everything is finite).
    if (non_finite_.stage < 0 &&
        !all_finite(dy) && all_finite(y))
      evaluate_models<true>(sp, y, dy, s, stage);
  } catch (const std::bad_alloc&) {
    if (stage < 0) throw;
    throw OutOfMemoryError(names_[static_cast<std::size_t>(stage)] + " ran out of memory");
  } catch (const std::exception& e) {
    if (stage < 0) throw;
    throw PluginError(names_[static_cast<std::size_t>(stage)] + " threw: " + e.what());
  } catch (...) {
    if (stage < 0) throw;
    throw PluginError(names_[static_cast<std::size_t>(stage)] + " threw a non-standard exception");
  }
}

TangentialModel::Result HandSystem::evaluate_patch(int i, ContactState& c, StateIn zt,
                                                  const Eigen::VectorXd& y, Eigen::VectorXd& d,
                                                  int& stage) const {
  // A compliant tangential model: the patch in series with the strain.
  const StateLayout& L = layout_;
  c.mu = p_.friction_mu;
  c.patch_c = p_.friction_c;
  c.patch_radius = ContactState::contact_radius(c.radius, c.penetration);
  enter(stage, 1);
  const TorsionModel::SpinStrain ss = torsion_->spin_strain(c, zt);
  c.strain_moment = ss.moment;
  c.strain_stiffness = ss.stiffness;
  enter(stage, 3);
  const StateIn zs(y.data() + L.tangential[i], L.tangential_size);
  const TangentialModel::Result gr =
      tangential_->evaluate(c, zs, StateOut(d.data() + L.tangential[i], L.tangential_size));
  enter(stage, 1);
  torsion_->relieve(c, zt, gr.spin_slip, StateOut(d.data() + L.torsion[i], L.torsion_size));
  return gr;
}

/// What one evaluation computes, stage by stage (evaluate_models).
struct HandSystem::Eval {
  // kinematics
  Eigen::Quaterniond quat_raw;
  Mat3 R;
  Vec3 x, xd, w;
  Vec12 v;
  std::array<FingerKinematics, kFingers> fk;
  std::array<ContactGeometry, kFingers> g;
  // model forces
  Controller::Result cr;
  Vec12 Q;  ///< generalized forces F − h, the right-hand side of Eqs. (11)–(13)
  Vec3 Iw;
  double dissipation = 0, contact_energy = 0;
  std::array<double, kFingers> force{}, strain{}, spin_moment{}, spin_slip{};
  std::array<Eigen::Vector2d, kFingers> tangential_force, slip;
  bool rolling = true;
  // constraint solve
  Eigen::Vector4d Av, lambda;
  Vec12 vdot;
};

// Stage 1: the fingers' kinematics and the contact geometry at y.
inline void HandSystem::stage_kinematics(const Eigen::VectorXd& y, Eval& e) const {
  const StateLayout& L = layout_;
  e.quat_raw = Eigen::Quaterniond(y(L.quat), y(L.quat + 1), y(L.quat + 2), y(L.quat + 3));
  e.R = e.quat_raw.normalized().toRotationMatrix();
  e.x = y.segment<3>(L.x);
  e.xd = y.segment<3>(L.xd);
  e.w = y.segment<3>(L.w);
  e.v = y.segment<12>(L.v);
  const std::array<Vec3, kFingers> q = {y.segment<3>(L.q), y.segment<3>(L.q + 3)},
                                   qd = {y.segment<3>(L.qd), y.segment<3>(L.qd + 3)};
  finger_kinematics_both(p_, inertia_, p_.base, q, qd, e.fk);
  for (int i = 0; i < kFingers; ++i) {
    FingerSense& f = sense_[static_cast<std::size_t>(i)];  // filled in place
    f.q = q[i];
    f.qdot = qd[i];
    f.tip = e.fk[i].tip;
    f.tip_velocity = e.fk[i].tip_velocity;
    f.J0 = e.fk[i].J0;
    f.J_omega = e.fk[i].Jw;
  }
  contact_geometry_both(p_, e.R, e.x, e.xd, e.w, e.fk, e.g);
}

// Stage 2: what the contact models see (contact_), from the geometry.
inline void HandSystem::stage_contact_states(Eval& e) const {
  for (int i = 0; i < kFingers; ++i) {
    // Reused across evaluations (built once: the struct is large); every
    // field a model reads in this call is set here, in stage_model_forces()
    // or by evaluate_patch(), or, fixed for the run, by the constructor
    // (finger, radius) and initial_state() (penetration0, J_omega0).
    ContactState& c = contact_[static_cast<std::size_t>(i)];
    c.normal_force = 0;
    c.penetration = e.g[i].penetration;
    c.penetration_rate = e.g[i].penetration_rate;
    c.normal = e.R.col(0);
    c.tangent_y = e.R.col(1);
    c.tangent_z = e.R.col(2);
    c.omega_object = e.w;
    c.omega_tip = e.fk[i].omega;
    c.qdot = sense_[static_cast<std::size_t>(i)].qdot;
    c.J_omega = e.fk[i].Jw;
  }
}

// Stage 3: the plugins' forces (controller, normal, torsion, tangential),
// their state derivatives in d, summed into e.Q. Each plugin output is
// checked when Checking: the first non-finite one (from a finite state) is
// recorded with its plugin, output and contact.
template <bool Checking>
inline void HandSystem::stage_model_forces(const Setpoint& sp, const Eigen::VectorXd& y,
                                           Eigen::VectorXd& d, const Sample* s, Eval& e,
                                           int& stage) const {
  const StateLayout& L = layout_;
  e.Q = Vec12::Zero();
  enter(stage, 2);
  if (controller_->uses_object_sensing()) {  // only for a controller using external sensing
    const ObjectSense object{e.x, e.xd, e.R, e.w};
    e.cr = controller_->evaluate(sense_, sp, &object);  // Eq. (17)
  } else {
    e.cr = controller_->evaluate(sense_, sp, nullptr);
  }
  FiniteCheck<Checking> check{non_finite_};
  check.vec(2, 0, "u (finger 1's joint torques)", e.cr.u[0]);
  check.vec(2, 1, "u (finger 2's joint torques)", e.cr.u[1]);
  check(2, -1, "potential", e.cr.potential);
  check(2, -1, "dissipation", e.cr.dissipation);
  check(2, -1, "potential_rate", e.cr.potential_rate);
  for (int i = 0; i < kFingers; ++i) e.Q.segment<3>(3 * i) = e.cr.u[i] - e.fk[i].coriolis;  // Eq. (11)
  e.Q(8) -= p_.object_mass * p_.gravity;                                                    // Eq. (12)
  e.Iw = ibar_ * e.w;                 // I = R Ī Rᵀ with Ī = ibar I₃ (cube)
  e.Q.segment<3>(9) -= e.w.cross(e.Iw);  // Eq. (13)

  e.dissipation = e.cr.dissipation;
  e.contact_energy = 0;
  e.rolling = rolling_ || force_rolling_;
  for (int i = 0; i < kFingers; ++i) {
    ContactState& c = contact_[static_cast<std::size_t>(i)];
    const ContactGeometry& g = e.g[i];
    const StateIn zn(y.data() + L.normal[i], L.normal_size);
    const StateIn zt(y.data() + L.torsion[i], L.torsion_size);
    double* dyp = d.data();
    enter(stage, 0);
    const NormalModel::Result nr =
        normal_->evaluate(c, zn, StateOut(dyp + L.normal[i], L.normal_size));
    check(0, i, "force", nr.force);
    check(0, i, "energy", nr.energy);
    check(0, i, "dissipation", nr.dissipation);
    check.span(0, i, "its state derivative", dyp + L.normal[i], L.normal_size);
    c.normal_force = nr.force;
    enter(stage, 1);
    const TorsionModel::Result tr =
        torsion_->evaluate(c, zt, StateOut(dyp + L.torsion[i], L.torsion_size));
    check.vec(1, i, "object_torque", tr.object_torque);
    check.vec(1, i, "finger_torque", tr.finger_torque);
    check(1, i, "normal_force", tr.normal_force);
    check(1, i, "energy", tr.energy);
    check(1, i, "dissipation", tr.dissipation);
    check.span(1, i, "its state derivative", dyp + L.torsion[i], L.torsion_size);
    e.force[i] = nr.force + tr.normal_force;
    e.Q.noalias() -= e.force[i] * g.grad_penetration.transpose();  // Eqs. (11)–(13), f_i terms
    e.Q.segment<3>(3 * i) += tr.finger_torque;
    e.Q.segment<3>(9) += tr.object_torque;
    e.dissipation += nr.dissipation + tr.dissipation;
    e.contact_energy += nr.energy + tr.energy;
    e.strain[i] = tr.energy;
    if (e.rolling) {
      if (s != nullptr) {
        e.spin_moment[i] = c.normal.dot(tr.object_torque);
        e.slip[i] = Eigen::Vector2d(g.row_y.dot(e.v), g.row_z.dot(e.v));
      }
      continue;
    }
    e.spin_moment[i] = c.normal.dot(tr.object_torque);
    e.slip[i] = Eigen::Vector2d(g.row_y.dot(e.v), g.row_z.dot(e.v));
    c.normal_force = e.force[i];
    c.slip_velocity = e.slip[i];
    c.spin = c.normal.dot(e.w - e.fk[i].omega);
    const TangentialModel::Result gr = evaluate_patch(i, c, zt, y, d, stage);
    check(1, i, "the spin-strain moment", c.strain_moment);
    check(1, i, "the spin-strain stiffness", c.strain_stiffness);
    check(3, i, "force (Y)", gr.force(0));
    check(3, i, "force (Z)", gr.force(1));
    check(3, i, "spin_slip", gr.spin_slip);
    check(3, i, "energy", gr.energy);
    check(3, i, "dissipation", gr.dissipation);
    check.span(3, i, "its state derivative", d.data() + L.tangential[i], L.tangential_size);
    check.span(1, i, "its state derivative (relieved)", d.data() + L.torsion[i], L.torsion_size);
    e.Q.noalias() -= gr.force(0) * g.row_y.transpose() + gr.force(1) * g.row_z.transpose();
    e.dissipation += gr.dissipation;
    e.contact_energy += gr.energy;
    e.tangential_force[i] = gr.force;
    e.spin_slip[i] = gr.spin_slip;
  }
  enter(stage, -1);
}

// Stage 4: the accelerations; rolling: the constraint forces λ with
// velocity-level stabilization (MODEL.md §4), else the tangential forces in Q.
inline void HandSystem::stage_constraint_solve(Eval& e) const {
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d bias;
  for (int i = 0; i < kFingers; ++i) {
    A.row(2 * i) = e.g[i].row_y;
    A.row(2 * i + 1) = e.g[i].row_z;
    bias(2 * i) = e.g[i].bias_y;
    bias(2 * i + 1) = e.g[i].bias_z;
  }
  InverseMass Minv;
  for (int i = 0; i < kFingers; ++i) invert_finger_inertia(e.fk[i].H, Minv.finger[i]);
  Minv.inv_mass = inv_mass_;
  Minv.rot << inv_ibar_, 0.0, 0.0, 0.0, inv_ibar_, 0.0, 0.0, 0.0, inv_ibar_;  // Ī⁻¹ = I₃ / ibar
  if (e.rolling) {
    constrained_acceleration(Minv, A, bias, e.Q, e.v, p_.gamma, e.vdot, e.lambda, e.Av);
  } else {
    e.vdot = Minv.apply<1>(e.Q);  // the tangential forces are in Q
    e.Av = A * e.v;
    e.lambda.setZero();
  }
}

// Stage 5: dy from the velocities, the accelerations and the integrals.
inline void HandSystem::stage_assembly(const Eval& e, Eigen::VectorXd& d) const {
  const StateLayout& L = layout_;
  d.segment<6>(L.q) = e.v.head<6>();
  d.segment<3>(L.x) = e.xd;
  const Vec3 qv(e.quat_raw.x(), e.quat_raw.y(), e.quat_raw.z());
  d(L.quat) = -0.5 * e.w.dot(qv);
  d.segment<3>(L.quat + 1) = 0.5 * (e.quat_raw.w() * e.w + e.w.cross(qv));
  d.segment<12>(L.v) = e.vdot;
  d(L.dissipated) = e.dissipation;
  d(L.work) = e.cr.potential_rate;
}

// Stage 6: what an output sample records.
void HandSystem::stage_sample(const Setpoint& sp, const Eigen::VectorXd& y, const Eval& e,
                              Sample& s) const {
  const StateLayout& L = layout_;
  for (int i = 0; i < kFingers; ++i) {
    s.q[i] = sense_[static_cast<std::size_t>(i)].q;
    s.qd[i] = sense_[static_cast<std::size_t>(i)].qdot;
    s.u[i] = e.cr.u[i];
    s.tip[i] = e.fk[i].tip;
    s.penetration[i] = e.g[i].penetration;
    s.locus[i] = Eigen::Vector2d(e.g[i].Y, e.g[i].Z);
    s.normal_force[i] = e.force[i];
    s.strain_energy[i] = e.strain[i];
    double n2 = 0;
    for (int k = 0; k < L.torsion_size; ++k) n2 += y(L.torsion[i] + k) * y(L.torsion[i] + k);
    s.strain_norm[i] = std::sqrt(n2);
  }
  s.x = e.x;
  s.xd = e.xd;
  s.w = e.w;
  s.quat = y.segment<4>(L.quat);
  s.virtual_position = virtual_position(e.fk[0].tip, e.fk[1].tip);
  s.virtual_attitude = virtual_attitude(e.fk[0].tip, e.fk[1].tip);
  s.lambda = e.lambda;
  double kinetic = 0.5 * p_.object_mass * e.xd.squaredNorm() + 0.5 * e.w.dot(e.Iw);
  for (int i = 0; i < kFingers; ++i) kinetic += finger_kinetic_energy(e.fk[i], sense_[static_cast<std::size_t>(i)].qdot);
  s.kinetic = kinetic;
  s.potential = p_.object_mass * p_.gravity * e.x.z() + e.contact_energy + e.cr.potential;
  s.energy = s.kinetic + s.potential;
  s.dissipated = y(L.dissipated);
  s.setpoint_work = y(L.work);
  s.constraint_residual = e.Av.norm();
  s.setpoint = sp;
  for (int i = 0; i < kFingers; ++i) {
    s.tangential_force[i] =
        e.rolling ? Eigen::Vector2d(e.lambda.segment<2>(2 * i)) : e.tangential_force[i];
    s.slip_velocity[i] = e.slip[i];
    s.spin_moment[i] = e.spin_moment[i];
    s.spin_slip[i] = e.rolling ? 0.0 : e.spin_slip[i];
  }
}

// The right-hand side in its named stages: kinematics → contact states →
// model forces → constraint solve → assembly (→ sample).
template <bool Checking>
inline void HandSystem::evaluate_stages(const Setpoint& sp, const Eigen::VectorXd& y,
                                        Eigen::VectorXd& d, Sample* s, int& stage) const {
  Eval e;
  stage_kinematics(y, e);
  stage_contact_states(e);
  stage_model_forces<Checking>(sp, y, d, s, e, stage);
  stage_constraint_solve(e);
  stage_assembly(e, d);
  if (s != nullptr) stage_sample(sp, y, e, *s);
}

// The right-hand side, the stages inlined into one function (evaluate()).
template <bool Checking>
void HandSystem::evaluate_models(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& d,
                                 Sample* s, int& stage) const {
  evaluate_stages<Checking>(sp, y, d, s, stage);
}

}  // namespace torsim
