"""The shared particle backend: thermostats, collision rules, the ring, Kadanoff and Bird
models, and the observables of the paper computed from particle states."""
from .base import Chunk, InelasticCollapse, ParticleModel
from .ring import Ring

__all__ = ["Chunk", "InelasticCollapse", "ParticleModel", "Ring"]
