"""Where the bench has its strain gauges: the default stress points of the solid and flexible
models (docs/validation.md, "Gauges").

The paper's three gauge positions, each on the inner side of the wire (psi = 0, facing the
spring axis, where the torsion stress peaks): 1.2 coils from the lower wire end, mid height,
and 1.2 coils from the upper wire end. Positions are in coils along the centerline from the
lower wire end (theta = 2 pi coils).
"""
from __future__ import annotations

from typing import List, Tuple

from coilspring.errors import InvalidParameterError

#: Coils from each wire end of the paper's end-coil gauges.
END_GAUGE_COILS = 1.2


def gauge_positions(spec) -> List[Tuple[float, float, str]]:
    """(coils from the lower wire end, angle around the wire [rad], name) of the three gauges."""
    n = float(spec.total_coils)
    if not n > 2 * END_GAUGE_COILS:
        raise InvalidParameterError(f"total_coils: the end-coil gauges need more than {2 * END_GAUGE_COILS} coils, "
                                    f"got {n}")
    return [(END_GAUGE_COILS, 0.0, "lower_1.2coils_inner"), (0.5 * n, 0.0, "mid_height_inner"),
            (n - END_GAUGE_COILS, 0.0, "upper_1.2coils_inner")]
