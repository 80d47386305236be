"""Offline tools: the `heol-usv` command, simulate, run, compare, replay, bags, plots, docs."""
