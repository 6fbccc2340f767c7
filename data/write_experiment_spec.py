"""Write data/specs/chapter4_experiment.yaml: the section 4.2 network with the recovered weights.

    python data/write_experiment_spec.py

The weights are recovered by coop.reproduce.chapter4.experiment_weights() (the thesis does not
publish them); tests/test_weights.py checks that the shipped file matches a fresh recovery to
the precision the SDP tolerances allow.
"""
from pathlib import Path

import yaml

from coop.reproduce import chapter4

HEADER = """\
# The experiment of thesis section 4.2: plant 1 the IP02 pendulum (eq. 3.30, identified set),
# plant 2 the active suspension (eq. 3.33), h = 0.01 s. The output weights C, D are NOT
# published: these were recovered by coop.reproduce.chapter4.experiment_weights() (see the
# book, chapter 'The experiment'), and this file is written by data/write_experiment_spec.py.
# Run:  python -m coop design data/specs/chapter4_experiment.yaml --kappa 2-7
"""


def main(path: Path = Path(__file__).resolve().parent / "specs" / "chapter4_experiment.yaml") -> Path:
    spec = chapter4.experiment_spec(chapter4.experiment_weights())
    path.write_text(HEADER + yaml.safe_dump(spec, default_flow_style=None, width=200))
    return path


if __name__ == "__main__":
    print(main())
