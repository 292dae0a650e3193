"""cara.hazards"""
