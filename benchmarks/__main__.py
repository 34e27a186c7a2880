"""``python -m benchmarks [NAME ...]``: run benchmarks (default: all), print ratios, write JSON.

Names: surfaces, contact, reynolds, rim (grid convergence of the shear factors), cellsize (cells for
anisotropic roughness), meanfield, linecontact, adaptive, stress (every parameter set of the paper
through the line contact, 1e-6 .. 10 m/s), symmetry (random cells and contacts against the symmetries of the
discrete problems and against enumerated exact solutions); ``plot`` redraws the error-vs-time PNGs from
the JSON files (also done after every run).
"""
import importlib
import sys

ALL = ("surfaces", "contact", "reynolds", "rim", "cellsize", "meanfield", "linecontact", "adaptive", "stress", "symmetry")


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or ALL
    if list(names) == ["plot"]:
        from .plots import plot

        for p in plot():
            print(p)
        return
    for name in names:
        if name not in ALL:
            raise SystemExit(f"unknown benchmark {name!r}; choose from {ALL}")
        try:
            mod = importlib.import_module(f"benchmarks.{name}")
        except ModuleNotFoundError as e:
            print(f"== {name}: not available ({e})")
            continue
        print(f"== {name}")
        mod.run()
        from .plots import plot

        for p in plot([name]):
            print(f"-> {p}")


if __name__ == "__main__":
    main()
