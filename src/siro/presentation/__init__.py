"""Plots and figures. The only layer that imports matplotlib."""
