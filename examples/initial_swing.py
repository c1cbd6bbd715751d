"""How the initial cable swing changes the unfolding (the paper's Figs 4 and 5).

Run: python examples/initial_swing.py  (writes out/swing_*.png)
"""

import math
import pathlib

import siro

robot = siro.default_robot()
out = pathlib.Path("out")
for theta0_deg in (0.4, 2.5):
    result = siro.simulate(robot, theta0=math.radians(theta0_deg), psi0=0.0, duration=10.0)
    summary = result.summary()
    openings = ", ".join(f"arm{arm} {summary[f'opening_time_arm{arm}']:.3f} s" for arm in (1, 2))
    print(f"theta0 = {theta0_deg} deg: opening {openings}; "
          f"max |psi| after opening {math.degrees(summary['peak_psi_after_opening']):.2f} deg")
    result.plot(out / f"swing_{theta0_deg}.png")
