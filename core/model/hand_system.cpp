// The hand's equations of motion: the state layout, the initial state, and
// one evaluation as its named stages (hand_system.hpp); the plugins' forces
// are model_forces.cpp's, what the models see contact_assembly.cpp's, the
// rolling constraint solve constraint_solve.cpp's.
#include "torsim/hand_system.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <vector>

#include "hand_eval.hpp"
#include "torsim/error.hpp"

namespace torsim {

using model_detail::assemble_constraints;
using model_detail::assemble_contact;

namespace {
/// The label of the plugin running on this thread, between enter() and
/// leave() (running_plugin()). Initial-exec TLS: one %fs-relative store per
/// enter() instead of a __tls_get_addr call (8 bytes of the static TLS
/// surplus glibc keeps for libraries loaded later, as the Python module is).
[[gnu::tls_model("initial-exec")]] thread_local const char* t_running = nullptr;
}  // namespace

const char* running_plugin() { return t_running; }

void HandSystem::enter(std::optional<PluginKind>& running, PluginKind k) const {
  running = k;
  t_running = plugins_.label(k).c_str();
}

void HandSystem::leave(std::optional<PluginKind>& running) const {
  running.reset();
  t_running = nullptr;
}

namespace {
/// Whatever happens, no plugin is running once this goes out of scope.
struct NoPluginAfter {
  ~NoPluginAfter() { t_running = nullptr; }
};
}  // namespace

void HandSystem::rethrow_naming(const std::optional<PluginKind>& running) const {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    if (!running) throw;
    throw OutOfMemoryError(plugins_.label(*running) + " ran out of memory");
  } catch (const std::exception& e) {
    if (!running) throw;
    throw PluginError(plugins_.label(*running) + " threw: " + e.what());
  } catch (...) {
    if (!running) throw;
    throw PluginError(plugins_.label(*running) + " threw a non-standard exception");
  }
}

double virtual_attitude(const Vec3& tip1, const Vec3& tip2) {
  return std::atan2(tip2.y() - tip1.y(), tip2.x() - tip1.x());  // Eq. (14)
}

StateLayout StateLayout::of(const PluginSet& plugins) {
  StateLayout L;
  int at = base;
  for (const PluginKindInfo& k : kPluginKinds) {
    const auto* m = dynamic_cast<const ContactModel*>(plugins[k.kind].get());
    if (m == nullptr) continue;  // not a contact model (controller, integrator)
    const auto n = static_cast<std::size_t>(index_of(k.kind));
    L.model_size[n] = m->state_size();
    for (int i = 0; i < kFingers; ++i) {
      L.model[n][static_cast<std::size_t>(i)] = at;
      at += L.model_size[n];
    }
  }
  L.dissipated = at++;
  L.work = at++;
  L.size = at;
  return L;
}

