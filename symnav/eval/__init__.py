"""Evaluation: runs, metrics, figures, the report, and the critic's invariance analysis (``invariance``)."""
