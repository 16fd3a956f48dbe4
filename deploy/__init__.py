"""Torch-free deployment: numpy maths, evaluation paths, observation building and the ONNX control loop."""
