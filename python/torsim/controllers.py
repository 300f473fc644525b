"""Controllers written in Python, for prototyping (torsim.run(..., controller=...)).

PaperController is a line-by-line port of the C++ plugin `paper`
(plugins/controller/paper_law/paper_controller.cpp): Tahara et al., Eqs. (14)-(17),
from joint data only. It reproduces the plugin's run to round-off (tested), so
it is a starting point for a new controller idea: copy it, change the law,
run it, and port it to C++ when it works (a Python call costs ~100x the C++
one: docs/python.md).

A controller receives, at every evaluation of the right-hand side,
  fingers   (FingerSense, FingerSense): q, qdot, tip, tip_velocity, J0, J_omega
  setpoint  Setpoint: position, attitude, torsion, grasp_force and their rates
  object    ObjectSense or None (only with uses_object_sensing = True)
and returns a ControllerResult(u, potential, dissipation, potential_rate):
u the joint torques (2, 3) [N m], and for the energy audit its potential V
[J], the power its damping absorbs [W] and dV/dt through the setpoints [W].
"""
import math

import numpy as np

from ._torsim import ControllerResult

# Table I of the paper (the plugin's defaults).
PAPER_GAINS = dict(kp_x=200.0, kp_y=200.0, kv_x=200.0, kv_y=200.0, kp_theta=10.0,
                   kp_alpha=0.1, c_1=0.1e-2, c_2=0.1e-2, c_3=2.0e-2)


class PaperController:
    """Eqs. (14)-(17) with the gradient form of u_theta (docs/model.md §5)."""

    uses_object_sensing = False

    def __init__(self, **gains):
        g = {**PAPER_GAINS, **gains}
        unknown = set(gains) - set(PAPER_GAINS)
        if unknown:
            raise TypeError(f"PaperController: unknown gains {sorted(unknown)}")
        self.kp = np.array([g["kp_x"], g["kp_y"], 0.0])
        self.kv = np.array([g["kv_x"], g["kv_y"], 0.0])
        self.c = np.array([g["c_1"], g["c_2"], g["c_3"]])
        self.kp_theta = g["kp_theta"]
        self.kp_alpha = g["kp_alpha"]

    def evaluate(self, fingers, sp, obj):
        f1, f2 = fingers
        tip1, tip2 = f1.tip, f2.tip
        dx0 = tip1 - tip2                                   # Delta x_0, Eq. (16)
        length = math.sqrt(dx0 @ dx0)
        d = -dx0                                            # x_02 - x_01
        xt = 0.5 * (tip1 + tip2)                            # Eq. (14)
        xt_dot = 0.5 * (f1.tip_velocity + f2.tip_velocity)
        theta = math.atan2(d[1], d[0])
        dtheta = theta - sp.attitude
        dxt = xt - sp.position
        dtheta_dx2 = np.array([-d[1], d[0], 0.0]) / (length * length)
        pos_force = self.kp * dxt + self.kv * xt_dot
        u = np.empty((2, 3))
        dissipation = potential = potential_rate = 0.0
        for i, f in enumerate(fingers):
            sign = -1.0 if i == 0 else 1.0                  # (-1)^i
            grad_theta = sign * dtheta_dx2
            tip_force = (sign * sp.grasp_force / length * dx0   # u_si
                         - pos_force                            # u_x~i
                         - self.kp_theta * dtheta * grad_theta)  # u_theta~i
            ui = f.J0.T @ tip_force
            dq3 = f.q[2] - sp.torsion[i]
            ui[2] -= self.kp_alpha * dq3                    # u_alpha_i
            qdot = f.qdot
            ui -= self.c * qdot                             # -C_i qdot_i, Eq. (17)
            u[i] = ui
            dissipation += qdot @ (self.c * qdot)
            potential += 0.5 * self.kp_alpha * dq3 * dq3
            potential_rate -= self.kp_alpha * dq3 * sp.torsion_rate[i]
        potential += sp.grasp_force * length
        potential_rate += length * sp.grasp_force_rate
        potential += dxt @ (self.kp * dxt) + 0.5 * self.kp_theta * dtheta * dtheta
        dissipation += 2 * (xt_dot @ (self.kv * xt_dot))
        potential_rate += (-2 * (dxt @ (self.kp * sp.position_rate))
                           - self.kp_theta * dtheta * sp.attitude_rate)
        return ControllerResult(u, potential, dissipation, potential_rate)
