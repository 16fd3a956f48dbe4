"""The batched loco-manipulation environment (SPEC 3-4)."""
