"""cara.layout"""
