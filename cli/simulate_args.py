"""``simulate``'s own options as one frozen object (``SimulateArgs``), from the click
callback down to ``cli/tow.py``: no dict of parsed values passed around or changed.
Light (no numpy): made while the command line is parsed."""

from __future__ import annotations

from dataclasses import dataclass

from .types import Numeral

#: --tow's default with --kink: the pseudosolution's own towed end.
PSEUDO = "pseudosolution"


@dataclass(frozen=True)
class SimulateArgs:
    """What ``simulate`` was asked, besides the chain's settings (``ChainArgs``): the
    model that tows, the pseudosolution's kink and scene, the string (mu, mu_tilde,
    length), the window (t0, t1), the frames or --times (as t / T_half), the tow path,
    the pulled end's force file, the start's shape and gravity, and the outputs. Made by
    ``options.collected``."""

    model: str
    kink: Numeral | None
    scene: str
    mu: Numeral
    mu_tilde: Numeral
    length: Numeral
    t0: Numeral | None
    t1: Numeral | None
    frames: int
    times: tuple[float, ...] | None
    tow: str | None
    pull: str | None
    shape: str | None
    gravity: Numeral
    as_json: bool
    output: str | None
    force: bool

    @property
    def string(self) -> tuple[float, float, float]:
        """(mu, mu_tilde, length): ``StringParams``' arguments, as given."""
        return self.mu, self.mu_tilde, self.length

    @property
    def path(self) -> bool:
        """Whether a path file (not the pseudosolution) tows the chain."""
        return self.tow not in (None, PSEUDO)

    @property
    def towing(self) -> bool:
        """Any path or pulled end, shape or gravity (cli/tow.py, docs/towing.md)."""
        return (self.path or self.pull is not None or self.shape is not None
                or self.gravity != 0)


__all__ = ["PSEUDO", "SimulateArgs"]
