// The dual-finger hand holding a cube: state layout and equations of motion
// (docs/model.md §4, the paper's eqs. (11)–(13)).
//
//   M(s) v̇ + h(s, v) + Aᵀλ = F(s, v, u),   v = (q̇_1, q̇_2, ẋ, ω) ∈ R¹²
//   λ = (A M⁻¹ Aᵀ)⁻¹ (A M⁻¹ (F − h) + Ȧv + γ A v)
// so that d/dt(A v) = −γ A v (velocity-level constraint stabilization).
// M = blockdiag(H_1, H_2, m I₃, R Ī Rᵀ). F collects the controller torques,
// gravity (0, 0, −m g) on the object, the normal forces −f_i ∂Δr_i and the
// torsion models' torques. The orientation is a unit quaternion (w, x, y, z),
// ω in the inertial frame, q̇uat = ½ (0, ω) ⊗ quat.
//
// State vector (the integrator sees one flat vector; the core lays it out):
//   [q_1 q_2 (6) | x (3) | quat (4) | q̇_1 q̇_2 (6) | ẋ (3) | ω (3) |
//    normal-model states (per contact) | torsion-model states (per contact) |
//    tangential-model states (per contact) | dissipated energy (1) | setpoint work (1)]
// With the `rolling` tangential model the Pfaffian rows are constraints
// (λ solved as above); with a compliant one they measure the sliding
// velocity v_slip,i = A_i v, the model's force enters F as −A_iᵀ F_t,i, and
// its patch slip σ_i relieves the torsion model's strain (tangential_model.hpp).
//
// Friction demand (docs/model.md §8, reported for every model, never fed back):
// with F_t,i the tangential force (λ_i for rolling), M_i = r_Xᵀτ_i the spin
// moment of the torsion model's object torque, f_i the normal force and
// a_i = √(2 r Δr_i − Δr_i²) the radius of the contact area of b_f and b_ω,
//   tangential ratio |F_t,i|/f_i, torsional ratio |M_i|/(f_i a_i),
//   utilization s_i = (|F_t,i|/μ f_i)² + (|M_i|/(c μ f_i a_i))²,
//   μ needed √((|F_t,i|/f_i)² + (|M_i|/(c f_i a_i))²)   (s_i = 1 at that μ),
//   rolling ratio |M_t,i|/(f_i a_i), M_t,i the in-plane part of τ_i (≤ 1 for
//   a patch: its centre of pressure lies inside it).
// The last two entries integrate the total dissipation rate and the work the
// moving setpoints do on the controller's potential, so the energy audit
// E(t) + dissipated(t) − work(t) = E(0) can be checked from the state alone.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <span>
#include <optional>
#include <string>

#include "torsim/contact_geometry.hpp"
#include "torsim/controller.hpp"
#include "torsim/export.hpp"
#include "torsim/hand.hpp"
#include "torsim/integrator.hpp"
#include "torsim/kinematics.hpp"
#include "torsim/normal_model.hpp"
#include "torsim/plugin_set.hpp"
#include "torsim/tangential_model.hpp"
#include "torsim/torsion_model.hpp"

namespace torsim {

/// Where each part of the state vector lives (the comment above). Each
/// contact model (a plugin of a kind whose interface is a ContactModel:
/// normal, torsion, tangential) has a block of model_size[k] states per
/// contact, contact i's at model[k][i], in the kinds' table order.
struct StateLayout {
  static constexpr int q = 0, x = 6, quat = 9, v = 13, qd = 13, xd = 19, w = 22, base = 25;
  std::array<std::array<int, 2>, kPluginKindCount> model{};  ///< offsets [kind][contact]
  std::array<int, kPluginKindCount> model_size{};            ///< states per contact [kind]
  int dissipated = 0;  ///< offset of the dissipation integral
  int work = 0;        ///< offset of the setpoint-work integral
  int size = 0;

