"""Balls-in-boxes models of clustering (paper section IV)."""
