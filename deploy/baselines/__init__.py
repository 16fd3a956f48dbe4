"""Model-based controllers to compare the learned policy with (the paper's Table 3), torch-free: Pinocchio
kinematics (``kinematics``), damped least-squares arm IK (``arm_ik``) for the decoupled baseline, and a
whole-body differential IK (``wbik``) for the model-based whole-body baseline."""
