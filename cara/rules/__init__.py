"""cara.rules"""