  /// The layout of the contact models in `plugins` (states per contact, in
  /// the table's order), then the two integrals.
  static StateLayout of(const PluginSet& plugins);
  /// Contact i's states of model kind k in y, and their derivatives in dy.
  StateIn states(PluginKind k, int i, const Eigen::VectorXd& y) const {
    return {y.data() + at(k, i), static_cast<std::size_t>(size_of(k))};
  }
  StateOut states(PluginKind k, int i, Eigen::VectorXd& dy) const {
    return {dy.data() + at(k, i), static_cast<std::size_t>(size_of(k))};
  }
  int at(PluginKind k, int i) const {
    return model[static_cast<std::size_t>(index_of(k))][static_cast<std::size_t>(i)];
  }
  int size_of(PluginKind k) const { return model_size[static_cast<std::size_t>(index_of(k))]; }
};

/// What a slipping patch does at one instant (all zero for `rolling`).
struct PatchReport {
  bool sliding = false;  ///< the friction pair (F, W·r_X) on its limit surface
  bool tilting = false;  ///< the in-plane moment at its bound
  double slide_speed = 0;  ///< the slider's sliding speed [m/s]
  double tilt_slip = 0;    ///< |σ_t|, the in-plane (rolling) slip rate [rad/s]
  Eigen::Vector2d damper_force = Eigen::Vector2d::Zero();  ///< the viscous share of F [N]
  Vec3 damper_moment = Vec3::Zero();                         ///< the viscous share of W [N·m]
};

/// Everything recorded at one output time.
struct Sample {
  std::array<Vec3, 2> q, qd, u, tip;
  Vec3 x, xd, w;
  Vec4 quat;  ///< (w, x, y, z)
  Vec3 virtual_position;
  double virtual_attitude = 0;
  std::array<double, 2> penetration{}, normal_force{}, strain_energy{}, strain_norm{};
  std::array<Eigen::Vector2d, 2> locus;  ///< the contact point's y, z in the object frame, (Y_i, Z_i) of Eq. (2) [m]
  Eigen::Vector4d lambda;                ///< (λ_Y1, λ_Z1, λ_Y2, λ_Z2) [N]
  double kinetic = 0, potential = 0, energy = 0, dissipated = 0, setpoint_work = 0;
  /// dE/dt = dW/dt − D: the setpoints' power less the dissipation [W]
  double energy_rate = 0;
  double constraint_residual = 0;  ///< ‖A v‖ [m/s]
  Setpoint setpoint;
  // What the contact carries and how its patch slips; friction_demand() derives the rest.
  std::array<Eigen::Vector2d, 2> tangential_force;  ///< F_t,i along (Y, Z) [N] (λ_i for rolling)
  std::array<Eigen::Vector2d, 2> slip_velocity;     ///< A_i v [m/s]
  std::array<double, 2> spin_moment{}, spin_slip{};  ///< M_i = r_Xᵀτ_i [N·m], σ_i [rad/s]
  /// M_t,i = (r_Yᵀτ_i, r_Zᵀτ_i): the torsion model's object torque about the
  /// contact plane's axes, the moment the patch can carry only by moving its
  /// centre of pressure [N·m]
  std::array<Eigen::Vector2d, 2> tilt_moment;
  std::array<PatchReport, 2> patch;  ///< a slipping patch's state (PatchReport)
};

/// The friction demand of one contact (see the header comment).
struct FrictionDemand {
  double patch_radius = 0;      ///< a_i [m]
  double tangential_ratio = 0;  ///< |F_t,i| / f_i [1]
  double torsional_ratio = 0;   ///< |M_i| / (f_i a_i) [1]
  double utilization = 0;       ///< s_i [1]: the contact slips (or would) at 1
  double mu_needed = 0;         ///< μ at which s_i = 1 [1]
  /// |M_t,i| / (f_i a_i): the centre of pressure's offset from the patch
  /// centre over the patch radius that the in-plane moment needs; a patch
  /// carries it only up to 1 (the pressure is compressive: its centre lies
  /// inside the patch) [1]
  double rolling_ratio = 0;
};
/// Derived from a sample's tangential force, spin moment, normal force and
/// penetration for contact.friction's μ and c (in p). Out of contact (f ≤ 0 or
/// a = 0) a contact that must carry anything has an infinite demand.
TORSIM_API FrictionDemand friction_demand(const Sample& s, int finger, const HandParams& p);

/// The generalized equations of motion, evaluated without allocation.
///
/// One evaluation runs named stages, each a job of its own file in
/// core/model/: the kinematics and contact geometry (kinematics.cpp of the
/// SDK, contact_geometry.cpp), what the contact models see
/// (contact_assembly.cpp: ContactState is filled there and nowhere else, and
/// the constraint matrix assembled there), the plugins' forces
/// (model_forces.cpp), the constraint solve (constraint_solve.cpp), the
/// state derivative and the sample (hand_system.cpp); the friction demand
/// of a sample is friction_demand.cpp's. The evaluations write the
/// workspace the HandSystem owns (the models' ContactState, the controller's
/// FingerSense, a derivative for samples): a HandSystem belongs to one run
/// on one thread, and its evaluations are not const.
class TORSIM_API HandSystem final {
 public:
  /// The hand with the contact models and the controller of `plugins`
  /// (those kinds must be set).
  HandSystem(const HandParams& p, const PluginSet& plugins);