HandSystem::HandSystem(const HandParams& p, const PluginSet& plugins)
    : p_(p),
      inertia_(FingerInertia::from(p)),
      plugins_(plugins),
      shape_(plugins.get<const Shape>()),
      normal_(plugins.get<const NormalModel>()),
      torsion_(plugins.get<const TorsionModel>()),
      tangential_(plugins.get<const TangentialModel>()),
      controller_(plugins.get<const Controller>()) {
  if (!normal_ || !torsion_ || !tangential_ || !controller_ || !shape_)
    throw Error("a hand needs a normal, a torsion and a tangential model, a controller and a shape");
  inertia_body_ = shape_->inertia(p.object_mass);
  if (!(inertia_body_.minCoeff() > 0) || !inertia_body_.allFinite())
    throw PluginError(plugins_.label(PluginKind::Shape) + " gives the principal inertia (" +
                      std::to_string(inertia_body_(0)) + ", " + std::to_string(inertia_body_(1)) +
                      ", " + std::to_string(inertia_body_(2)) + ") kg m^2: each must be > 0");
  isotropic_ = inertia_body_(0) == inertia_body_(1) && inertia_body_(1) == inertia_body_(2);
  ibar_ = inertia_body_(0);
  inv_ibar_ = 1.0 / ibar_;
  inv_mass_ = 1.0 / p.object_mass;
  if (!shape_->flat_faces()) curved_ = shape_.get();
  rolling_ = tangential_->constraint();
  if (!rolling_) {
    switches_per_contact_ = tangential_->switches();
    if (switches_per_contact_ < 0 || switches_per_contact_ > kMaxSwitches)
      throw PluginError(plugins_.label(PluginKind::Tangential) + " declares " +
                        std::to_string(switches_per_contact_) +
                        " switching functions (0 to " + std::to_string(kMaxSwitches) + ")");
  }
  layout_ = StateLayout::of(plugins_);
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
  Eval e;
  stage_kinematics(y, e);
  for (int i = 0; i < kFingers; ++i) {
    Jw0_[i] = omega_jacobian(q[i]);
    dr0_[i] = e.g[i].penetration;
    contact_[static_cast<std::size_t>(i)].penetration0 = dr0_[i];
    contact_[static_cast<std::size_t>(i)].J_omega0 = Jw0_[i];
  }
  // Model states start from the contact as it is at t = 0.
  stage_contact_states(e);
  for (int i = 0; i < kFingers; ++i) {
    ContactState& c = contact_[static_cast<std::size_t>(i)];
    normal_->initial_state(c, layout_.states(PluginKind::Normal, i, y));
    c.elastic = elastic_constants(c, layout_.states(PluginKind::Normal, i, y));
    torsion_->initial_state(c, layout_.states(PluginKind::Torsion, i, y));
  }
}

ContactState::Elastic HandSystem::elastic_constants(const ContactState& c, StateIn zn) const {
  // k_n = ∂f/∂Δr at Δr_0, at rest (a central difference of the normal law).
  ContactState at = c;
  at.penetration_rate = 0;
  std::vector<double> dz(zn.size());
  auto force = [&](double dr) {
    at.penetration = dr;
    return normal_->evaluate(at, zn, dz).force;
  };
  const double dr = c.penetration0, h = 1e-4 * dr;
  ContactState::Elastic el;
  el.poisson = p_.poisson;
  el.patch_radius = p_.patch_radius(dr);
  el.normal_stiffness = dr > 0 ? (force(dr + h) - force(dr - h)) / (2 * h) : 0.0;
  // Hertz: k_n = 2 E* a with E* = 2G/(1 − ν), so G = k_n (1 − ν) / (4 a).
  el.shear_modulus =
      el.patch_radius > 0 ? el.normal_stiffness * (1 - el.poisson) / (4 * el.patch_radius) : 0.0;
  return el;
}

