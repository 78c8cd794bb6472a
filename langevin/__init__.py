"""The shared particle backend: thermostats, collision rules, the ring, Kadanoff and Bird
models, the event-driven inelastic hard disks and spheres, the observables of the paper
computed from particle states, and the exact Boltzmann-limit law of the driven Maxwell gas
they are measured against."""
from .base import Chunk, InelasticCollapse, ParticleModel
from .bird import Bird
from .boltzmann import stationary_pdf
from .hard_spheres import HardSpheres
from .kadanoff import Kadanoff
from .ring import Ring

__all__ = ["Bird", "Chunk", "HardSpheres", "InelasticCollapse", "Kadanoff", "ParticleModel", "Ring", "stationary_pdf"]
