"""Figures of a run: the paper's three (trajectory, errors, estimates), heading, commands."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display on a boat or in CI
import matplotlib.pyplot as plt  # noqa: E402

from heol_usv_ros.tools.metrics import RunLog  # noqa: E402


def write_figures(log: RunLog, out: Path, title: str) -> list[Path]:
    """Write trajectory.png, errors.png, estimates.png, heading.png, commands.png to `out`."""
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    def save(fig, name):
        fig.suptitle(title)
        fig.tight_layout()
        path = out / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    fig, ax = plt.subplots(figsize=(6, 5.5))
    ax.plot(log.reference.real, log.reference.imag, "k", lw=1.2, label="reference")
    ax.plot(log.position.real, log.position.imag, "C0", lw=1.0, label="vessel")
    ax.plot(log.position.real[0], log.position.imag[0], "C0o", ms=4)
    ax.set(xlabel="x [m] (east)", ylabel="y [m] (north)", aspect="equal")
    ax.legend()
    ax.grid(True, alpha=0.3)
    save(fig, "trajectory.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(log.t, log.error.real, "C0", label="$e_x$")
    ax.plot(log.t, log.error.imag, "C1", label="$e_y$")
    ax.set(xlabel="t [s]", ylabel="error [m]")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.legend()
    ax.grid(True, alpha=0.3)
    save(fig, "errors.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(log.t, log.disturbance.real, "k--", lw=1.0, label="true $x$")
    ax.plot(log.t, log.disturbance.imag, "k:", lw=1.2, label="true $y$")
    ax.plot(log.t, log.F_hat.real, "C0", lw=0.8, label=r"$\widehat F_x$")
    ax.plot(log.t, log.F_hat.imag, "C1", lw=0.8, label=r"$\widehat F_y$")
    ax.set(xlabel="t [s]", ylabel="disturbance [m/s²]")
    ax.legend(ncol=2)
    ax.grid(True, alpha=0.3)
    save(fig, "estimates.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(log.t, log.psi_ref, "k", lw=1.0, label=r"$\psi^*$ (unwrapped)")
    ax.plot(log.t, log.psi, "C0", lw=0.8, label=r"$\psi$")
    ax.set(xlabel="t [s]", ylabel="heading [rad]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    save(fig, "heading.png")

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a1.plot(log.t, log.tau_u, "C0", lw=0.8)
    a1.set(ylabel=r"$\tau_u^*$ [N]")
    a2.plot(log.t, log.tau_r, "C3", lw=0.8)
    a2.set(xlabel="t [s]", ylabel=r"$\tau_r$ [N·m]")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    save(fig, "commands.png")
    return paths
