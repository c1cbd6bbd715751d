"""Plan the default robot in the default silo, then ask what the friction of the wall changes.

Run: python examples/plan_default.py   (writes the report to plan_default/report.html)
"""

import siro
from siro.description.body3d import default_body3d
from siro.description.silo import default_silo, silo_from_dict
from siro.studies.operation import make_plan
from siro.studies.operation.holding import holding
from siro.studies.operation.layout import layout_of
from siro.studies.operation.report import quantity, write_report

robot = siro.default_robot()
body = default_body3d(robot)
plan = make_plan(default_silo(), robot, body)
for check in plan.checks:
    print(f"{'pass' if check.passed else 'FAIL'}  {check.name}: margin {quantity(check.margin, check.unit)}")
print(f"cleaning time {plan.cleaning_time / 60:.1f} min, {plan.coverage.fraction:.1%} of the wall cleaned")
print("wrote", write_report(plan, "plan_default"))

# A dustier wall: how hard must each ball screw push for one platform to hold the robot?
layout = layout_of(robot, body)
for friction in (0.5, 0.3, 0.2):
    data = default_silo().to_dict()
    data["cylinder"]["wall_friction"] = friction
    hold = holding(layout, silo_from_dict(data), safety=2.0)
    print(f"friction {friction}: each ball screw must push {hold.push_force:.0f} N of {hold.available_force:.0f} N"
          + (" (the arch locks by itself)" if hold.self_locking else "")
          + ("" if hold.possible else ": holding is impossible"))
