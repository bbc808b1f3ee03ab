"""Where the tests find the repository (the one place that computes it from this file)."""
import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
