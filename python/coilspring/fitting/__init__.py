"""Rational (state-space) fits of a spring's seat dynamic stiffness: relaxed vector fitting
(vector_fit), the Hamiltonian passivity test and residue perturbation (passivity), and the
axial spring fit with automatic order (spring), and the fit of the whole seat matrix
(seat_matrix, all seat DOFs). The model built on it is
coilspring.models.fitted.FittedSpring; docs/multibody.md describes the choices."""
from coilspring.fitting.spring import AxialFit, FitError, fit_axial
from coilspring.fitting.vector_fit import PoleResidueFit, vector_fit

__all__ = ["AxialFit", "FitError", "fit_axial", "PoleResidueFit", "vector_fit"]
