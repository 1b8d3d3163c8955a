"""Reproducing the paper's experiments: `symnav reproduce` and its one-page report."""
