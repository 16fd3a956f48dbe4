"""Whole-body end-effector twist tracking with multi-critic PPO (rsl-rl + MuJoCo)."""

from setuptools import find_packages, setup

setup(
    name="multicritic-twist-tracking",
    version="0.1.0",
    description="Multi-critic PPO for whole-body EE twist tracking of a quadruped with an arm (rsl-rl, MuJoCo)",
    long_description=open("README.md").read(),
    long_description_content_type="text/markdown",
    python_requires=">=3.10",
    # every package the code imports; train.py / play.py are modules too (python -m play, python -m train)
    packages=find_packages(include=["robots", "envs", "envs.*", "cfg", "multicritic_ppo", "multicritic_ppo.*",
                                    "deploy", "deploy.*", "evaluation", "training"]),
    py_modules=["train", "play"],
    package_data={"robots": ["*.xml"], "cfg": ["*.yaml"]},
    # Exact pins (==) for the libraries this code subclasses or binds to: a new release of one of them can
    # change an API we override (rsl-rl) or the physics (mujoco, mujoco-warp, warp-lang); upgrade one at a
    # time, as the README's "Dependencies" says. Compatible ranges for the rest; constraints.txt pins the
    # whole tested set for the README install and CI.
    install_requires=[
        "torch>=2.6",
        "rsl-rl-lib==6.1.0",
        "tensordict>=0.10",  # imported directly (observation dicts); rsl-rl's own dependency
        "mujoco==4.1.0",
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
        "test": ["pytest>=7.4", "scipy>=1.11", "mujoco-warp==4.0.0", "warp-lang==1.20.1"],
        "warp": ["mujoco-warp==4.0.0", "warp-lang==1.20.1"],
    },
)
