"""The one definition of a fall, for every evaluation: the env suites (``play.py``), the torch-free deployment
loop (``play.py --onnx``) and the diagnostics (``scripts/diagnose_policy.py``).

    fall = torso-ground contact (force > CONTACT_FORCE) | |roll| > MAX_TILT | |pitch| > MAX_TILT
           | torso height above the ground < MIN_HEIGHT

Fixed numbers, independent of the training curriculum (whose torso-height termination ramps), so the
tables of two policies, or of the env and the deploy loop, count the same events. They equal the final
training terminations (docs/design.md, "Terminations"). The function works elementwise on numpy arrays,
torch tensors and floats alike.
"""

from __future__ import annotations

MIN_HEIGHT = 0.25  # [m] torso above the ground
MAX_TILT = 1.0  # [rad] |roll| or |pitch|
CONTACT_FORCE = 1.0  # [N] a torso contact counts above this force norm


def is_fall(height, roll, pitch, torso_contact_force):
    """True where the robot fell (elementwise)."""
    return ((height < MIN_HEIGHT) | (abs(roll) > MAX_TILT) | (abs(pitch) > MAX_TILT)
            | (torso_contact_force > CONTACT_FORCE))


def env_overrides() -> list[str]:
    """Dotted config overrides that make an env's terminations exactly this definition (no curriculum ramp)."""
    return ["env.terminations.torso_contact=true", f"env.terminations.max_roll_pitch={MAX_TILT}",
            f"env.terminations.min_base_height={MIN_HEIGHT}", f"env.terminations.contact_force={CONTACT_FORCE}",
            "env.curriculum.min_base_height_start=null"]
