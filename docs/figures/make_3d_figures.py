"""Regenerate the figures and numbers of docs/3d.md: python docs/figures/make_3d_figures.py (about 30 s)."""

from __future__ import annotations

import json
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import siro
from siro.description.body3d import body3d_from_dict
from siro.description.silo import default_silo, silo_from_dict
from siro.engines.mujoco import MujocoSettings, simulate_mujoco

HERE = pathlib.Path(__file__).parent
THETA0 = math.radians(2.5)
DURATION = 6.0


def cross_validation(robot, planar, run):
    t = planar.time
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for name, style in (("theta", "C0"), ("psi", "C1")):
        axes[0].plot(t, np.degrees(planar[name]), style, lw=2.5, alpha=0.5, label=f"{name}, planar engine")
        axes[0].plot(t, np.degrees(run.result[name]), style + "--", lw=1, label=f"{name}, MuJoCo")
    for name, style in (("alpha1", "C2"), ("alpha2", "C3")):
        axes[1].plot(t, np.degrees(planar[name]), style, lw=2.5, alpha=0.5, label=f"{name}, planar engine")
        axes[1].plot(t, np.degrees(run.result[name]), style + "--", lw=1, label=f"{name}, MuJoCo")
    for k, name in enumerate(("theta", "psi", "alpha1", "alpha2")):
        axes[2].semilogy(t, np.abs(np.degrees(run.result[name] - planar[name])) + 1e-9, lw=0.8, label=name)
    for event in planar.events:
        if event.kind == "stop_hit":
            for ax in axes:
                ax.axvline(event.time, color="0.6", lw=0.6, ls=":")
    axes[0].set_ylabel("angle (deg)")
    axes[1].set_ylabel("opening angle (deg)")
    axes[2].set_ylabel("|MuJoCo - planar| (deg)")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylim(1e-7, 1e-1)
    for ax in axes:
        ax.legend(fontsize=7, ncol=2)
    axes[0].set_title("Planar-equivalent MuJoCo model against the planar engine\n"
                      "(default robot, theta0 = 2.5 deg, dotted: stop hits)")
    fig.tight_layout()
    fig.savefig(HERE / "3d_cross_validation.png", dpi=110)
    plt.close(fig)


def stop_models(robot, planar):
    choices = {"MuJoCo default solref (0.02 s, 1)": MujocoSettings(stop_timeconst=0.02, stop_dampratio=1.0),
               "stiff, critically damped (2e-4 s, 1)": MujocoSettings(stop_dampratio=1.0),
               "stiff, overdamped (2e-4 s, 10): chosen": MujocoSettings()}
    fig, ax = plt.subplots(figsize=(8, 4.5))
    t = planar.time
    window = (t > 1.20) & (t < 1.60)
    ax.plot(t[window], np.degrees(planar["alpha1"][window]), "k", lw=3, alpha=0.4, label="planar engine (rigid, e = 0)")
    numbers = {}
    for label, settings in choices.items():
        run = simulate_mujoco(robot, theta0=THETA0, duration=1.6, sample_rate=10000, settings=settings)
        rt = run.result.time
        w = (rt > 1.20) & (rt < 1.60)
        ax.plot(rt[w], np.degrees(run.result["alpha1"][w]), lw=1, label=label)
        numbers[label] = math.degrees(run.state3d.arm_angle.max() - robot.arms.stop_angle)
    ax.set_ylim(95, 103.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("alpha1 (deg)")
    ax.set_title("Arm 1 reaching its shoulder (stop 100 deg) with three joint-limit stop models")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "3d_stop_models.png", dpi=110)
    plt.close(fig)
    return numbers


