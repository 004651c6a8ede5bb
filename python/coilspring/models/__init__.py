"""The spring models, one module each, with the same verbs (static_stiffness, modes, harmonic,
simulate); ``registry`` is the table the workbench builds them from."""
