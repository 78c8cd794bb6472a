"""The shared particle backend: thermostats, collision rules, the ring, Kadanoff and Bird
models, and the observables of the paper computed from particle states."""
from .base import Chunk, InelasticCollapse, ParticleModel
from .bird import Bird
from .kadanoff import Kadanoff
from .ring import Ring

__all__ = ["Bird", "Chunk", "InelasticCollapse", "Kadanoff", "ParticleModel", "Ring"]
