"""cara.verify"""
