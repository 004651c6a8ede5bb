"""Error classes. The C++ core raises the first three; Python code raises them too."""
from coilspring import _core

#: Bad input: names the parameter and the allowed range. A subclass of ValueError.
InvalidParameterError = _core.InvalidParameterError
#: Not enough memory for a step whose size was estimated first (names the option to lower;
#: docs/reliability.md). A subclass of InvalidParameterError.
InsufficientMemoryError = _core.InsufficientMemoryError
#: A numerical solver failed (singular matrix, no convergence, integrator flag).
SolverError = _core.SolverError
#: A long computation was interrupted (Ctrl-C or a progress callback returning False).
Cancelled = _core.Cancelled

#: Any of the above.
CoilspringError = (InvalidParameterError, SolverError, Cancelled)
