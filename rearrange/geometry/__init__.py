"""Worlds and their validity checks: no search in here (nothing here imports ``solver``)."""
