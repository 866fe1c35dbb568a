"""The cost of one point of the adhesion-test map (``elastocap.lab.adhesion_map``, docs/bending.md).

``python benchmarks/adhesion_map.py [--repeats N]``: medians of N runs (default 3) of one test of
``sec:AdhesionTest`` at the sheet's beta = 4.9e-5 (hold ``t_wait``, lift 2.7 g) at the corners of
the map's axes, on the default mesh and on the 80 cells of ``elastocap paper --quick``, with the
membrane beside; the accuracy column is the force at lift and its change between the two meshes.
The first call (numba compilation, statics caches) is made before timing.
"""

from __future__ import annotations

import argparse

from _timing import median_time, print_table

from elastocap.lab.adhesion_map import adhesion_map_point

#: (W, film_nm, t_wait, viscosity, sheet_model) of the timed points
CASES = (
    (0.0, 44.0, 15.0, 0.15, "membrane"),
    (0.0, 44.0, 15.0, 0.15, "bending"),
    (0.0, 5.0, 4.0, 0.03, "bending"),
    (2.0, 5.0, 10.0, 0.03, "bending"),
    (2.0, 200.0, 10.0, 0.15, "bending"),
)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    adhesion_map_point(*CASES[1][:4], cells=80)  # compile once
    rows = []
    for w, film, wait, mu, model in CASES:
        out = {}
        for cells in (None, 80):
            out[cells] = adhesion_map_point(w, film, wait, mu, model, cells=cells)
            t = median_time(lambda: adhesion_map_point(w, film, wait, mu, model, cells=cells), args.repeats)
            out[cells]["median"] = t
        f, f80 = out[None]["force_at_lift"], out[80]["force_at_lift"]
        rows.append(
            (
                model,
                f"{w:g}",
                f"{film:g}",
                f"{wait:g}",
                f"{mu:g}",
                f"{out[None]['median']:.2f}",
                f"{out[80]['median']:.2f}",
                out[None]["outcome"],
                f"{f * 1e3:.3f}",
                f"{abs(f80 / f - 1):.1e}",
            )
        )
    print_table(
        rows,
        (
            "model",
            "W",
            "film nm",
            "t_wait s",
            "mu Pa s",
            "default mesh s",
            "80 cells s",
            "outcome",
            "F at lift mN",
            "|dF/F| 80 cells",
        ),
    )


if __name__ == "__main__":
    main()
