"""Python package of visual_servoing_tesse, installed by catkin_python_setup()."""
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=[
        "visual_servoing_tesse",
        "visual_servoing_tesse.vision",
        "visual_servoing_tesse.geometry",
        "visual_servoing_tesse.control",
        "visual_servoing_tesse.sim",
        "visual_servoing_tesse.evaluation",
        "visual_servoing_tesse.dashboard",
        "visual_servoing_tesse.ros",
    ],
    package_dir={"": "src"},
    package_data={"visual_servoing_tesse.dashboard": ["web/*.html", "web/*.js", "web/*.css",
                                                      "web/vendor/*"]},
))
