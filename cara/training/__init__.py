"""cara.training"""
