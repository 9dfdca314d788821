"""Figures. Every function here returns a :class:`matplotlib.figure.Figure` built from a real
computation; nothing is drawn from stored pictures. The shared look lives in :mod:`.style`."""
