# The paper scenario: Tahara, Maruta & Yamamoto, Table I and Figs. 4-5,
# with the choices of ../docs/model.md §6. Units in comments (SI).
hand:
  link_lengths: [0.070, 0.030, 0.024]   # l_i1, l_i2, l_i3 [m]
  link_masses: [0.31, 0.31, 0.14]       # m_i1, m_i2, m_i3 [kg]
  fingertip_radius: 0.015               # r_i [m]
  bases: [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]   # b_1, b_2 [m] (not in the paper; docs/model.md §1)
object:
  mass: 0.0021        # [kg]
  shape:              # a cube of edge 0.048 m, W_1 = W_2 = 0.024 (object.size: 0.048 says the same)
    plugin: box
    params: {x: 0.048, y: 0.048, z: 0.048}   # [m]
  gravity: 9.81       # [m/s^2], acts on the object only
scenario:
  object_position: [0.050, 0.085, 0.0]   # x(0) [m], object at rest, R = I
  initial: ik          # tips placed by inverse kinematics at y = 0.085, pressed in by the
                       # equilibrium penetration sqrt(f_d/k_f) = 1.581 mm (docs/model.md §6)
  joints: [[2.13, -1.64, 0.0], [1.01, 1.64, 0.0]]   # Table I q_1, q_2 [rad]: elbow branch, q_i3(0)
  initial_penetration: equilibrium   # or a value [m]
task:
  grasp_force: 0.5     # f_d [N]
  schedule:            # setpoint changes (the paper gives none; docs/model.md §6); steps
    - {t: 1.0, position_offset: [0.005, 0.010, 0.0]}   # x_d = x~(0) + offset [m]
    - {t: 3.0, attitude: 0.1}                          # theta_d [rad]
    - {t: 5.0, torsion: [0.7853981633974483, -0.7853981633974483]}   # q_13d, q_23d = +-pi/4 [rad]
    - {t: 7.0, torsion: [-0.7853981633974483, 0.7853981633974483]}
contact:
  normal:
    plugin: lumped-quadratic     # Eq. (8)
    params:
      k_f: 2.0e5                 # [N/m^2]
      c_b: 1000                  # b_f = 1000 pi (2 r dr - dr^2) [N s/m^3 x m^2]
  torsion:
    plugin: paper                # Eqs. (9)-(13) as printed
    params:
      k_omega: 100               # area-scaled: k_w = 100 pi (2 r dr0 - dr0^2) = 0.0141 N m/rad
      k_omega_scaling: area-scaled   # docs/model.md §3 (literal: configs/paper-literal.yaml)
      area: frozen               # contact area at dr(0)
      b_omega: 30                # b_w = 30 pi (2 r dr - dr^2) [N m s/rad per m^2]
  stabilization: 1000            # gamma [1/s]: d/dt(A v) = -gamma A v
controller:
  plugin: paper                  # Eqs. (14)-(17), u_theta in gradient form (docs/model.md §5)
  params:
    kp_x: 200                    # K_px = diag(200, 200, 0) [N/m]
    kp_y: 200
    kv_x: 200                    # K_vx = diag(200, 200, 0) [N s/m]
    kv_y: 200
    kp_theta: 10                 # K_ptheta [N m/rad]
    kp_alpha: 0.1                # K_palpha = diag(0, 0, 0.1) [N m/rad]
    c_1: 0.001                   # C_i = diag(0.1, 0.1, 2.0) x 1e-2 [N m s/rad]
    c_2: 0.001
    c_3: 0.02
integrator:          # the fast default (README: which integrator); the
  plugin: radau5     # reference-quality dopri5 at 1e-8: paper-reference.yaml
  params:
    rtol: 1.0e-6
    atol: 1.0e-9
t_end: 10.0          # [s]
output:
  dt: 0.001          # output grid [s]