  const StateLayout& layout() const { return layout_; }
  const HandParams& params() const { return p_; }
  int size() const { return layout_.size; }
  /// The components whose derivative is another component exactly: the
  /// joint angles (q̇₁, q̇₂ are the state's) and the cube's position (ẋ), for
  /// the implicit integrators' Newton systems (OdeProblem::kinematic_pairs).
  static std::span<const KinematicPair> kinematic_pairs();

  /// Fills y from a configuration at rest and records J_ωi(0) and Δr_i(0).
  void initial_state(const std::array<Vec3, 2>& q, const Vec3& x, const Eigen::Quaterniond& R,
                     Eigen::VectorXd& y);

  /// Sets the tangential model's states of y from the rolling force that
  /// holds the object at y under the setpoint sp (call after initial_state();
  /// nothing to do for `rolling`).
  void initial_tangential_state(const Setpoint& sp, Eigen::VectorXd& y);
  /// True when the tangential model is the rolling constraint.
  bool rolling() const { return rolling_; }
  /// Contact i's elastic constants at t = 0 (set by initial_state()).
  const ContactState::Elastic& elastic(int i) const {
    return contact_[static_cast<std::size_t>(i)].elastic;
  }

  // The hand is autonomous but for the task: the setpoint sp in force (the
  // schedule's, at the time of the evaluation: run/simulation.cpp) is an
  // argument of every evaluation, not a state of the system.
  /// dy = f(y; sp). No allocation.
  void derivative(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy);
  /// All derived quantities at y (λ, forces, energies, ‖Av‖, ...).
  void sample(const Setpoint& sp, const Eigen::VectorXd& y, Sample& s);
  /// What the contact models see at y (the test kit's recorded trajectory).
  void contact_states(const Setpoint& sp, const Eigen::VectorXd& y,
                      std::array<ContactState, 2>& c);
  /// Total energy E (kinetic + gravity + contact + controller potentials) [J].
  double energy(const Setpoint& sp, const Eigen::VectorXd& y);

  /// The switching functions of the tangential model's piecewise laws, both
  /// contacts (OdeProblem::switches(): contact i's law k is i · m + k for the
  /// model's m = TangentialModel::switches()); 0 for the rolling constraint.
  int switches() const { return kFingers * switches_per_contact_; }
  /// g at y (an evaluation of the hand, on the branches held).
  void switching(const Setpoint& sp, const Eigen::VectorXd& y, double* g);
  /// g of the last evaluation (derivative(), sample(), switching()).
  void last_switching(double* g) const;
  /// Holds the laws on these branches (OdeProblem::hold); an empty span
  /// releases them all (each law on its state's branch, as at the start).
  void hold(std::span<const signed char> branch);

  /// Pfaffian matrix A (4×12) and Ȧv at y (for tests and diagnostics).
  void constraints(const Eigen::VectorXd& y, Eigen::Matrix<double, 4, 12>& A,
                   Eigen::Vector4d& bias) const;
  /// The geometry of both contacts at y.
  void contacts(const Eigen::VectorXd& y, std::array<ContactGeometry, 2>& g) const;
  /// On the flat faces' path (a box): why a contact of g is no longer on its
  /// x face, "" while both are. The face is a bounded rectangle: the shape's
  /// nearest point to the fingertip centre, asked once per call (not in the
  /// right-hand side), must lie on it with the face's normal. A contact
  /// beyond an edge would touch the edge, which the paper's face geometry
  /// does not model. Always "" on the curved path (its edges give NaN
  /// curvature in the right-hand side).
  std::string off_face(const std::array<ContactGeometry, 2>& g) const;

  /// The first plugin output found not finite, from a finite state, since
  /// clear_non_finite(): which plugin, which output, which contact. An
  /// evaluation whose derivative is not finite from a finite state is
  /// repeated checking each output of each model (nothing is checked while
  /// the derivative is finite): the run names the culprit when the
  /// integrator then fails (simulation.cpp).
  struct NonFinite {
    std::optional<PluginKind> plugin;  ///< empty: none found
    int contact = -1;                  ///< contact (finger) index, −1: not per contact
    const char* output = "";
    double value = 0;
    bool found() const { return plugin.has_value(); }
  };
  const NonFinite& non_finite() const { return non_finite_; }
  void clear_non_finite() { non_finite_ = NonFinite{}; }
  /// "torsion plugin 'x' returned object_torque[0] = nan at contact 1"
  std::string describe(const NonFinite& n) const;

