"""Certificates that scale (issue 20, class 11): Corollary 4.1's equality residuals (4.26) are
judged relative to the terms they are the difference of, so a design's verification no longer
depends on round-off of 1e-10 in its gains; the certificate names its worst item; and a design
whose certificate fails is not returned as a design.

Kind of evidence: the expected outcomes come from the issue (pendulum networks up to N = 6 and
kappa = 10 must verify; a residual of -5e-4 against terms of 8e6 is round-off), not from the code.
"""

import json

import numpy as np
import pytest

import coop
from coop import examples
from coop.cli import main
from coop.cooperative import search
from coop.sdp import lmi

ACADEMIC = "data/specs/chapter4_academic.yaml"


def test_an_equality_residual_is_judged_against_its_terms():
    big = 8e6
    residual = np.diag([-4.8e-4, 1e-5])
    cert = lmi.certificate(
        [np.eye(2)], {"(4.26) plant 1, n=0": residual}, {"(4.26) plant 1, n=0": 3 * big}
    )
    assert cert.verified and cert.margins["(4.26) plant 1, n=0"] == pytest.approx(
        -4.8e-4 / (3 * big)
    )
    assert "of a scale 2.4e+07" in cert.describe_worst()
    # the same matrix as an LMI of its own size fails, as it must
    assert not lmi.certificate([np.eye(2)], {"M": residual - np.eye(2) * 1e-3}).verified


@pytest.mark.slow
@pytest.mark.parametrize("N, kappa", [(5, 8), (6, 10)])
def test_pendulum_networks_verify_at_scale(N, kappa):
    d = coop.design(examples.pendulum_network(N), kappa)
    cert = d.certificate
    assert cert.verified, (cert.checks, cert.worst)
    assert cert.worst and "margin" in cert.worst
    assert d.to_dict()["certificate"]["worst"] == cert.worst


def test_a_failing_certificate_is_not_returned(monkeypatch, capsys):
    monkeypatch.setattr(search, "RELATIVE_TOLERANCE", -1.0)  # every margin must now exceed 1
    net = examples.chapter4_academic_example()
    with pytest.raises(coop.UnverifiedDesign) as info:
        coop.design(net, 2)
    assert "LMI margins" in str(info.value) and "worst item" in str(info.value)
    assert info.value.design.certificate.verified is False
    marked = coop.design(net, 2, accept_unverified=True)
    assert marked.certificate.verified is False
    # the command line: exit 1, one line, and the design under its own key in --json
    code = main(["design", ACADEMIC, "--kappa", "2", "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 1 and len(err.strip().splitlines()) == 1 and "did not verify" in err
    parsed = json.loads(out)
    assert (
        "unverified_design" in parsed
        and parsed["unverified_design"]["certificate"]["verified"] is False
    )
