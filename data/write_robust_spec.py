"""Write data/specs/chapter7_robust_experiment.yaml: section 4.2's network with the IP02 polytope.

    python data/write_robust_spec.py

The pendulum carries one vertex per IP02 parameter set of chapter 3 (coop.reproduce.chapter7,
ROBUST_SETS): the identified set, Quanser's Table 3.4 column and Quanser's own sheet, each
through eq. (3.30). tests/reproduce/test_chapter7.py checks that the shipped file matches.
"""
from pathlib import Path

import yaml

from coop.reproduce import chapter7

HEADER = """\
# Section 4.2's network (see chapter4_experiment.yaml) with a polytope of IP02 models: one
# vertex per parameter set of chapter 3 (identified, Quanser's Table 3.4, Quanser's sheet),
# each linearised by eq. (3.30). Written by data/write_robust_spec.py.
# Run:  python -m coop design data/specs/chapter7_robust_experiment.yaml --kappa 4 --robust
"""


def main(path: Path = Path(__file__).resolve().parent / "specs" / "chapter7_robust_experiment.yaml") -> Path:
    path.write_text(HEADER + yaml.safe_dump(chapter7.robust_experiment_spec(), default_flow_style=None,
                                            width=200))
    return path


if __name__ == "__main__":
    print(main())
