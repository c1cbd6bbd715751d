"""A design question: does a shorter cable or bouncier shoulders make the swing worse?

Run: python examples/design_change.py
"""

import math

import siro

base = siro.default_robot()
variants = {
    "default": base,
    "cable 2.5 m": base.replace(**{"cable.length": 2.5}),
    "restitution 0.3": base.replace(**{"contact.restitution": 0.3}),
    "release at 10 deg": base.replace(**{"arms.release_angle": 10.0}),
}
for name, robot in variants.items():
    result = siro.simulate(robot, theta0=math.radians(2.5), duration=10.0)
    peak = result.summary()["peak_psi_after_opening"]
    print(f"{name:>18}: max |psi| after opening {math.degrees(peak):6.2f} deg, "
          f"{sum(e.kind == 'stop_hit' for e in result.events)} impacts")
