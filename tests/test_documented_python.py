"""Every ``python`` block of README.md runs as printed, and every ``coop.…`` name the documents
mention exists, so what a reader copies cannot go stale (the chapter-2 example once imported
``coop.simulate``, which no longer exists).

A block is preceded by ``<!-- fixture: NAME -->``, which names the matrices it stands on:
``chapter2`` takes ``Ac1, Ac2, C1, C2, H`` from the thesis's eqs. (2.43)-(2.44) as transcribed
in ``data/thesis-values.json``; ``chapter4`` takes ``A1, B1, C1, D1, H1`` and ``A2, ...`` from
the academic example of section 4.1.3 (``coop.examples``, itself checked against the same
transcription in ``tests/plants/test_examples.py``). After each block, what it computed is held
against the printed values.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"<!-- fixture: (\w+) -->\n```python\n(.*?)```", re.S)


def _values():
    return json.loads((ROOT / "data" / "thesis-values.json").read_text())


def _chapter2() -> dict:
    e = _values()["chapter2_example"]
    return {k: np.array(e[k], dtype=float) for k in ("Ac1", "Ac2", "C1", "C2", "H")}


def _chapter4() -> dict:
    from coop.examples import chapter4_academic_example

    out = {}
    for i, sp in enumerate(chapter4_academic_example().plants, 1):
        p = sp.plant
        out.update({f"A{i}": p.A, f"B{i}": p.B, f"C{i}": p.C, f"D{i}": p.D, f"H{i}": p.H})
    return out


FIXTURES = {"chapter2": _chapter2, "chapter4": _chapter4}


def _blocks():
    return BLOCK.findall((ROOT / "README.md").read_text())


def test_every_python_block_of_the_readme_names_a_fixture():
    text = (ROOT / "README.md").read_text()
    assert text.count("```python") == len(_blocks()) >= 2
    assert {name for name, _ in _blocks()} <= set(FIXTURES)


@pytest.mark.parametrize("name,code", _blocks(), ids=[n for n, _ in _blocks()])
def test_readme_python_block_runs_and_matches_the_thesis(name, code, capsys):
    ns = FIXTURES[name]()
    exec(compile(code, f"README.md ({name} example)", "exec"), ns)
    if name == "chapter2":
        # Table 2.1, kappa = 4: printed 129.9 (LMI Lab's stopping point); the infimum is 129.905,
        # within 1e-4 relative of it (the README's reproduced table says so)
        e = _values()["chapter2_example"]["table_2_1"]
        printed = e["guaranteed_cost_cor_2_1"][e["kappa"].index(4)]
        assert ns["best"].cost == pytest.approx(printed, rel=1e-4)
        assert ns["best"].certificate.verified
    else:
        # Section 4.1.3: printed bound 1.5212e4 with sequence [1 2 1 2] at kappa = 4. Over
        # kappa = 2..6 the optimum is [1 2] (kappa 2): [1 2 1 2] repeats it and has its value, and
        # ties go to the smaller kappa. The infimum lies below the printed bound, within 0.1 %.
        pub = _values()["chapter4_academic_example"]
        d = ns["d"]
        assert d.kappa == 2 and ns["coop"].one_based(d.sequence) == [1, 2]
        assert pub["optimal_sequence"] == [1, 2, 1, 2]
        assert (
            pub["guaranteed_cost"] * (1 - 1e-3)
            <= d.sdp_cost
            <= pub["guaranteed_cost"] * (1 + 1e-9)
        )
        assert d.guaranteed_cost <= d.sdp_cost * (1 + 1e-6)
        assert d.certificate.verified and d.certified_optimum and not d.partial


def _mentioned_names():
    """Every dotted ``coop.…`` name in the README, the book's pages, the notebooks and the
    library's own docstrings and messages."""
    docs = [ROOT / "README.md", *sorted((ROOT / "book").glob("*.md"))]
    texts = [(p.name, p.read_text()) for p in docs]
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        texts.append((nb.name, "\n".join("".join(c["source"]) for c in cells)))
    texts += [
        (str(p.relative_to(ROOT)), p.read_text()) for p in sorted((ROOT / "coop").rglob("*.py"))
    ]
    found = {}
    for where, text in texts:
        for m in re.finditer(r"\bcoop(?:\.[A-Za-z_]\w*)+", text):
            if "__main__" not in m.group(0):
                found.setdefault(m.group(0), where)
    return found


def test_every_coop_name_the_documents_mention_exists():
    """A renamed or moved module leaves no stale ``coop.x.y`` behind in prose (the notebook of
    chapter 2 once credited ``coop.periodic``, a module the reshape had folded into
    ``coop.lyapunov``). The longest importable prefix is imported; the rest must be attributes."""
    import importlib

    stale, mentioned = [], _mentioned_names()
    for name, where in sorted(mentioned.items()):
        parts = name.split(".")
        for k in range(len(parts), 0, -1):
            try:
                obj, rest = importlib.import_module(".".join(parts[:k])), parts[k:]
                break
            except ImportError:
                continue
        for attr in rest:
            if not hasattr(obj, attr):
                stale.append(f"{name} ({where})")
                break
            obj = getattr(obj, attr)
    assert len(mentioned) > 100
    assert not stale, stale
