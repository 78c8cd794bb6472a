"""Scenes: a TOML file describes one run; the runner computes only what it asks for.

``scenes.run(scene)`` runs a scene given as a dict, TOML text or a path and returns the
result dict; ``scenes.write(result, DIR)`` writes ``result.json``, ``arrays.npz`` and PNGs.
"""
from .scene import Model, Scene, load, model, run, write
from .spec import Param, SceneError

__all__ = ["Model", "Param", "Scene", "SceneError", "load", "model", "run", "write"]
