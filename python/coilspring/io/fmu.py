"""FMI 2.0 / 3.0 co-simulation FMUs of a reduced model (docs/fmu.md).

    export_fmu(ReducedModelFile.from_chain(chain), "spring.fmu", fmi_version=2, dofs="axial")

The .fmu holds modelDescription.xml, the force-element binary (the C++ ``coilspring_fmu``
module built with coilspring; x86_64 Linux) under the model identifier, and the model in
resources/model.csrm with the parameters' start values in resources/start_values.txt. It
needs neither coilspring nor Python at run time.
"""
from __future__ import annotations

import datetime
import os
import re
import uuid
import zipfile
from pathlib import Path
from typing import List, Optional, Sequence
from xml.sax.saxutils import quoteattr

from coilspring.errors import InvalidParameterError
from coilspring.io.reduced_model import ReducedModelFile

MODEL_IDENTIFIER = "coilspring_spring"
# Value references (fmu/fmu_instance.hpp): seat DOF i of the model's order.
VR_DISPLACEMENT, VR_VELOCITY, VR_FORCE, VR_STRESS = 1, 101, 201, 1001
VR_CLOSED_CONTACTS, VR_PRELOAD_DEFLECTION, VR_PRELOAD_FORCE = 4001, 3001, 3002
STRESS_COMPONENTS = ("von_mises", "xx", "yy", "zz", "xy", "yz", "zx")
AXIAL_DOFS = ("bottom_uz", "top_uz")


def binary_path() -> Path:
    """The built FMU binary: next to coilspring._core (installed with it), or
    $COILSPRING_FMU_BINARY, or a build folder of this checkout."""
    candidates = []
    if os.environ.get("COILSPRING_FMU_BINARY"):
        candidates.append(Path(os.environ["COILSPRING_FMU_BINARY"]))
    try:
        from coilspring import _core

        candidates.append(Path(_core.__file__).parent / "coilspring_fmu.so")
    except ImportError:  # pragma: no cover
        pass
    root = Path(__file__).resolve().parents[3]
    candidates += sorted(root.glob("build/*/fmu/coilspring_fmu.so"))
    for c in candidates:
        if c.is_file():
            return c
    raise InvalidParameterError("fmu binary: coilspring_fmu.so was not built (the build needs fmpy's FMI headers: "
                                "pip install fmpy, then rebuild), or set COILSPRING_FMU_BINARY")


