"""Test-bench data: the K(f) estimator (frf), measured-sweep files (measured), model-against-test
comparison (compare) and strain-gauge rosettes (rosette)."""
