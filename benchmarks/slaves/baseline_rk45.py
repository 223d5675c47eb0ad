"""Baseline slave for benchmarks/bench_fmu.py: the same gear equation, solve_ivp(RK45) in do_step.

A straightforward PythonFMU implementation: inputs and outputs like the gear-mesh FMU, coefficients
interpolated with numpy, and each communication step integrated by scipy's RK45 (rtol 1e-8) with
the dead zone evaluated inside the right-hand side (no event location).
"""

import json
import math
import os

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from scipy.integrate import solve_ivp


class BaselineMesh(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, "tables.json"), encoding="utf-8") as fh:
            d = json.load(fh)
        self.grid = np.array(d["torque"])
        self.mean = np.array(d["etc"]["mean"])
        self.cos = np.array(d["etc"]["cos"])[:, :4]
        self.sin = np.array(d["etc"]["sin"])[:, :4]
        self.ute = [np.array(d["etc"]["ute_mean"]), np.array(d["etc"]["ute_cos"])[:, :4], np.array(d["etc"]["ute_sin"])[:, :4]]
        self.me, self.rbp, self.rbg, self.zg = d["equivalent_mass"], d["base_radius_pinion"], d["base_radius_gear"], d["teeth_gear"]
        self.b, self.zeta = d["half_backlash"], d["damping_ratio"]
        self.pinion_torque, self.gear_speed = 170.0, 100.0
        self.y = np.array([self.b + 170.0 / self.rbp / self.mean[-1], 0.0])
        self.x = 0.0
        self.dte = float(self.y[0])
        self.mesh_force = 0.0
        self.gear_torque = 0.0
        self.pinion_speed = 100.0
        self.dte_rate = 0.0
        self.mesh_stiffness = 0.0
        self.contact_state = 1.0
        self.mesh_frequency = 0.0
        I, O, C = Fmi2Causality.input, Fmi2Causality.output, Fmi2Variability.continuous
        self.register_variable(Real("pinion_torque", causality=I, variability=C))
        self.register_variable(Real("gear_speed", causality=I, variability=C))
        for name in ("pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force", "mesh_stiffness", "contact_state", "mesh_frequency"):
            self.register_variable(Real(name, causality=O, variability=C, initial=Fmi2Initial.exact))

    def do_step(self, t, h):
        T, w = self.pinion_torque, self.gear_speed
        k0 = np.interp(abs(T), self.grid, self.mean)
        a = np.array([np.interp(abs(T), self.grid, self.cos[:, i]) for i in range(4)])
        s = np.array([np.interp(abs(T), self.grid, self.sin[:, i]) for i in range(4)])
        e0 = np.interp(abs(T), self.grid, self.ute[0])
        ea = np.array([np.interp(abs(T), self.grid, self.ute[1][:, i]) for i in range(4)])
        es = np.array([np.interp(abs(T), self.grid, self.ute[2][:, i]) for i in range(4)])
        c = 2 * self.zeta * math.sqrt(self.me * k0)
        load, rate, b, x0, n = T / self.rbp, self.zg * w, self.b, self.x, np.arange(1, 5)

        def relative(x, q, v):
            """(q - epsilon, q' - epsilon', K_m) at the phase x: the same equation as the FMU."""
            cs, sn = np.cos(n * x), np.sin(n * x)
            return (q - (e0 + np.dot(ea, cs) + np.dot(es, sn)), v - rate * np.dot(n, es * cs - ea * sn),
                    k0 + np.dot(a, cs) + np.dot(s, sn))

        def rhs(tau, y):
            u, wr, k = relative(x0 + rate * (tau - t), *y)
            nq = u - b if u > b else (u + b if u < -b else 0.0)
            return [y[1], (load - c * wr - k * nq) / self.me]

        sol = solve_ivp(rhs, (t, t + h), self.y, method="RK45", rtol=1e-8, atol=[1e-15, 1e-11])
        self.y = sol.y[:, -1]
        self.x = x0 + rate * h
        q, v = self.y
        u, wr, k = relative(self.x, q, v)
        nq = u - b if u > b else (u + b if u < -b else 0.0)
        self.dte, self.dte_rate, self.mesh_stiffness = float(q), float(v), float(k)
        self.mesh_force = float(k * nq + c * wr)
        self.gear_torque = self.rbg * self.mesh_force
        self.pinion_speed = (self.rbg * w + v) / self.rbp
        self.contact_state = 1.0 if u > b else (-1.0 if u < -b else 0.0)
        self.mesh_frequency = self.zg * w / (2 * math.pi)
        return True
