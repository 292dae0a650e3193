"""cara.report"""
