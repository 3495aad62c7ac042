"""The hanging chain's own modes (studies/towing.py, docs/towing.md "The hanging chain"):
the discrete chain's linear eigenperiods converge to the continuum's 4 pi / j_0k at second
order, and RATTLE started in a discrete mode keeps that mode's own period."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from stringsplice.shapes import HangingMode  # noqa: E402
from studies.towing import discrete_modes, modal_period  # noqa: E402


def test_the_discrete_eigenperiods_converge_to_the_continuum_at_second_order() -> None:
    # the lumped chain is a second-order discretization of the (smooth) Bessel problem of
    # the hanging chain: observed orders 2.00 to 2.02 from N = 50, 100, 200 (modes 1-3);
    # asked within 0.1 of 2
    err = {n: [2 * math.pi / discrete_modes(n)[0][k - 1] / HangingMode(k, 0).period(1, 1) - 1
               for k in (1, 2, 3)] for n in (50, 100, 200)}
    for k in range(3):
        for a, b in ((50, 100), (100, 200)):
            assert math.log2(err[a][k] / err[b][k]) == pytest.approx(2.0, abs=0.1)
    assert err[100][2] == pytest.approx(1.53e-3, rel=0.01)  # the 1.5e-3 (mode 3)


def test_the_modes_are_the_chain_s_own() -> None:
    # K phi = omega^2 M phi for the chain hanging straight down (tensions g mu s_mid)
    omega, modes = discrete_modes(20)
    assert np.all(np.diff(omega) > 0) and np.allclose(np.max(np.abs(modes), axis=0), 1.0)
    from stringsplice.chain import Chain

    c = Chain(20, gravity=1.0)
    k = c.s_link / c.links
    K = np.diag(k + np.r_[0.0, k[:-1]]) - np.diag(k[:-1], 1) - np.diag(k[:-1], -1)
    M = np.diag(c.node_mass[:-1])
    for j in (0, 1, 5):
        phi = modes[:, j]
        np.testing.assert_allclose(K @ phi, omega[j] ** 2 * (M @ phi), atol=1e-12)


def test_rattle_keeps_the_discrete_mode_s_own_period() -> None:
    # N = 50, mode 3 at a1 = 0.0025: RATTLE's period (the modal coordinate's zero
    # crossings) was 5.9e-6 from the chain's own, while the chain's own is 6.2e-3 from the
    # continuum's; asked within 6e-5 (10x what was seen)
    own, got = modal_period(3, 50, 0.0025)
    assert abs(got / own - 1) < 6e-5
    assert own / HangingMode(3, 0).period(1, 1) - 1 > 100 * 6e-5
