"""Planners, one subpackage a system: ``push``, ``multirobot``, ``pebble``."""
