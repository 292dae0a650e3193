"""cara.risk"""
