"""solver/multirobot"""
