"""Figures: matplotlib, written as PNG and SVG."""
