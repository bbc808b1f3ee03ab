"""Offline evaluation: closed-loop runs in the built-in simulator, metrics and plots.

``runner`` drives sim.Simulator with the nodes' core objects (no ROS): a scenario of
``scenarios``, the perception of ``wiring``, the event loop of ``loop``; ``metrics``
scores the runs, ``plots`` draws them; ``scripts/evaluate.py`` is the command line.
"""
