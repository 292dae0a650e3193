"""cara.robots"""
