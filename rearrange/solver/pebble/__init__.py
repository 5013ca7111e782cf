"""solver/pebble"""
