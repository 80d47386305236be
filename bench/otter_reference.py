"""Reference values of Fossen's own Otter (PythonVehicleSimulator `otter.py`) for
test/sim_node/test_otter_full.py: accelerations at random states and a 20 s response to
propeller inputs, computed by otter.py itself (none of its code is copied here).

Run: .venv/bin/python bench/otter_reference.py PATH/TO/PythonVehicleSimulator
     (a checkout: git clone https://github.com/cybergalactic/PythonVehicleSimulator)
Writes test/sim_node/otter_reference.json.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "test" / "sim_node" / "otter_reference.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkout", type=Path)
    args = parser.parse_args()
    sys.path.insert(0, str(args.checkout / "src"))
    from python_vehicle_simulator.lib.gnc import attitudeEuler
    from python_vehicle_simulator.vehicles.otter import otter

    rng = np.random.default_rng(2026)
    cases = []
    for _ in range(40):
        V_c, beta_c = float(rng.uniform(0, 0.5)), float(rng.uniform(-180, 180))
        vessel = otter("stepInput", 0, V_c, beta_c, 0)
        eta = np.concatenate([rng.normal(0, 5, 2), rng.normal(0, 0.02, 1),
                              rng.normal(0, 0.05, 2), rng.uniform(-np.pi, np.pi, 1)])
        nu = np.concatenate([rng.normal(1.0, 1.0, 1), rng.normal(0, 0.3, 1),
                             rng.normal(0, 0.05, 3), rng.normal(0, 0.3, 1)])
        n = rng.uniform(-90, 100, 2)  # propeller speeds [rad/s]
        n_cmd = rng.uniform(-90, 100, 2)
        nu1, _ = vessel.dynamics(eta.copy(), nu.copy(), n.copy(), n_cmd, 1.0)
        cases.append({"V_c": V_c, "beta_c_deg": beta_c, "eta": eta.tolist(),
                      "nu": nu.tolist(), "n": n.tolist(), "nu_dot": (nu1 - nu).tolist()})
    # Response: Euler at 0.01 s for 20 s, otter.py's own loop (dynamics then attitudeEuler).
    vessel = otter("stepInput", 0, 0.3, 30.0, 0)
    eta, nu, n = np.zeros(6), np.zeros(6), np.zeros(2)
    h, rows = 0.01, []
    for k in range(2001):
        t = k * h
        n_cmd = np.array([80.0, 60.0]) if t < 10 else np.array([40.0, 90.0])
        if k % 100 == 0:
            rows.append({"t": t, "eta": eta.tolist(), "nu": nu.tolist(), "n": n.tolist()})
        nu, n = vessel.dynamics(eta, nu, n, n_cmd, h)
        eta = attitudeEuler(eta, nu, h)
    OUT.write_text(json.dumps({"source": "cybergalactic/PythonVehicleSimulator otter.py",
                               "accelerations": cases,
                               "response": {"h": h, "V_c": 0.3, "beta_c_deg": 30.0,
                                            "n_cmd": [[80.0, 60.0], [40.0, 90.0]],
                                            "switch_s": 10.0, "rows": rows}}, indent=1))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