void HandSystem::initial_tangential_state(const Setpoint& sp, Eigen::VectorXd& y) {
  if (rolling_) return;
  Sample s;
  evaluate(sp, y, scratch_, &s, /*as_rolling=*/true);
  for (int i = 0; i < kFingers; ++i) {
    ContactState c = contact_[static_cast<std::size_t>(i)];  // as the evaluation at y saw it
    c.normal_force = s.normal_force[i];
    c.initial_force = s.lambda.segment<2>(2 * i);
    tangential_->initial_state(c, layout_.states(PluginKind::Tangential, i, y));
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
  contact_geometry_both(p_, curved_, R, x, xd, w, fk, g);
}

void HandSystem::constraints(const Eigen::VectorXd& y, Eigen::Matrix<double, 4, 12>& A,
                             Eigen::Vector4d& bias) const {
  std::array<ContactGeometry, 2> g;
  contacts(y, g);
  assemble_constraints(g, A, bias);
}

void HandSystem::derivative(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
  evaluate(sp, y, dy, nullptr);
}

void HandSystem::sample(const Setpoint& sp, const Eigen::VectorXd& y, Sample& s) {
  evaluate(sp, y, scratch_, &s);
  s.energy_rate = scratch_(layout_.work) - scratch_(layout_.dissipated);
}

void HandSystem::contact_states(const Setpoint& sp, const Eigen::VectorXd& y,
                                std::array<ContactState, 2>& c) {
  evaluate(sp, y, scratch_, nullptr);
  c = contact_;
}

void HandSystem::switching(const Setpoint& sp, const Eigen::VectorXd& y, double* g) {
  evaluate(sp, y, scratch_, nullptr);
  last_switching(g);
}

void HandSystem::last_switching(double* g) const {
  const int m = switches_per_contact_;
  for (int i = 0; i < kFingers; ++i)
    for (int k = 0; k < m; ++k) g[i * m + k] = switching_[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
}

void HandSystem::hold(std::span<const signed char> branch) {
  const int m = switches_per_contact_;
  for (int i = 0; i < kFingers; ++i) {
    auto& held = contact_[static_cast<std::size_t>(i)].held;
    held.fill(0);
    if (!branch.empty())
      for (int k = 0; k < m; ++k)
        held[static_cast<std::size_t>(k)] = branch[static_cast<std::size_t>(i * m + k)];
  }
}

double HandSystem::energy(const Setpoint& sp, const Eigen::VectorXd& y) {
  Sample s;
  sample(sp, y, s);
  return s.energy;
}

std::string HandSystem::off_face(const std::array<ContactGeometry, 2>& g) const {
  if (curved_ != nullptr) return "";
  for (int i = 0; i < kFingers; ++i) {
    const ContactGeometry& c = g[static_cast<std::size_t>(i)];
    // The fingertip centre in the object's frame: rho above the face point (Y, Z).
    const Vec3 centre(c.side * (p_.half_width() + c.rho), c.Y, c.Z);
    Shape::Nearest at;
    std::optional<PluginKind> running;
    NoPluginAfter no_plugin_after;
    try {
      enter(running, PluginKind::Shape);
      at = shape_->nearest(centre);
      leave(running);
    } catch (...) {
      rethrow_naming(running);
    }
    if (c.side * at.normal.x() >= 1 - 1e-12) continue;  // on the face (NaN: not)
    std::ostringstream m;
    m << "finger " << i + 1 << "'s contact left the object's " << (c.side < 0 ? "-x" : "+x")
      << " face at (y, z) = (" << c.Y << ", " << c.Z << ") m: "
      << plugins_.label(PluginKind::Shape) << " is nearest the fingertip at ("
      << at.point.x() << ", " << at.point.y() << ", " << at.point.z()
      << ") m, off the face (an edge: the faces are bounded)";
    return m.str();
  }
  return "";
}

std::string HandSystem::describe(const NonFinite& n) const {
  if (!n.found()) return "";
  std::ostringstream m;
  m << plugins_.label(*n.plugin) << " returned " << n.output << " = " << n.value;
  if (n.contact >= 0) m << " at contact " << n.contact + 1 << " (finger " << n.contact + 1 << ")";
  return m.str();
}

void HandSystem::evaluate(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy,
                          Sample* s, bool as_rolling) {
  std::optional<PluginKind> running;  // which plugin is being called, for the message if it throws
  NoPluginAfter no_plugin_after;
  try {
    evaluate_stages<false>(sp, y, dy, s, as_rolling, running);
    // A non-finite derivative from a finite state: some plugin output went
    // bad. Evaluate again, checking each output, to record which (the models
    // are pure functions of y; this costs nothing while everything is finite).
    if (!non_finite_.found() && !dy.allFinite() && y.allFinite())
      evaluate_stages<true>(sp, y, dy, s, as_rolling, running);
  } catch (...) {
    rethrow_naming(running);
  }
}

// The right-hand side in its named stages: kinematics → contact states →
// model forces → constraint solve → assembly (→ sample).
template <bool Checking>
void HandSystem::evaluate_stages(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& d,
                                 Sample* s, bool as_rolling, std::optional<PluginKind>& running) {
  Eval e;
  e.rolling = rolling_ || as_rolling;
  if (curved_ != nullptr) {  // the shape's nearest point is called: name it if it throws or crashes
    enter(running, PluginKind::Shape);
    stage_kinematics(y, e);
    leave(running);
  } else {
    stage_kinematics(y, e);
  }
  if constexpr (Checking) {  // a curved contact on an edge of its shape (Shape: S is NaN there)
    for (int i = 0; i < kFingers && curved_ != nullptr && !non_finite_.found(); ++i)
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(e.g[i].curvature(k))) {
          non_finite_ = {PluginKind::Shape, i, "the surface's curvature at the contact (an edge?)",
                         e.g[i].curvature(k)};
          break;
        }
  }
  stage_contact_states(e);
  stage_model_forces<Checking>(sp, y, d, s, e, running);
  stage_constraint_solve(e);
  stage_assembly(e, d);
  if (s != nullptr) stage_sample(sp, y, e, *s);
}

// Stage 1: the fingers' kinematics and the contact geometry at y.
void HandSystem::stage_kinematics(const Eigen::VectorXd& y, Eval& e) const {
  const StateLayout& L = layout_;
  e.quat_raw = Eigen::Quaterniond(y(L.quat), y(L.quat + 1), y(L.quat + 2), y(L.quat + 3));
  e.R = e.quat_raw.normalized().toRotationMatrix();
  e.x = y.segment<3>(L.x);
  e.xd = y.segment<3>(L.xd);
  e.w = y.segment<3>(L.w);
  e.v = y.segment<12>(L.v);
  e.q = {y.segment<3>(L.q), y.segment<3>(L.q + 3)};
  e.qd = {y.segment<3>(L.qd), y.segment<3>(L.qd + 3)};
  finger_kinematics_both(p_, inertia_, p_.base, e.q, e.qd, e.fk);
  contact_geometry_both(p_, curved_, e.R, e.x, e.xd, e.w, e.fk, e.g);
}

// Stage 2: what the contact models and the controller see, from the kinematics and geometry.
void HandSystem::stage_contact_states(const Eval& e) {
  for (int i = 0; i < kFingers; ++i) {
    const auto k = static_cast<std::size_t>(i);
    FingerSense& f = sense_[k];  // filled in place (kept: built once)
    f.q = e.q[i];
    f.qdot = e.qd[i];
    f.tip = e.fk[i].tip;
    f.tip_velocity = e.fk[i].tip_velocity;
    f.J0 = e.fk[i].J0;
    f.J_omega = e.fk[i].Jw;
    assemble_contact(contact_[k], p_, e.g[i], e.w, e.fk[i], e.qd[i]);
  }
}

// Stage 4: the accelerations; rolling: the constraint forces λ with
// velocity-level stabilization (Eq. (4)), else the tangential forces in Q.
void HandSystem::stage_constraint_solve(Eval& e) const {
  Eigen::Matrix<double, 4, 12> A;
  Eigen::Vector4d bias;
  assemble_constraints(e.g, A, bias);
  model_detail::InverseMass Minv = model_detail::InverseMass::of(e.fk, inv_mass_, inv_ibar_);
  if (!isotropic_)  // I⁻¹ = R Ī⁻¹ Rᵀ
    Minv.rot.noalias() = e.R * inertia_body_.cwiseInverse().asDiagonal() * e.R.transpose();
  if (e.rolling) {
    model_detail::constrained_acceleration(Minv, A, bias, e.Q, e.v, p_.gamma, e.vdot, e.lambda,
                                           e.Av);
  } else {
    e.vdot = Minv.apply<1>(e.Q);  // the tangential forces are in Q
    e.Av = A * e.v;
    e.lambda.setZero();
  }
}

// Stage 5: dy from the velocities, the accelerations and the integrals.
void HandSystem::stage_assembly(const Eval& e, Eigen::VectorXd& d) const {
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
    for (const double z : L.states(PluginKind::Torsion, i, y)) n2 += z * z;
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
    s.tilt_moment[i] = e.tilt_moment[i];
    s.patch[i] = e.rolling ? PatchReport{} : e.patch[i];
    s.spin_slip[i] = e.rolling ? 0.0 : e.spin_slip[i];
  }
}

}  // namespace torsim