def _ident(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return s if re.match(r"[A-Za-z_]", s) else "p_" + s


def _dof_names(label: str):
    """bottom_uz -> ("bottom.uz", "bottom.vz", "bottom.Fz", m, m/s, N); rotations rx -> rx, wx, Mx."""
    seat, dof = label.split("_", 1)
    axis = dof[1]
    if dof[0] == "u":
        return f"{seat}.u{axis}", f"{seat}.v{axis}", f"{seat}.F{axis}", "m", "m/s", "N"
    return f"{seat}.r{axis}", f"{seat}.w{axis}", f"{seat}.M{axis}", "rad", "rad/s", "N.m"


class _Variable:
    def __init__(self, name, vr, causality, variability, unit, description, start=None, initial=None):
        self.name, self.vr, self.causality, self.variability = name, vr, causality, variability
        self.unit, self.description, self.start, self.initial = unit, description, start, initial


def _variables(rm: ReducedModelFile, dofs: str, preload_deflection: float, preload_force: float) -> List[_Variable]:
    if dofs not in ("axial", "all"):
        raise InvalidParameterError(f"dofs: must be 'axial' or 'all', got {dofs!r}")
    exposed = [i for i, d in enumerate(rm.seat_dofs) if dofs == "all" or d in AXIAL_DOFS]
    if not exposed:
        raise InvalidParameterError("dofs: the model has no seat DOF to expose")
    v: List[_Variable] = []
    for i in exposed:
        x, xd, f, ux, uv, uf = _dof_names(rm.seat_dofs[i])
        what = rm.seat_dofs[i]
        v.append(_Variable(x, VR_DISPLACEMENT + i, "input", "continuous", ux,
                           f"{what}: seat displacement at the end of the next step, from the installed position", 0.0))
        v.append(_Variable(xd, VR_VELOCITY + i, "input", "continuous", uv,
                           f"{what}: seat velocity at the end of the next step", 0.0))
    for i in exposed:
        x, xd, f, ux, uv, uf = _dof_names(rm.seat_dofs[i])
        v.append(_Variable(f, VR_FORCE + i, "output", "continuous", uf,
                           f"{rm.seat_dofs[i]}: force (moment) of the spring on the seat body"))
    for p, name in enumerate(rm.point_names):
        for c, comp in enumerate(STRESS_COMPONENTS):
            v.append(_Variable(f"stress.{_ident(name)}.{comp}", VR_STRESS + 7 * p + c, "output", "continuous", "Pa",
                               f"stress at point {name}: {'von Mises' if c == 0 else 'component ' + comp}"))
    v.append(_Variable("contact.closed", VR_CLOSED_CONTACTS, "output", "discrete", "",
                       f"number of closed coil contacts (of {len(rm.contacts)})"))
    v.append(_Variable("preload.deflection", VR_PRELOAD_DEFLECTION, "parameter", "fixed", "m",
                       "installed deflection of the top seat (> 0 compresses); used when preload.force is 0",
                       float(preload_deflection), "exact"))
    v.append(_Variable("preload.force", VR_PRELOAD_FORCE, "parameter", "fixed", "N",
                       "installed axial force (> 0 compresses; 0 = use preload.deflection)", float(preload_force), "exact"))
    return v


_UNITS = {"s": "s=\"1\"", "m": "m=\"1\"", "m/s": "m=\"1\" s=\"-1\"", "rad": "rad=\"1\"", "rad/s": "rad=\"1\" s=\"-1\"",
          "N": "kg=\"1\" m=\"1\" s=\"-2\"", "N.m": "kg=\"1\" m=\"2\" s=\"-2\"", "Pa": "kg=\"1\" m=\"-1\" s=\"-2\""}


def _units_xml(variables, extra=()) -> str:
    used = sorted({v.unit for v in variables if v.unit} | set(extra))
    return "  <UnitDefinitions>\n" + "".join(
        f'    <Unit name="{u}"><BaseUnit {_UNITS[u]}/></Unit>\n' for u in used) + "  </UnitDefinitions>\n"


def model_description(rm: ReducedModelFile, fmi_version: int, dofs: str = "axial", preload_deflection: float = 0.0,
                      preload_force: float = 0.0, step_size: float = 1e-3, name: Optional[str] = None) -> str:
    """modelDescription.xml for FMI 2.0 or 3.0 co-simulation."""
    if fmi_version not in (2, 3):
        raise InvalidParameterError(f"fmi: must be 2 or 3, got {fmi_version!r}")
    variables = _variables(rm, dofs, preload_deflection, preload_force)
    token = "{" + str(uuid.uuid4()) + "}"
    model_name = name or f"coilspring {rm.kind} spring"
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    head = (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="{fmi_version}.0" '
            f'modelName={quoteattr(model_name)} {"guid" if fmi_version == 2 else "instantiationToken"}="{token}" '
            f'description={quoteattr("coilspring force element: " + rm.description)} generationTool="coilspring 0.1.0" '
            f'generationDateAndTime="{stamp}" variableNamingConvention="structured"'
            + (' numberOfEventIndicators="0"' if fmi_version == 2 else "") + ">\n")
    if fmi_version == 2:
        cs = (f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" '
              'canInterpolateInputs="false" maxOutputDerivativeOrder="0" canGetAndSetFMUstate="true" '
              'canSerializeFMUstate="true" providesDirectionalDerivative="true" canNotUseMemoryManagementFunctions="true"/>\n')
    else:
        cs = (f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" '
              'canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" '
              'hasEventMode="false" maxOutputDerivativeOrder="0"/>\n')
    body = cs + _units_xml(variables, () if fmi_version == 2 else ("s",))
    body += f'  <DefaultExperiment startTime="0" stopTime="1" stepSize="{step_size!r}"/>\n'
    body += "  <ModelVariables>\n"
    index = {}
    if fmi_version == 3:
        body += '    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>\n'
    for k, v in enumerate(variables, start=1):
        index[v.vr] = k
        attrs = (f'name={quoteattr(v.name)} valueReference="{v.vr}" causality="{v.causality}" '
                 f'variability="{v.variability}" description={quoteattr(v.description)}')
        if v.initial:
            attrs += f' initial="{v.initial}"'
        unit = f' unit="{v.unit}"' if v.unit else ""
        start = f' start="{v.start!r}"' if v.start is not None else ""
        if fmi_version == 2:
            body += f"    <ScalarVariable {attrs}><Real{unit}{start}/></ScalarVariable>\n"
        else:
            body += f"    <Float64 {attrs}{unit}{start}/>\n"
    body += "  </ModelVariables>\n  <ModelStructure>\n"
    outputs = [v for v in variables if v.causality == "output"]
    if fmi_version == 2:
        body += "    <Outputs>\n" + "".join(f'      <Unknown index="{index[v.vr]}"/>\n' for v in outputs) + "    </Outputs>\n"
        body += "    <InitialUnknowns>\n" + "".join(f'      <Unknown index="{index[v.vr]}"/>\n' for v in outputs)
        body += "    </InitialUnknowns>\n"
    else:
        body += "".join(f'    <Output valueReference="{v.vr}"/>\n' for v in outputs)
        body += "".join(f'    <InitialUnknown valueReference="{v.vr}"/>\n' for v in outputs)
    body += "  </ModelStructure>\n</fmiModelDescription>\n"
    return head + body


def export_fmu(rm: ReducedModelFile, path, *, fmi_version: int = 2, dofs: str = "axial",
               preload_deflection: float = 0.0, preload_force: float = 0.0, step_size: float = 1e-3,
               binary: Optional[Path] = None) -> Path:
    """Writes the .fmu (see module docstring) and returns its path."""
    path = Path(path)
    if path.suffix != ".fmu":
        raise InvalidParameterError(f"out: must end in .fmu, got {path.name!r}")
    for name, value in (("preload_deflection", preload_deflection), ("preload_force", preload_force),
                        ("step_size", step_size)):
        if not isinstance(value, (int, float)) or value != value or abs(value) == float("inf"):
            raise InvalidParameterError(f"{name}: must be a finite number, got {value!r}")
    if not step_size > 0:
        raise InvalidParameterError(f"step_size: must be > 0 s, got {step_size!r}")
    xml = model_description(rm, fmi_version, dofs, preload_deflection, preload_force, step_size)
    so = Path(binary) if binary is not None else binary_path()
    platform = "linux64" if fmi_version == 2 else "x86_64-linux"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", xml)
        z.write(so, f"binaries/{platform}/{MODEL_IDENTIFIER}.so")
        z.writestr("resources/model.csrm", rm.to_bytes())
        z.writestr("resources/start_values.txt",
                   f"preload_deflection {float(preload_deflection)!r}\npreload_force {float(preload_force)!r}\n")
        z.writestr("documentation/index.html",
                   "<html><body><p>coilspring spring force element; see docs/fmu.md of coilspring.</p></body></html>\n")
    return path


__all__ = ["export_fmu", "model_description", "binary_path", "MODEL_IDENTIFIER"]
