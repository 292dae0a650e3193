"""cara.scenarios"""
