"""Offline evaluation: closed-loop runs in the built-in simulator, metrics and plots.

``runner`` drives sim.Simulator with the nodes' core objects (no ROS), ``metrics``
scores the runs, ``plots`` draws them; ``scripts/evaluate.py`` is the command line.
"""
