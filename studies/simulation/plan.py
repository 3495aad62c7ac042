"""Which runs the study makes: one list, so that each is run (and timed) once."""

from __future__ import annotations

from stringsplice.rattle import DEFAULT_COURANT, DEFAULT_MAX_TURN

from .runs import SCENES, Setup

#: The continuum reference: the finest uniform chain, RATTLE at its default step (whose
#: time error the agreement runs measure: far below the spatial error of N <= 3200).
REF_N = 6400
UNIFORM_NS = (100, 200, 400, 800, 1600, 3200)
GRADED_NS = (100, 200, 400)
DOP853_NS = (100, 200, 400, 800, 1600)
DOP853_GRADED_NS = (100, 200)
GRADING = 0.5
#: The chain on which DOP853 and RATTLE are compared at equal N.
AGREE_N = 400


def reference(scene: str) -> Setup:
    return Setup(scene, REF_N)


def work_precision(scene: str) -> list[Setup]:
    """Every (integrator, grading, N) point of the work-precision diagram."""
    return ([Setup(scene, n) for n in UNIFORM_NS]
            + [Setup(scene, n, grading=GRADING) for n in GRADED_NS]
            + [Setup(scene, n, integrator="dop853") for n in DOP853_NS]
            + [Setup(scene, n, integrator="dop853", grading=GRADING)
               for n in DOP853_GRADED_NS])


def agreement(scene: str) -> list[Setup]:
    """RATTLE at the default and half the default step, DOP853 at its default and tight."""
    return [Setup(scene, AGREE_N), Setup(scene, AGREE_N, courant=DEFAULT_COURANT / 2,
                                        max_turn=DEFAULT_MAX_TURN / 2),
            Setup(scene, AGREE_N, integrator="dop853"),
            Setup(scene, AGREE_N, integrator="dop853", rtol=1e-11)]


def starts(scene: str) -> list[Setup]:
    """The same chain started both ways (uniform N = 1600 and graded N = 400)."""
    return [Setup(scene, 1600, start=st) for st in ("mass", "links")] + [
        Setup(scene, 400, grading=GRADING, start=st) for st in ("mass", "links")]


def everything() -> list[Setup]:
    out: list[Setup] = []
    for scene in SCENES:
        for s in [reference(scene), *work_precision(scene), *agreement(scene),
                  *starts(scene)]:
            if s not in out:
                out.append(s)
    return out