def effects(robot, planar, equivalent):
    wide = default_silo().to_dict()
    wide["cylinder"].update(diameter=6.0, height=25.0)
    wide = silo_from_dict(wide)
    cases = {  # (3-D description, silo): a 6 m silo, clear of the wall, unless stated
        "full robot, arm 1 in the swing plane": (body3d_from_dict({}, robot), wide),
        "full robot, arms at 90/210/330 deg": (body3d_from_dict({"arms3d": {"azimuth": 90.0}}, robot), wide),
        "full robot, 4 m silo, theta0 = 6 deg": (body3d_from_dict({}, robot), default_silo()),
    }
    runs = {}
    for label, (body, silo) in cases.items():
        theta0 = math.radians(6.0) if "4 m" in label else THETA0
        runs[label] = simulate_mujoco(robot, body, theta0=theta0, duration=DURATION, sample_rate=500, silo=silo)
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(planar.time, np.degrees(planar["psi"]), "k", lw=2, alpha=0.4, label="planar engine")
    for label, run in runs.items():
        axes[0].plot(run.result.time, np.degrees(run.result["psi"]), lw=1, label=label)
        axes[1].plot(run.result.time, np.degrees(run.result["theta"]), lw=1, label=label)
        axes[2].plot(run.state3d.time, np.degrees(run.state3d.psi_out), lw=1, label=label)
    axes[1].plot(planar.time, np.degrees(planar["theta"]), "k", lw=2, alpha=0.4, label="planar engine")
    axes[0].set_ylabel("psi, top platform tilt (deg)")
    axes[1].set_ylabel("theta, cable angle (deg)")
    axes[2].set_ylabel("psi_out, tilt out of the plane (deg)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.legend(fontsize=7)
    axes[0].set_title("Where the 3-D robot departs from the planar model (theta0 = 2.5 deg unless stated)")
    fig.tight_layout()
    fig.savefig(HERE / "3d_effects.png", dpi=110)
    plt.close(fig)
    summary = {}
    for label, run in runs.items():
        opened = max(t for t in run.result.opening_times().values() if t is not None)
        after = run.result.time >= opened
        summary[label] = {
            "opening_times": run.result.opening_times(),
            "max_abs_psi_after_deg": math.degrees(np.abs(run.result["psi"][after]).max()),
            "max_abs_theta_after_deg": math.degrees(np.abs(run.result["theta"][after]).max()),
            "max_abs_psi_out_deg": math.degrees(np.abs(run.state3d.psi_out).max()),
            "max_top_arm_spread_deg": math.degrees(np.ptp(run.state3d.arm_angle[:, :3], axis=1).max()),
            "peak_cable_tension_N": float(run.state3d.cable_tension.max()),
            "max_stretch_m": float(run.state3d.cable_stretch.max()),
        }
    return summary


def main() -> None:
    robot = siro.default_robot()
    planar = siro.simulate(robot, theta0=THETA0, duration=DURATION)
    equivalent = simulate_mujoco(robot, theta0=THETA0, duration=DURATION)
    cross_validation(robot, planar, equivalent)
    numbers = {
        "differences_deg": {t: np.degrees(np.abs(equivalent.result.states[int(t * 1000)] - planar.states[int(t * 1000)])).tolist()
                            for t in (1, 3, 6)},
        "opening_times": {"planar": planar.opening_times(), "mujoco": equivalent.result.opening_times()},
        "overshoot_deg": math.degrees(equivalent.state3d.arm_angle.max() - robot.arms.stop_angle),
        "max_stretch_m": float(equivalent.state3d.cable_stretch.max()),
        "planar_max_abs_psi_after_deg": math.degrees(planar.summary()["peak_psi_after_opening"]),
        "planar_max_abs_theta_after_deg": math.degrees(planar.summary()["peak_theta_after_opening"]),
        "stop_models_overshoot_deg": stop_models(robot, planar),
        "effects": effects(robot, planar, equivalent),
    }
    (HERE / "3d_numbers.json").write_text(json.dumps(numbers, indent=1, default=float))
    print(json.dumps(numbers, indent=1, default=float))


if __name__ == "__main__":
    main()
