"""Spatial observables of the particle models (paper sections II and III), for positions
of shape (N,) (the ring) or (N, d) (the Bird process) on a torus of side L.

Two layers, every name re-exported here:

* :mod:`granukin.langevin.spatial.measures`, pure functions of one configuration: C(R)
  (:func:`correlation_integral`, eq. co_fun on ordered pairs i != j, minimum image) and the
  correlation dimension d2 (:func:`fit_d2`); box occupancies (:func:`box_counts`), the
  entropy h_M (:func:`entropy_h`) and its homogeneous value (:func:`entropy_uniform`: H_M* =
  64.16 for N = 200, M = 80); the homogeneous f_M(m) (:func:`density_pdf_uniform`); T_M(m)
  (:func:`box_temperature`, about each box's mean or about zero: the variances eq. (numerica)
  mixes, the reading that gives the paper's exponents in Figs. 10, 23, 24); neighbour counts
  for the restricted velocity pdfs (:func:`neighbour_counts`, Fig. 20); a2 (:func:`sonine_a2`).
* :mod:`granukin.langevin.spatial.observers`, the observers that average them over the samples of a
  run, with block standard errors: :class:`CorrelationIntegral`, :class:`Entropy`,
  :class:`DensityPdf`, :class:`BoxTemperature`, :class:`VelocityPdfAtDensity`,
  :class:`Snapshot`, :class:`A2Series`, :func:`sonine_a2_series`, :func:`tau_c_measured`.

A snapshot is drawn by :func:`granukin.langevin.plotting.plot_snapshot` (Figs. 4 and 11); scenes name
these observables by name (:mod:`granukin.langevin.measure`), in Python and in scenes.
"""
from .measures import (
                       BOX_MEANS,
                       as_points,
                       box_counts,
                       box_grid,
                       box_index,
                       box_temperature,
                       correlation_integral,
                       density_pdf_uniform,
                       entropy_h,
                       entropy_uniform,
                       fit_d2,
                       log_grid,
                       neighbour_counts,
                       pair_counts,
                       sonine_a2,
)
from .observers import (
                       A2Series,
                       BoxTemperature,
                       CorrelationIntegral,
                       DensityPdf,
                       Entropy,
                       Snapshot,
                       VelocityPdfAtDensity,
                       sonine_a2_series,
                       tau_c_measured,
)

__all__ = ["A2Series", "BOX_MEANS", "BoxTemperature", "CorrelationIntegral", "DensityPdf",
           "Entropy", "Snapshot", "VelocityPdfAtDensity", "as_points", "box_counts", "box_grid",
           "box_index", "box_temperature", "correlation_integral", "density_pdf_uniform",
           "entropy_h", "entropy_uniform", "fit_d2", "log_grid", "neighbour_counts",
           "pair_counts", "sonine_a2", "sonine_a2_series", "tau_c_measured"]
