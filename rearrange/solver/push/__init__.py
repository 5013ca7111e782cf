"""solver/push"""
