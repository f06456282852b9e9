"""Geometry shared by every step: the two orthographic cameras, curves, edges and rasterisation."""
