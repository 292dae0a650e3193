"""cara.measures"""
