"""Vessel simulator: the 3-DOF model of SPEC §2 with wind, current, noise and limits."""
