"""cara.envs"""
