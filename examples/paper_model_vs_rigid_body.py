"""What the errors in the paper's eq. (6) do: the same robot, both models, coupled arms.

Run: python examples/paper_model_vs_rigid_body.py
"""

import math

import siro

robot = siro.default_robot()
for model in ("rigid-body", "paper"):
    result = siro.simulate(robot, theta0=math.radians(2.5), arms="symmetric", model=model, duration=10.0)
    summary = result.summary()
    hit = summary["stop_hits"][0]
    print(f"{model:>10}: opening time {summary['opening_time_arm1']:.3f} s, "
          f"psi_dot {math.degrees(hit['psi_dot_before']):+.2f} -> {math.degrees(hit['psi_dot_after']):+.2f} deg/s "
          f"at the shoulder hit, max |psi| after {math.degrees(summary['peak_psi_after_opening']):.2f} deg")
