"""The MDP of the loco-manipulation task: small managers and pure term functions."""
