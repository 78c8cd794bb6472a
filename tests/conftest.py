"""Test configuration: hypothesis without per-example deadlines (the first example of a
property compiles numba kernels, which no deadline should count), derandomised so that
every run draws the same examples."""
from hypothesis import settings

settings.register_profile("granular", deadline=None, derandomize=True, print_blob=True)
settings.load_profile("granular")
