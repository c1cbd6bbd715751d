"""The strategies that calm the swing, compared on issue 13's scenarios (``siro control``).

* :mod:`~siro.studies.control.cases` the scenarios and the robustness cases (one change at a time);
* :mod:`~siro.studies.control.metrics` what one run says: the swing, the actuators against their
  limits, the energy;
* :mod:`~siro.studies.control.goal` issue 13's goal judged from those numbers;
* :mod:`~siro.studies.control.study` every strategy designed, run and measured, in worker processes;
* :mod:`~siro.studies.control.figures` and :mod:`~siro.studies.control.report` the report.

SI units and radians throughout; degrees only in the report.
"""
