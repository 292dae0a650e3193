"""cara.access"""