  /// What one evaluation computes, stage by stage (core/model/hand_eval.hpp).
  struct Eval;

 private:
  /// The evaluation at y: dy, and the sample if s; `as_rolling` solves λ as
  /// if the tangential model were the rolling constraint (its initial state).
  void evaluate(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy, Sample* s,
                bool as_rolling = false);
  /// The stages; Checking: record the first non-finite plugin output.
  template <bool Checking>
  void evaluate_stages(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& dy,
                       Sample* s, bool as_rolling, std::optional<PluginKind>& running);
  void stage_kinematics(const Eigen::VectorXd& y, Eval& e) const;
  void stage_contact_states(const Eval& e);
  template <bool Checking>
  void stage_model_forces(const Setpoint& sp, const Eigen::VectorXd& y, Eigen::VectorXd& d,
                          const Sample* s, Eval& e, std::optional<PluginKind>& running);
  void stage_constraint_solve(Eval& e) const;
  void stage_assembly(const Eval& e, Eigen::VectorXd& d) const;
  void stage_sample(const Setpoint& sp, const Eigen::VectorXd& y, const Eval& e, Sample& s) const;
  /// The compliant tangential model of contact i and the strain's relief.
  TangentialModel::Result evaluate_patch(int i, ContactState& c, StateIn zt,
                                         const Eigen::VectorXd& y, Eigen::VectorXd& d,
                                         std::optional<PluginKind>& running);
  /// The patch's elastic constants at the contact c (its penetration0) with
  /// the normal model's states zn (ContactState::Elastic).
  ContactState::Elastic elastic_constants(const ContactState& c, StateIn zn) const;
  /// Marks which plugin runs now (messages, and the fatal-signal handler's running_plugin()).
  void enter(std::optional<PluginKind>& running, PluginKind k) const;
  void leave(std::optional<PluginKind>& running) const;
  /// In a catch block: the exception again, as a PluginError (or
  /// OutOfMemoryError) naming `running` if a plugin was running, else as it was.
  [[noreturn]] void rethrow_naming(const std::optional<PluginKind>& running) const;

  HandParams p_;
  FingerInertia inertia_;
  PluginSet plugins_;
  std::shared_ptr<const Shape> shape_;
  const Shape* curved_ = nullptr;  ///< the shape, when the contact geometry is the curved one
  Vec3 inertia_body_;              ///< the object's principal moments Ī (object axes) [kg·m²]
  bool isotropic_ = true;          ///< Ī = ibar I₃ (a cube, a sphere): the scalar path
  double ibar_, inv_ibar_, inv_mass_;  ///< ibar (isotropic), 1/ibar, 1/m (from p_, fixed)
  std::shared_ptr<const NormalModel> normal_;
  std::shared_ptr<const TorsionModel> torsion_;
  std::shared_ptr<const TangentialModel> tangential_;
  std::shared_ptr<const Controller> controller_;
  bool rolling_ = true;
  int switches_per_contact_ = 0;
  std::array<std::array<double, kMaxSwitches>, 2> switching_{};  ///< the last evaluation's g
  StateLayout layout_;
  std::array<Mat3, 2> Jw0_{Mat3::Zero(), Mat3::Zero()};
  std::array<double, 2> dr0_{0, 0};
  // The workspace of the evaluations (no allocation per evaluation).
  Eigen::VectorXd scratch_;                ///< the derivative of sample() and energy()
  std::array<ContactState, 2> contact_;    ///< what the models see, per contact
  std::array<FingerSense, 2> sense_;       ///< what the controller sees, per finger
  NonFinite non_finite_;
};

/// The plugin this thread is calling inside a HandSystem ("torsion plugin
/// 'paper'"), or nullptr between calls: what a fatal-signal handler names.
/// Async-signal-safe to read.
TORSIM_API const char* running_plugin();

/// The virtual object position and attitude, Eq. (14).
inline Vec3 virtual_position(const Vec3& tip1, const Vec3& tip2) {
  return 0.5 * (tip1 + tip2);
}
TORSIM_API double virtual_attitude(const Vec3& tip1, const Vec3& tip2);

}  // namespace torsim
