"""Cheap protocols for the fit tests: coarse meshes, short records (shared by tests/test_fit*.py).

``RETRACT``: a drop under the paper's experiment-1 sheet, lowered to 0.7 mm from flat, held 6 s and
retracted 4 s at 20 um/s; the hold's rise is set by the viscosity over the tension, the plateau and
the retraction by the tension (Gamma, ``eq:DimlessVars``), so the two are separately identifiable.
``SHORT_HOLD``: a 4 s hold at 500 Pa s, far from equilibrium: the sheet's deflection is paced by
its tension against the viscosity (the tension term of ``eq:PDE`` sets a time proportional to
viscosity / tension), so the record constrains mostly their ratio (correlation above 0.95).
"""

import numpy as np

RETRACT = """[system]
preset = "experiment-1"
gap = "0.7 mm"
viscosity = "100 Pa*s"
[protocol]
steps = ["hold for 6 s", "retract at 20 um/s for 4 s"]
[run]
initial = "flat"
cells = 20
"""
RETRACT_TRUTH = {"tension": 4.9, "viscosity": 100.0}
RETRACT_START = {"tension": "6 N/m", "viscosity": "80 Pa*s"}
RETRACT_TIMES = np.linspace(0.0, 10.0, 41)
#: noise of the synthetic records [N]: about 1 % of the peak force (1.16 mN)
RETRACT_NOISE = 1e-5

SHORT_HOLD = """[system]
preset = "experiment-1"
gap = "0.7 mm"
viscosity = "500 Pa*s"
[protocol]
steps = ["hold for 4 s"]
[run]
initial = "flat"
cells = 20
"""
SHORT_HOLD_TIMES = np.linspace(0.0, 4.0, 21)


def protocol_file(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path
