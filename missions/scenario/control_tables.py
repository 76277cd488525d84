"""The schema tables of ``[control]`` (shape control; in an ``[orbit]`` scene, control in
flight) and its subtables ``[control.gains]`` and ``[control.pointing]`` (docs/control.md,
docs/scenario_format.md is generated from them).  Split from :mod:`missions.scenario.tables`,
which puts them into the whole file's table.
"""

from __future__ import annotations

from missions.scenario.fields import REQUIRED, Choice, Field, Integer, IntList, Quantity, Table, Vector
from structure.control.pointing import POINTING_TARGETS
from structure.control.shape_control import CONTROL_LAWS

GAINS = Table("control.gains", {
    "kp": Field(Quantity("dimensionless"), 0.5, "proportional gain K_p of Eq. 3-46"),
    "ki": Field(Quantity("time", 0, exclusive=True), 0.5,
                "integral gain K_i of Eq. 3-46: the integral time T_i (see docs/control.md)"),
    "kd": Field(Quantity("time", 0), 0.1,
                "derivative gain K_d of Eq. 3-46: the derivative time T_d"),
})

POINTING = Table("control.pointing", {
    "bus_nodes": Field(IntList(minimum=0), REQUIRED,
                       "node ids of the rigid bus that carries the reaction wheels (3 or more, "
                       "not on one line)"),
    "target": Field(Choice(*POINTING_TARGETS), "sun",
                    "what the dish axis points at: the Sun, or the primary's sub-spacecraft "
                    "surface point (nadir)"),
    "natural_frequency": Field(Quantity("rate", 0, exclusive=True), "0.02 / s",
                               "closed-loop natural frequency ω_n of the MRP feedback [rad/s]"),
    "damping": Field(Quantity("dimensionless", 0, exclusive=True), 1.0,
                     "closed-loop damping ratio ζ of the MRP feedback"),
    "torque_limit": Field(Quantity("torque", 0, exclusive=True), None,
                          "largest wheel torque; default none"),
    "momentum_limit": Field(Quantity("angular_momentum", 0, exclusive=True), None,
                            "largest stored wheel momentum; default none"),
    "period": Field(Quantity("time", 0, exclusive=True), "1 s",
                    "period of the wheel commands (held between them)"),
    "axis": Field(Vector("dimensionless", 3), [0.0, 0.0, 1.0],
                  "the dish axis in the lattice's body frame"),
})

CONTROL = Table("control", {
    "target": Field(Choice("sphere", "paraboloid"), REQUIRED, "target surface"),
    "radius": Field(Quantity("length", 0, exclusive=True), None, "sphere radius (sphere only)"),
    "focal_length": Field(Quantity("length", 0, exclusive=True), None,
                          "focal length f (paraboloid only)"),
    "gains": Field(GAINS, {}, "PID gains"),
    "period": Field(Quantity("time", 0, exclusive=True), None,
                    "control period τ; required with settle = \"dynamic\"; default 1 s "
                    "with settle = \"static\""),
    "cycles": Field(Integer(minimum=1), REQUIRED, "number of control cycles"),
    "settle": Field(Choice("static", "dynamic"), "static",
                    "settle each cycle by a static solve, or by running the dynamics for a period"),
    "law": Field(Choice(*CONTROL_LAWS), CONTROL_LAWS[0], "control law (docs/control.md)"),
    "receiver_radius": Field(Quantity("length", 0, exclusive=True), "10 cm",
                             "radius of the receiver disc at the focus, for focus_power in flight"),
    "pointing": Field(POINTING, None, "reaction-wheel pointing of the dish in an [orbit] flight"),
})
