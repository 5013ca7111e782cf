"""Figures and animations (matplotlib, imported only when drawing)."""
