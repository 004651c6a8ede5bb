"""`coilspring export-fmu` for the beam (reduced by Craig-Bampton) and for the flexible model with
coil contact: the FMU validates, its model file holds what the model gives, and the contacts
act (closed beyond the travel to solid, stiffening the spring)."""
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from coilspring.cli import main
from coilspring.io.reduced_model import SEAT_DOFS, ReducedModelFile
from force_element_cases import SPEC, TRAVEL, beam


def _model_file(fmu, tmp_path):
    with zipfile.ZipFile(fmu) as z:
        p = tmp_path / "model.csrm"
        p.write_bytes(z.read("resources/model.csrm"))
    return ReducedModelFile.read(p)


def test_export_fmu_beam_is_the_beams_craig_bampton_model(tmp_path):
    out = tmp_path / "beam.fmu"
    assert main(["export-fmu", "--model", "beam", "--mesh", "coarse", "--fmi", "3", "--dofs", "all",
                 "--out", str(out)]) == 0
    assert validate_fmu(str(out)) == []
    rm = _model_file(out, tmp_path)
    ref = ReducedModelFile.from_beam(beam())
    assert rm.kind == "beam" and rm.seat_dofs == list(SEAT_DOFS) and rm.point_names == [] and rm.contacts == []
    for b, block in ref.blocks.items():
        np.testing.assert_allclose(rm.blocks[b], block, rtol=1e-12, atol=1e-12 * np.abs(block).max(), err_msg=b)
    # The constraint modes carry the exact static stiffness: condensed = the beam's own.
    element = rm.element()
    np.testing.assert_allclose(-element.force_jacobian(), beam().master_static_stiffness(), rtol=1e-8,
                               atol=1e-8 * np.abs(beam().master_static_stiffness()).max())
    with pytest.raises(Exception, match="no section stresses"):
        from coilspring.cli.export_fmu import build_reduced_model
        from argparse import Namespace

        build_reduced_model(Namespace(spec=None, model="beam", mesh="coarse", points="1:0", contact=False,
                                      damping_ratio=None))


def test_export_fmu_flexible_with_contact_closes_coils_beyond_solid(tmp_path):
    out = tmp_path / "flex.fmu"
    assert main(["export-fmu", "--model", "flexible", "--mesh", "coarse", "--modes", "8", "--contact",
                 "--contact-per-coil", "4", "--fmi", "2", "--out", str(out)]) == 0
    assert validate_fmu(str(out)) == []
    rm = _model_file(out, tmp_path)
    assert rm.kind == "flexible" and len(rm.contacts) > 10
    k_open = None
    closed, stiffness = [], []
    for share in (0.3, 0.7, 1.1):
        e = rm.element()
        e.set_preload_deflection(share * TRAVEL)
        e.reset(0.0)
        closed.append(e.closed_contacts)
        stiffness.append(-e.force_jacobian()[8, 8])
        if k_open is None:
            k_open = stiffness[-1]
    # Contacts close as the spring is compressed; beyond the travel to solid some are closed and
    # the spring is stiffer than with open coils (closed-contact penalty 100 x the static stiffness).
    assert closed[0] <= closed[1] <= closed[2] and closed[2] > 0
    assert stiffness[2] > 1.5 * k_open
