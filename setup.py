"""Whole-body end-effector twist tracking with multi-critic PPO (rsl-rl + MuJoCo)."""

from setuptools import find_packages, setup

setup(
    name="multicritic-twist-tracking",
    version="0.1.0",
    description="Multi-critic PPO for whole-body EE twist tracking of a quadruped with an arm (rsl-rl, MuJoCo)",
    long_description=open("README.md").read(),
    long_description_content_type="text/markdown",
    python_requires=">=3.10",
    packages=find_packages(include=["robots", "envs", "envs.*", "cfg", "multicritic_ppo", "multicritic_ppo.*"]),
    package_data={"robots": ["*.xml"], "cfg": ["*.yaml"]},
    install_requires=[
        "torch>=2.6",
        "rsl-rl-lib>=5.5.1,<5.6",
        "mujoco>=4.0.1",
        "gymnasium>=1.0",
        "pin>=3.4",
        "numpy>=1.26",
        "pyyaml>=6.0",
        "tensorboard>=2.15",
        "onnx>=1.16",
        "onnxruntime>=1.18",
        "matplotlib>=3.8",
        "imageio>=2.34",
        "imageio-ffmpeg>=0.5",  # the mp4 encoder imageio needs for play.py --video
    ],
    extras_require={
        # the tests include the MuJoCo Warp parity tests (on Warp's CPU device)
        "test": ["pytest>=7.4", "scipy>=1.11", "mujoco-warp>=4.0", "warp-lang>=1.15"],
        "warp": ["mujoco-warp>=4.0", "warp-lang>=1.15"],
    },
)
