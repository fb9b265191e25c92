"""Tuning on equal terms: every controller type HPSO-tuned in the cascade (pure)."""
